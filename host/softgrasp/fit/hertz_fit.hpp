#pragma once
// `softgrasp fit normal`: the fruit's elastic constants from a force-displacement curve
// (proposal 3.5.1 objective 1, 3.5.2: "standard force-displacement experiments").
//
// Model (Hertz, proposal A.5): F = E* kappa (d - d0)^(3/2) for d > d0, 0 before; kappa from the
// rig's geometry (indentation.hpp). The onset d0 is found from the data:
//  1. profile: for each d0 on a grid the best E* is linear least squares in closed form,
//     E*(d0) = sum F g / sum g^2 with g = kappa (d - d0)_+^(3/2); the grid minimum is refined by
//     golden section;
//  2. Levenberg-Marquardt on (E*, d0) jointly from there; intervals from the Jacobian
//     (least_squares.hpp).
// Only the loading branch is fitted (rows up to the largest displacement).
//
// Leaving the Hertz regime:
//  - yield knee (bioyield, flesh failure): Hertz has the local log-slope
//    n_loc = d ln F / d ln(d - d0) = 3/2 everywhere. In windows of w = max(7, n/10) consecutive
//    contact points with F >= 20 % of the peak, n_loc is the least-squares slope of ln F on
//    ln(d - d0). The knee is the first window whose upper confidence bound of n_loc is below
//    `knee_exponent` (default 1: the tangent stiffness fell to 2/3 of Hertz's). The fit is then
//    repeated on the rows before that window (unless trim_at_knee is off), up to 3 times until the
//    knee stays put.
//  - exponent: F = K (d - d0)^n with n free, (K, n, d0) by Levenberg-Marquardt on the fitted rows
//    (in force space, where the noise is; d0 free so its uncertainty widens n's interval); a
//    warning when n's interval excludes 3/2.
//  - a force offset before contact (untared sensor): the mean force of the rows before d0,
//    warned about when it exceeds 3 standard errors.

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "softgrasp/fit/indentation.hpp"
#include "softgrasp/fit/least_squares.hpp"

namespace softgrasp {

struct NormalFitOptions {
  double nu = 0.35;                ///< the fruit's Poisson ratio (indentation cannot separate it from E)
  double max_displacement_m = std::numeric_limits<double>::infinity();  ///< fit rows with d <= this
  bool trim_at_knee = true;        ///< refit on the rows before a yield knee
  double knee_exponent = 1.0;      ///< local-exponent threshold of the knee rule
  double confidence = 0.95;        ///< level of every interval
};

struct YieldKnee {
  size_t row = 0;                  ///< first row of the flagged window
  double displacement_m = 0;
  double force_N = 0;
  double local_exponent = 0;       ///< n_loc of that window
};

struct NormalFit {
  double kappa = 0;                ///< geometry factor [m^(1/2)]
  ParamEstimate E_star_Pa;         ///< effective modulus
  ParamEstimate onset_m;           ///< d0
  ParamEstimate E_Pa;              ///< fruit's Young's modulus (given nu, indenter removed)
  ParamEstimate G_Pa;              ///< fruit's shear modulus E / (2 (1 + nu))
  ParamEstimate exponent;          ///< free-exponent fit's n
  FitStatistics stats;             ///< of the Hertz fit on the used rows
  std::vector<char> used;          ///< per row: part of the fit
  size_t rows_used = 0;
  size_t rows_unloading = 0;       ///< rows after the largest displacement (ignored)
  std::optional<YieldKnee> knee;
  double force_offset_N = 0;       ///< mean force before contact
  Eigen::VectorXd model_force_N;   ///< Hertz model at every row's displacement
  std::vector<std::string> warnings;
};

/// Throws InputError (field "column 'force_N'" or "column 'displacement_m'") when the data
/// cannot be fitted: too few rows, no positive force, too few rows in contact.
NormalFit fit_normal(const Eigen::VectorXd& displacement_m, const Eigen::VectorXd& force_N,
                     const IndentationGeometry& geometry, const NormalFitOptions& opt = {});

/// The knee rule on its own (rows in `used` only), given the onset. Exposed for the tests.
std::optional<YieldKnee> find_yield_knee(const Eigen::VectorXd& d, const Eigen::VectorXd& F,
                                         const std::vector<char>& used, double onset_m, double knee_exponent,
                                         double confidence);

}  // namespace softgrasp

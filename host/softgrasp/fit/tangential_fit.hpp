#pragma once
// `softgrasp fit tangential`: tangential stiffness and friction from a normal preload followed by
// a tangential displacement until slip (proposal 3.5.1 objectives 1-2, 3.5.2: "applying normal
// displacement at the normal direction, and then at the perpendicular direction until slip is
// achieved. Slip is detected when the perpendicular force measurement is decreasing").
//
// Model (contact/tangential.hpp): at constant normal force P the tangential force follows
// Cattaneo-Mindlin partial slip, Q = mu P [1 - (1 - x/x_max)^(3/2)], x_max = 3 mu P / (16 G* a),
// whose initial slope is Mindlin's no-slip stiffness k_t = 8 G* a (and, on a proportional path,
// Walton's law A.7, integrated from the same stiffness). x is the tangential displacement from
// the first row. The contact radius a per row comes from
//   - a column normal_displacement_m (a = sqrt(a b) of the Hertz ellipse at that penetration:
//     geometry only), or
//   - the normal fit's E* (--E-star-Pa or --material: a from Hertz at the row's normal force);
// with neither, only k_t = 8 G* a at the mean preload is reported (scaling a ~ P^(1/3)).
// (G*, mu) by Levenberg-Marquardt on the rows up to the slip peak; G* -> the fruit's G given nu
// and the indenter (indentation.hpp).
//
// Slip onset (the proposal's rule): Q smoothed by a moving average of w = max(3, n/50) rows;
// the peak is its maximum; slip starts at the first row whose smoothed force is within
// 2 sigma/sqrt(w) of the peak (sigma: the noise, from the median absolute first difference),
// i.e. where the force stops rising. mu_slip = smoothed Q / P there. After the peak, the mean
// Q/P of the rows past one window is the kinetic coefficient.
//
// Consistency with the normal fit (both given): the fitted G* against G* predicted from
// E = E*(1 - nu^2) (indenter removed) and nu; for a rigid indenter E*/G* = 2 (2 - nu)/(1 - nu),
// so the pair implies nu = (r - 4)/(r - 2), r = E*/G*.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "softgrasp/fit/indentation.hpp"
#include "softgrasp/fit/least_squares.hpp"

namespace softgrasp {

struct TangentialFitOptions {
  double nu = 0.35;
  std::optional<double> E_star_Pa;   ///< from the normal fit
  double confidence = 0.95;
};

struct TangentialFit {
  bool contact_radius_known = false;   ///< G* fitted (else only k_t)
  ParamEstimate G_star_Pa;             ///< effective tangential modulus (when known)
  ParamEstimate G_Pa;                  ///< fruit's shear modulus (indenter removed, given nu)
  ParamEstimate mu;                    ///< friction from the partial-slip fit
  ParamEstimate kt_N_per_m;            ///< initial (Mindlin) stiffness at the mean preload
  double preload_N = 0;                ///< mean normal force over the fitted rows
  double contact_radius_m = 0;         ///< sqrt(a b) at the mean preload (when known)
  size_t slip_row = 0;                 ///< first row of slip (the force stops rising)
  size_t peak_row = 0;                 ///< row of the smoothed peak
  double mu_slip = 0;                  ///< Q/P at slip onset (the proposal's rule)
  double mu_slip_std = 0;              ///< its standard error from the noise
  std::optional<double> mu_kinetic;    ///< mean Q/P after the peak
  double noise_N = 0;                  ///< estimated force noise sigma
  FitStatistics stats;
  std::vector<char> used;
  Eigen::VectorXd model_force_N;       ///< partial-slip model at every row (saturated past slip)
  std::optional<ParamEstimate> G_star_ratio;   ///< fitted / predicted from the normal fit
  std::optional<ParamEstimate> implied_nu;     ///< rigid indenter only
  std::vector<std::string> warnings;
};

/// normal_displacement_m may be empty (no such column).
TangentialFit fit_tangential(const Eigen::VectorXd& normal_force_N, const Eigen::VectorXd& tangential_displacement_m,
                             const Eigen::VectorXd& tangential_force_N, const Eigen::VectorXd& normal_displacement_m,
                             const IndentationGeometry& geometry, const TangentialFitOptions& opt = {});

}  // namespace softgrasp

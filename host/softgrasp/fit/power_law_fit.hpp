#pragma once
// Soft-fingertip calibration (`softgrasp fit fingertip`): the Xydas-Kao power law of the contact
// radius, a = c N^gamma (Xydas & Kao 1999: gamma in [0, 1/3], 1/3 = Hertz), by
// least squares on ln a = ln c + gamma ln N with intervals (least_squares.hpp); c's interval is
// exp of ln c's.
//
// With the fingertip's radius R (a hemisphere pressed on a rigid flat), the Hertz reading of the
// same data: gamma fixed at 1/3, ln c3 = mean(ln a - ln N / 3), and a = (3 N R / (4 E*))^(1/3)
// gives E* = 3 R / (4 c3^3), E = E* (1 - nu^2): a fingertip material for the eval schema.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "softgrasp/fit/least_squares.hpp"

namespace softgrasp {

struct PowerLawFitOptions {
  std::optional<double> fingertip_radius_m;
  double nu = 0.49;                   ///< silicone (assumed 0.45-0.49)
  double confidence = 0.95;
};

struct PowerLawFit {
  ParamEstimate gamma;
  ParamEstimate c;                    ///< [m N^-gamma]
  ParamEstimate log_c;
  FitStatistics stats;                ///< in log space
  std::optional<ParamEstimate> E_star_Pa, E_Pa;   ///< the Hertz reading (radius given)
  Eigen::VectorXd model_radius_m;     ///< c N^gamma per row
  std::vector<std::string> warnings;
};

/// Throws InputError naming the row and column of a non-positive radius or force.
PowerLawFit fit_power_law(const Eigen::VectorXd& contact_radius_m, const Eigen::VectorXd& normal_force_N,
                          const PowerLawFitOptions& opt = {});

}  // namespace softgrasp

#pragma once
// A superquadric fitted to a point cloud or mesh vertices: `softgrasp fit shape SCAN.ply`.
//
// Least squares on the inside-outside function (Solina & Bajcsy, IEEE PAMI 12(2), 1990; as
// used on sweet-pepper scans by Lehnert et al., IEEE RA-L 2(2), 2017), in its radial-distance
// form (Jaklic, Leonardis & Solina 2000, section 4.3), which is in metres and unbiased for
// elongated shapes:
//     d_i = |x_i| (1 - F(x_i)^(-e1/2)),   x_i = R^T (p_i - t)
// over 11 parameters: position t, orientation R (rotation vector about a PCA start frame),
// log semi-axes (a, b, c > 0) and exponents e1, e2 in [0.1, 2] (projected). Levenberg-
// Marquardt (Marquardt's diagonal scaling, forward-difference Jacobian) from three starts —
// each principal axis of the cloud as the superquadric's z (the e1 axis) — semi-axes from the
// cloud's second moments (a surface sample of an ellipsoid has E[x^2] = a^2 / 3), exponents 1;
// the lowest residual wins. The fitted object frame has its origin at the superquadric's centre
// and its axes along a, b, c, as the planner expects.
//
// The frame's sense is a choice (a superquadric is symmetric about each of its axes: half a turn
// about one leaves the shape unchanged), and the planner's designer constraints depend on it (a
// stem exclusion `axis: [0, 0, 1]` guards +z). It is made so: z towards `up` when one is given
// (the stem end, in scan coordinates), else z's largest scan component positive (a scan taken
// stem up, as turntable and hand-held scanners usually take fruit, keeps the stem at +z); then x's
// largest scan component positive; y = z x x. Without this the principal axes' signs fell as
// the eigen solver left them (the pepper scan came out with +z at the blossom end).

#include <Eigen/Core>
#include <vector>

#include "softgrasp/geometry/superquadric.hpp"

namespace softgrasp {

struct ShapeFitOptions {
  int max_points = 2000;       ///< subsample (deterministic stride) used by the optimiser
  int max_iterations = 80;     ///< per start
  Eigen::Vector3d up_scan = Eigen::Vector3d::Zero();  ///< the object's +z side (scan coordinates); zero: the scan's axes decide
};

struct ShapeFit {
  Superquadric shape;
  Eigen::Matrix3d R_scan_object = Eigen::Matrix3d::Identity();  ///< object axes in scan coordinates (columns)
  Eigen::Vector3d t_scan_m = Eigen::Vector3d::Zero();           ///< object origin in scan coordinates [m]
  double rms_residual_m = 0;   ///< RMS radial distance over every point [m]
  double max_residual_m = 0;   ///< largest |radial distance| [m]
  int points = 0;              ///< points of the cloud
  int iterations = 0;          ///< LM iterations of the winning start
  bool converged = false;
  double up_angle_deg = 0;     ///< angle between the fitted z and options.up_scan (0 when none was given)
};

/// Turns the frame R (object axes as columns, right-handed) by half-turns about its own axes so
/// that z points towards `up` (or, for up = 0, z's largest component is positive) and then x's
/// largest component is positive. The superquadric in R is unchanged.
void orient_superquadric_frame(Eigen::Matrix3d& R, const Eigen::Vector3d& up);

/// Throws std::invalid_argument for fewer than 11 points or non-finite points.
ShapeFit fit_superquadric(const std::vector<Eigen::Vector3d>& points_m, const ShapeFitOptions& options = {});

/// Radial distance of a point (object frame) from the superquadric's surface [m] (> 0 outside).
double radial_distance_m(const Superquadric& sq, const Eigen::Vector3d& x_m);

}  // namespace softgrasp

#pragma once
// A pole- and seam-free local parametrisation of a superquadric surface for the optimiser.
//
// The (eta, omega) coordinates of geometry/superquadric.hpp have poles (eta = +-pi/2, where
// omega is undefined and dp/domega = 0) and a seam (omega = +-pi), and the signed powers have
// infinite derivatives at cos or sin = 0 when an exponent is < 1. An optimiser started near
// them crawls or stops. Instead each contact moves in a chart centred on a unit direction s0
// (a superquadric is star-shaped about its centre):
//
//   q(a, b) = s0 + a e1 + b e2,   s = q / |q|,   p(a, b) = rho(s) s,   rho(s) = F(s)^(-e1/2)
//
// (F is positively homogeneous of degree 2/e1, so F(rho s) = 1). (a, b) in R^2 covers the open
// hemisphere about s0 with no singular point; the optimiser re-centres the chart between
// restarts. Derivatives: with n the outward normal at p, keeping p on the surface gives
//
//   ds/da = (I - s s^T) e1 / |q|,   dp = rho (ds - s (n . ds) / (n . s))   (tangent projection
//   along the ray; n . s > 0 for a star-shaped surface),   dn = S dp   (Weingarten),
//
// S = k1 d1 d1^T + k2 d2 d2^T the shape operator of superquadric.hpp.

#include <Eigen/Core>

#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/geometry/surface.hpp"  // SurfaceChart, ChartPoint (shared by every surface kind)

namespace softgrasp {

/// Chart centred on the direction of p_B_m (any non-zero vector).
SurfaceChart make_chart(const Eigen::Vector3d& p_B_m);

/// Surface point at chart coordinates (a, b) (dimensionless). The superquadric's centre is the
/// origin: chart.centre_B is not used.
ChartPoint chart_point(const Superquadric& sq, const SurfaceChart& chart, double a, double b);

}  // namespace softgrasp

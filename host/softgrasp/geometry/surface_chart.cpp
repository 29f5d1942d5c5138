#include "softgrasp/geometry/surface_chart.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace softgrasp {

SurfaceChart make_chart(const Eigen::Vector3d& p_B_m) {
  SurfaceChart c;
  c.s0_B = p_B_m.normalized();
  chart_basis(c.s0_B, c.e1_B, c.e2_B);
  return c;
}

ChartPoint chart_point(const Superquadric& sq, const SurfaceChart& chart, double a, double b) {
  const Eigen::Vector3d q = chart.s0_B + a * chart.e1_B + b * chart.e2_B;
  const double qn = q.norm();
  const Eigen::Vector3d s = q / qn;
  ChartPoint cp;
  cp.sp = surface_point_at(sq, s);  // radial projection onto the surface
  const Eigen::Vector3d& n = cp.sp.n_B;
  const double rho = cp.sp.p_B_m.norm();
  const double ns = n.dot(s);
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - s * s.transpose();
  const Eigen::Matrix3d S = cp.sp.kappa1_per_m * cp.sp.d1_B * cp.sp.d1_B.transpose() +
                            cp.sp.kappa2_per_m * cp.sp.d2_B * cp.sp.d2_B.transpose();
  const Eigen::Vector3d E[2] = {chart.e1_B, chart.e2_B};
  for (int j = 0; j < 2; ++j) {
    const Eigen::Vector3d ds = P * E[j] / qn;
    const Eigen::Vector3d dp = rho * (ds - s * (n.dot(ds) / ns));
    cp.dp_dab.col(j) = dp;
    cp.dn_dab.col(j) = S * dp;
  }
  return cp;
}

}  // namespace softgrasp

// Tests for synthesis/surface_chart: the pole-free chart's points lie on the surface, and its
// analytic derivatives match central differences, including at a pole and on a seam.
#include "sg_test.hpp"

#include <cmath>

#include "softgrasp/geometry/surface_chart.hpp"

using namespace softgrasp;

static void check_chart(const Superquadric& sq, const Eigen::Vector3d& centre, double a, double b) {
  const SurfaceChart ch = make_chart(centre);
  SG_ASSERT_NEAR(ch.s0_B.dot(ch.e1_B), 0.0, 1e-14);
  SG_ASSERT_NEAR(ch.s0_B.dot(ch.e2_B), 0.0, 1e-14);
  const ChartPoint cp = chart_point(sq, ch, a, b);
  SG_ASSERT_NEAR(inside_outside(sq, cp.sp.p_B_m), 1.0, 1e-10);
  const double h = 1e-6;
  for (int d = 0; d < 2; ++d) {
    const ChartPoint up = chart_point(sq, ch, a + (d == 0 ? h : 0), b + (d == 1 ? h : 0));
    const ChartPoint dn = chart_point(sq, ch, a - (d == 0 ? h : 0), b - (d == 1 ? h : 0));
    const Eigen::Vector3d fd_p = (up.sp.p_B_m - dn.sp.p_B_m) / (2 * h);
    const Eigen::Vector3d fd_n = (up.sp.n_B - dn.sp.n_B) / (2 * h);
    // Tangency: n . dp = 0.
    SG_ASSERT_NEAR(cp.sp.n_B.dot(cp.dp_dab.col(d)), 0.0, 1e-12);
    SG_ASSERT_TRUE_MSG((fd_p - cp.dp_dab.col(d)).norm() <= 1e-6 * (1e-3 + fd_p.norm()),
                       "dp/d%c: fd (%g %g %g) analytic (%g %g %g)", d ? 'b' : 'a', fd_p[0], fd_p[1], fd_p[2],
                       cp.dp_dab(0, d), cp.dp_dab(1, d), cp.dp_dab(2, d));
    SG_ASSERT_TRUE_MSG((fd_n - cp.dn_dab.col(d)).norm() <= 1e-5 * (1e-2 + fd_n.norm()),
                       "dn/d%c: fd (%g %g %g) analytic (%g %g %g)", d ? 'b' : 'a', fd_n[0], fd_n[1], fd_n[2],
                       cp.dn_dab(0, d), cp.dn_dab(1, d), cp.dn_dab(2, d));
  }
}

static void derivatives_match_finite_differences(void** /*state*/) {
  const Superquadric ellipsoid = make_superquadric({0.05, 0.07, 0.10}, 1.0, 1.0);
  const Superquadric pepper = make_superquadric({0.04, 0.04, 0.045}, 0.8, 0.6);
  for (const Superquadric* sq : {&ellipsoid, &pepper}) {
    check_chart(*sq, Eigen::Vector3d(0.3, -0.5, 0.8), 0.2, -0.1);
    check_chart(*sq, Eigen::Vector3d(0, 0, 1), 0.05, 0.07);    // at the north pole: no singularity
    check_chart(*sq, Eigen::Vector3d(-1, 1e-9, 0.2), 0.0, 0.3); // across the omega = pi seam
  }
}

static void chart_centre_is_the_radial_projection(void** /*state*/) {
  // Sphere of radius R: the centre of the chart about direction s is R s.
  const Superquadric sphere = make_superquadric({0.04, 0.04, 0.04}, 1.0, 1.0);
  const Eigen::Vector3d s = Eigen::Vector3d(1, 2, -2).normalized();
  const ChartPoint cp = chart_point(sphere, make_chart(s), 0, 0);
  SG_ASSERT_NEAR((cp.sp.p_B_m - 0.04 * s).norm(), 0.0, 1e-12);
  // On a sphere dp/da at the centre is R e1 (|q| = 1, no projection needed).
  SG_ASSERT_NEAR((cp.dp_dab.col(0) - 0.04 * make_chart(s).e1_B).norm(), 0.0, 1e-12);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(derivatives_match_finite_differences),
      cmocka_unit_test(chart_centre_is_the_radial_projection),
  };
  return cmocka_run_group_tests_name("synthesis/surface_chart", tests, nullptr, nullptr);
}

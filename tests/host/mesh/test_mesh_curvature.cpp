// Tests for mesh/mesh_curvature: on meshed spheres and ellipsoids the quadric-fit curvatures
// converge to the analytic values as the mesh refines, at the rate h^2 of the method.
//   sphere of radius R: kappa1 = kappa2 = 1/R everywhere, normal p/R;
//   ellipsoid (a, b, c) at its axis points (closed forms of the normal sections):
//     (a, 0, 0): a/b^2 (in the xy plane), a/c^2 (xz);   (0, b, 0): b/a^2, b/c^2;
//     (0, 0, c): c/a^2, c/b^2.
#include "sg_test.hpp"

#include "softgrasp/mesh/mesh_curvature.hpp"
#include "softgrasp/mesh/test_shapes.hpp"

using namespace softgrasp;

static void sphere_curvature_converges_to_one_over_r(void** /*state*/) {
  const double R = 0.04;
  double prev = 0, prev_h = 0;
  for (int sub = 2; sub <= 5; ++sub) {
    const TriangleMesh m = superquadric_mesh(make_superquadric({R, R, R}, 1, 1), sub);
    const std::vector<VertexCurvature> k = estimate_vertex_curvatures(m);
    double err = 0, nerr = 0;
    for (size_t i = 0; i < k.size(); ++i) {
      err = std::max({err, std::fabs(k[i].kappa1_per_m * R - 1), std::fabs(k[i].kappa2_per_m * R - 1)});
      nerr = std::max(nerr, (k[i].n_B - m.vertices_m[i] / R).norm());
      assert_true(k[i].kappa1_per_m >= k[i].kappa2_per_m);
      SG_ASSERT_NEAR(k[i].d1_B.dot(k[i].n_B), 0, 1e-9);
    }
    const double h = mean_edge_length_m(m);
    if (sub > 2) {
      // h halves each step: an O(h^2) error falls ~4x (allow 2.5x for the irregular icosphere).
      SG_ASSERT_TRUE_MSG(prev / err > 2.5, "subdivision %d: error %g after %g (h %g -> %g)", sub, err, prev, prev_h, h);
    }
    prev = err;
    prev_h = h;
    if (sub == 5) {
      SG_ASSERT_TRUE_MSG(err < 2e-3, "relative curvature error %g at h = %g m", err, h);
      SG_ASSERT_TRUE_MSG(nerr < 1e-4, "normal error %g", nerr);
    }
  }
}

// Index of the mesh vertex in direction d (the icosphere has the six axis directions from
// subdivision 1 on).
static size_t vertex_towards(const TriangleMesh& m, const Eigen::Vector3d& d) {
  size_t best = 0;
  for (size_t i = 0; i < m.vertices_m.size(); ++i)
    if (m.vertices_m[i].normalized().dot(d) > m.vertices_m[best].normalized().dot(d)) best = i;
  assert_true(m.vertices_m[best].normalized().dot(d) > 1 - 1e-12);
  return best;
}

static void ellipsoid_axis_points_match_closed_forms(void** /*state*/) {
  const double a = 0.05, b = 0.04, c = 0.03;
  const Superquadric e = make_superquadric({a, b, c}, 1, 1);
  struct Axis { Eigen::Vector3d d; double k1, k2; };
  // kappa1 >= kappa2: the larger is over the smaller squared axis.
  const Axis axes[] = {{Eigen::Vector3d::UnitX(), a / (c * c), a / (b * b)},
                       {Eigen::Vector3d::UnitY(), b / (c * c), b / (a * a)},
                       {Eigen::Vector3d::UnitZ(), c / (b * b), c / (a * a)},
                       {-Eigen::Vector3d::UnitZ(), c / (b * b), c / (a * a)}};
  double prev = 0;
  for (int sub = 3; sub <= 5; ++sub) {
    const TriangleMesh m = superquadric_mesh(e, sub);
    const std::vector<VertexCurvature> k = estimate_vertex_curvatures(m);
    double err = 0;
    for (const Axis& ax : axes) {
      const VertexCurvature& v = k[vertex_towards(m, ax.d)];
      err = std::max({err, std::fabs(v.kappa1_per_m / ax.k1 - 1), std::fabs(v.kappa2_per_m / ax.k2 - 1)});
      SG_ASSERT_NEAR(std::fabs(v.n_B.dot(ax.d)), 1, 1e-6);
    }
    if (sub > 3) SG_ASSERT_TRUE_MSG(prev / err > 2.5, "subdivision %d: axis-point error %g after %g", sub, err, prev);
    prev = err;
    if (sub == 5) SG_ASSERT_TRUE_MSG(err < 5e-3, "relative error %g at the axis points", err);
  }
  // Everywhere else: against the implicit-function curvatures of geometry/superquadric.
  const TriangleMesh m = superquadric_mesh(e, 5);
  const std::vector<VertexCurvature> k = estimate_vertex_curvatures(m);
  double err = 0;
  for (size_t i = 0; i < k.size(); ++i) {
    const SurfacePoint sp = surface_point_at(e, m.vertices_m[i]);
    err = std::max({err, std::fabs(k[i].kappa1_per_m / sp.kappa1_per_m - 1), std::fabs(k[i].kappa2_per_m / sp.kappa2_per_m - 1)});
  }
  SG_ASSERT_TRUE_MSG(err < 2e-2, "largest relative curvature error over the ellipsoid %g", err);
}

static void noise_is_averaged_by_wider_rings(void** /*state*/) {
  // A 40 mm sphere with 20 um radial noise: the two-ring fit stays within 15 % of 1/R on
  // average, and three rings do better.
  const double R = 0.04;
  TriangleMesh m = superquadric_mesh(make_superquadric({R, R, R}, 1, 1), 4);
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0.0, 20e-6);
  for (auto& v : m.vertices_m) v *= 1 + N(rng) / R;
  double mean2 = 0, mean3 = 0;
  CurvatureOptions o3;
  o3.rings = 3;
  const auto k2 = estimate_vertex_curvatures(m), k3 = estimate_vertex_curvatures(m, o3);
  for (size_t i = 0; i < k2.size(); ++i) {
    mean2 += std::fabs(0.5 * (k2[i].kappa1_per_m + k2[i].kappa2_per_m) * R - 1);
    mean3 += std::fabs(0.5 * (k3[i].kappa1_per_m + k3[i].kappa2_per_m) * R - 1);
  }
  mean2 /= static_cast<double>(k2.size());
  mean3 /= static_cast<double>(k3.size());
  SG_ASSERT_TRUE_MSG(mean2 < 0.15, "two-ring mean error %g", mean2);
  SG_ASSERT_TRUE_MSG(mean3 < mean2, "three rings %g not better than two %g", mean3, mean2);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(sphere_curvature_converges_to_one_over_r),
      cmocka_unit_test(ellipsoid_axis_points_match_closed_forms),
      cmocka_unit_test(noise_is_averaged_by_wider_rings),
  };
  return cmocka_run_group_tests_name("mesh/mesh_curvature", tests, nullptr, nullptr);
}

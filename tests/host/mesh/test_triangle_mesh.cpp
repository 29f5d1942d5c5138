// Tests for mesh/triangle_mesh: the checks name each defect (empty, degenerate, open, flipped,
// inside-out, several pieces, wrong units, not star-shaped); volume, centroid and second moment
// match closed forms; welding merges STL-style duplicated corners.
#include "sg_test.hpp"

#include "softgrasp/mesh/test_shapes.hpp"
#include "softgrasp/mesh/triangle_mesh.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;

static void expect_rejected(const TriangleMesh& m, const char* words) {
  try {
    check_closed_mesh(m);
  } catch (const std::invalid_argument& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find(words) != std::string::npos, "message '%s' lacks '%s'", e.what(), words);
    return;
  }
  fail_msg("accepted a mesh that should fail with '%s'", words);
}

// The unit cube scaled by s [m], 12 outward triangles.
static TriangleMesh cube(double s) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices_m.push_back(s * Eigen::Vector3d(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

static void a_closed_sphere_passes(void** /*state*/) {
  TriangleMesh m = icosphere(3);
  for (auto& v : m.vertices_m) v *= 0.04;
  check_closed_mesh(m);
  check_closed_mesh(cube(0.05));
}

static void each_defect_is_named(void** /*state*/) {
  TriangleMesh base = icosphere(2);
  for (auto& v : base.vertices_m) v *= 0.04;
  expect_rejected(TriangleMesh{}, "empty");
  TriangleMesh open = base;
  open.triangles.pop_back();
  expect_rejected(open, "open");
  TriangleMesh flipped = base;
  std::swap(flipped.triangles[7][1], flipped.triangles[7][2]);
  expect_rejected(flipped, "inconsistent normals: triangle 7");
  TriangleMesh inside = base;
  for (auto& t : inside.triangles) std::swap(t[1], t[2]);
  expect_rejected(inside, "inside-out");
  TriangleMesh mm = base;  // a 40 mm sphere read as metres
  for (auto& v : mm.vertices_m) v *= 1000;
  expect_rejected(mm, "wrong units");
  TriangleMesh two = base;
  const int n = static_cast<int>(two.vertices_m.size());
  for (const auto& v : base.vertices_m) two.vertices_m.push_back(v + Eigen::Vector3d(0.1, 0, 0));
  for (const auto& t : base.triangles) two.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  expect_rejected(two, "2 separate pieces");
  TriangleMesh degenerate = base;
  degenerate.triangles[0][1] = degenerate.triangles[0][0];
  expect_rejected(degenerate, "degenerate");
  // A fold: one vertex pulled through the centre to 0.3 R on the other side; its triangles
  // face away from the centroid (a ray from it crosses the surface three times). A pit to
  // 0.1 R is still seen from the centroid and passes.
  TriangleMesh pit = base;
  pit.vertices_m[0] *= 0.1;
  check_closed_mesh(pit);
  pit.vertices_m[0] *= -3.0;
  expect_rejected(pit, "not star-shaped");
}

static void volume_centroid_and_moments_match_closed_forms(void** /*state*/) {
  const double s = 0.05;
  TriangleMesh c = cube(s);
  for (auto& v : c.vertices_m) v += Eigen::Vector3d(0.01, -0.02, 0.03);
  SG_ASSERT_REL(mesh_volume_m3(c), s * s * s, 1e-12);
  const Eigen::Vector3d g = mesh_centroid_m(c);
  SG_ASSERT_NEAR(g.x(), 0.01 + s / 2, 1e-15);
  SG_ASSERT_NEAR(g.y(), -0.02 + s / 2, 1e-15);
  SG_ASSERT_NEAR(g.z(), 0.03 + s / 2, 1e-15);
  // About the origin: integral x^2 dV over [x0, x0 + s] x ... = s^2 (x1^3 - x0^3) / 3.
  const Eigen::Matrix3d C = mesh_second_moment_m5(c);
  const double x0 = 0.01, x1 = x0 + s, y0 = -0.02, y1 = y0 + s;
  SG_ASSERT_REL(C(0, 0), s * s * (x1 * x1 * x1 - x0 * x0 * x0) / 3, 1e-12);
  SG_ASSERT_REL(C(0, 1), s * (x1 * x1 - x0 * x0) / 2 * (y1 * y1 - y0 * y0) / 2, 1e-12);
  // A meshed sphere's volume converges to 4/3 pi R^3 from below (inscribed), error ~ h^2.
  double prev = 1;
  for (int sub = 2; sub <= 5; ++sub) {
    TriangleMesh m = icosphere(sub);
    const double err = 1 - mesh_volume_m3(m) / (4.0 / 3 * kPi);
    assert_true(err > 0);
    if (sub > 2) SG_ASSERT_TRUE_MSG(prev / err > 3.5, "volume error ratio %g at subdivision %d", prev / err, sub);
    prev = err;
  }
}

static void welding_merges_duplicated_corners(void** /*state*/) {
  const TriangleMesh c = cube(0.05);
  TriangleMesh soup;  // every triangle with its own three corners, as STL stores them
  for (const auto& t : c.triangles) {
    const int b = static_cast<int>(soup.vertices_m.size());
    for (int v : t) soup.vertices_m.push_back(c.vertices_m[static_cast<size_t>(v)]);
    soup.triangles.push_back({b, b + 1, b + 2});
  }
  expect_rejected(soup, "open");
  const TriangleMesh w = weld_vertices(soup);
  assert_int_equal(static_cast<int>(w.vertices_m.size()), 8);
  check_closed_mesh(w);
  SG_ASSERT_NEAR(mean_edge_length_m(c), 0.05 * (2 + std::sqrt(2.0)) / 3, 1e-15);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(a_closed_sphere_passes),
      cmocka_unit_test(each_defect_is_named),
      cmocka_unit_test(volume_centroid_and_moments_match_closed_forms),
      cmocka_unit_test(welding_merges_duplicated_corners),
  };
  return cmocka_run_group_tests_name("mesh/triangle_mesh", tests, nullptr, nullptr);
}

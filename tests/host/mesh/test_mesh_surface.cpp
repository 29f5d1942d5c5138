// Tests for mesh/mesh_surface: closest points against brute force and the sphere's distance;
// chart derivatives against finite differences; volume and inertia of a meshed ellipsoid
// against closed forms; near-uniform node sampling; and synthesis on a meshed ellipsoid
// agreeing with the superquadric planner within the mesh error.
#include "sg_test.hpp"

#include "softgrasp/mesh/mesh_surface.hpp"
#include "softgrasp/mesh/test_shapes.hpp"
#include "softgrasp/io/presets.hpp"
#include "softgrasp/synthesis/planner.hpp"
#include "softgrasp/synthesis/surface_sampling.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;

static MeshSurface meshed(const Superquadric& sq, int sub) { return MeshSurface(superquadric_mesh(sq, sub), MeshSource{"test", "m"}); }

static void closest_point_matches_brute_force_and_the_sphere(void** /*state*/) {
  const double R = 0.04;
  const MeshSurface s = meshed(make_superquadric({R, R, R}, 1, 1), 4);
  const double sagitta = std::pow(mean_edge_length_m(s.mesh()), 2) / (8 * R) * 2;  // chord depth bound (x2 margin)
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-0.07, 0.07);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d q(U(rng), U(rng), U(rng));
    const ClosestPoint cp = s.closest(q);
    // Brute force over every triangle, by sampling each densely enough: the tree's answer is
    // never farther than any sampled point.
    double best = 1e9;
    for (const auto& t : s.mesh().triangles)
      for (int i = 0; i <= 4; ++i)
        for (int j = 0; i + j <= 4; ++j) {
          const Eigen::Vector3d p = s.mesh().vertices_m[static_cast<size_t>(t[0])] +
                                    i / 4.0 * (s.mesh().vertices_m[static_cast<size_t>(t[1])] - s.mesh().vertices_m[static_cast<size_t>(t[0])]) +
                                    j / 4.0 * (s.mesh().vertices_m[static_cast<size_t>(t[2])] - s.mesh().vertices_m[static_cast<size_t>(t[0])]);
          best = std::min(best, (p - q).norm());
        }
    SG_ASSERT_TRUE_MSG(std::fabs(cp.signed_distance_m) <= best + 1e-12, "tree %g > sampled %g", std::fabs(cp.signed_distance_m), best);
    // The sphere: signed distance |q| - R, up to the chords' depth.
    SG_ASSERT_NEAR(cp.signed_distance_m, q.norm() - R, sagitta);
    SG_ASSERT_NEAR((cp.p_B_m - q).norm(), std::fabs(cp.signed_distance_m), 1e-12);
  }
}

static void chart_derivatives_match_finite_differences(void** /*state*/) {
  const MeshSurface s = meshed(make_superquadric({0.05, 0.04, 0.035}, 1, 1), 4);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3d d = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    const SurfaceChart ch = s.chart_at(d * 0.04);
    const double a = 0.3 * U(rng), b = 0.3 * U(rng), h = 1e-7;
    const ChartPoint c = s.chart_point(ch, a, b);
    for (int k = 0; k < 2; ++k) {
      const ChartPoint p = s.chart_point(ch, a + (k == 0 ? h : 0), b + (k == 1 ? h : 0));
      const ChartPoint m = s.chart_point(ch, a - (k == 0 ? h : 0), b - (k == 1 ? h : 0));
      const Eigen::Vector3d dp = (p.sp.p_B_m - m.sp.p_B_m) / (2 * h), dn = (p.sp.n_B - m.sp.n_B) / (2 * h);
      // Skip the rare sample whose stencil straddles a triangle edge (a kink by design).
      if ((dp - c.dp_dab.col(k)).norm() > 1e-3 * c.dp_dab.col(k).norm()) continue;
      SG_ASSERT_NEAR((dn - c.dn_dab.col(k)).norm(), 0, 1e-5 * (1 + c.dn_dab.col(k).norm()));
      ++checked;
    }
    // The chart's point lies on the ray from the centre and on the mesh.
    SG_ASSERT_NEAR(std::fabs(s.closest(c.sp.p_B_m).signed_distance_m), 0, 1e-12);
    SG_ASSERT_NEAR(c.sp.p_B_m.normalized().dot((ch.s0_B + a * ch.e1_B + b * ch.e2_B).normalized()), 1, 1e-12);
  }
  SG_ASSERT_TRUE_MSG(checked > 100, "only %d derivative samples inside triangles", checked);
}

static void volume_and_inertia_match_the_ellipsoid(void** /*state*/) {
  const double a = 0.05, b = 0.04, c = 0.035, mass = 0.2;
  const MeshSurface s = meshed(make_superquadric({a, b, c}, 1, 1), 5);
  SG_ASSERT_REL(s.volume_m3(), 4.0 / 3 * kPi * a * b * c, 2e-3);
  const Eigen::Matrix3d I = s.inertia_kg_m2(mass);
  SG_ASSERT_REL(I(0, 0), mass / 5 * (b * b + c * c), 3e-3);
  SG_ASSERT_REL(I(1, 1), mass / 5 * (a * a + c * c), 3e-3);
  SG_ASSERT_REL(I(2, 2), mass / 5 * (a * a + b * b), 3e-3);
  SG_ASSERT_NEAR(I(0, 1), 0, 1e-9);
  SG_ASSERT_REL(s.extent_m(), a, 1e-9);
  SG_ASSERT_NEAR(s.centroid_in_file_m().norm(), 0, 1e-12);
}

static void nodes_are_near_uniform(void** /*state*/) {
  const MeshSurface s = meshed(make_superquadric({0.06, 0.04, 0.03}, 1, 1), 4);
  const SurfaceNodes n = sample_surface(s, 200, true);
  assert_false(n.symmetric);
  assert_int_equal(static_cast<int>(n.points.size()), 200);
  const std::vector<double> d = nearest_neighbour_distances_m(n);
  const double lo = *std::min_element(d.begin(), d.end()), hi = *std::max_element(d.begin(), d.end());
  SG_ASSERT_TRUE_MSG(hi / lo < 2.5, "nearest-neighbour spread %g .. %g m", lo, hi);
  for (const auto& p : n.points) SG_ASSERT_NEAR(std::fabs(s.closest(p.p_B_m).signed_distance_m), 0, 1e-12);
}

static SynthesisProblem problem_on(const Superquadric& sq, std::shared_ptr<const Surface> surface) {
  const ObjectPreset* apple = find_object_preset("apple");
  SynthesisProblem p;
  p.object = grasp_object(*apple);
  p.object.shape = sq;
  p.object.surface = std::move(surface);
  p.tip = find_fingertip_preset("dragon_skin_30")->tip;
  p.mu = apple->mu;
  p.k = 3;
  p.min_distance_m = 0.02;
  p.loads = gravity_loads(apple->mass_kg, 9.81, 14, Eigen::Vector3d::Zero());
  return p;
}

static void synthesis_on_a_meshed_ellipsoid_agrees_with_the_superquadric(void** /*state*/) {
  const Superquadric e = make_superquadric({0.045, 0.04, 0.035}, 1, 1);
  const auto mesh = std::make_shared<MeshSurface>(meshed(e, 4));
  const SynthesisProblem ps = problem_on(e, nullptr), pm = problem_on(e, mesh);
  PlanOptions o;
  o.starts = 3;
  const Plan a = plan_grasp(ps, o), b = plan_grasp(pm, o);
  assert_true(a.found && b.found);
  // Mesh error: the flat triangles sit up to h^2/(8 R) inside the surface and the curvature
  // estimate is ~1e-3 off; both move the optimum by far less than 2 %.
  SG_ASSERT_REL(b.evaluation.quality, a.evaluation.quality, 0.02);
  for (const auto& sp : b.points) SG_ASSERT_NEAR(std::fabs(mesh->closest(sp.p_B_m).signed_distance_m), 0, 1e-9);
  // The exhaustive reference (over sampled vertices) agrees too, and is not better than the
  // continuous result on the same mesh.
  PlanOptions ex;
  ex.method = PlanMethod::kExhaustive;
  ex.exhaustive_nodes = 120;
  const Plan c = plan_grasp(pm, ex), d = plan_grasp(ps, ex);
  assert_true(c.found && d.found);
  SG_ASSERT_REL(c.evaluation.quality, d.evaluation.quality, 0.03);
  SG_ASSERT_TRUE_MSG(b.evaluation.quality <= c.evaluation.quality * (1 + 1e-6), "continuous %g worse than exhaustive %g",
                     b.evaluation.quality, c.evaluation.quality);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(closest_point_matches_brute_force_and_the_sphere),
      cmocka_unit_test(chart_derivatives_match_finite_differences),
      cmocka_unit_test(volume_and_inertia_match_the_ellipsoid),
      cmocka_unit_test(nodes_are_near_uniform),
      cmocka_unit_test(synthesis_on_a_meshed_ellipsoid_agrees_with_the_superquadric),
  };
  return cmocka_run_group_tests_name("mesh/mesh_surface", tests, nullptr, nullptr);
}

// Tests for geometry/composite_surface: a union of superquadrics. Volume, centroid and inertia
// of two touching spheres against closed forms; admissibility (excluded part, seams inside
// another part); closest points against the parts'; candidates only on the union's surface;
// and a plan on a fruit with an excluded peduncle that never touches it.
#include "sg_test.hpp"

#include "softgrasp/geometry/composite_surface.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/plan_input.hpp"
#include "softgrasp/io/presets.hpp"
#include "softgrasp/synthesis/planner.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;

static CompositeSurface two_spheres(double R) {
  CompositePart a{"left", make_superquadric({R, R, R}, 1, 1), Eigen::Vector3d(-R, 0, 0), false};
  CompositePart b{"right", make_superquadric({R, R, R}, 1, 1), Eigen::Vector3d(R, 0, 0), false};
  return CompositeSurface({a, b});
}

static CompositeSurface fruit_with_peduncle() {
  CompositePart body{"body", make_superquadric({0.04, 0.04, 0.04}, 1, 1), Eigen::Vector3d::Zero(), false};
  CompositePart ped{"peduncle", make_superquadric({0.005, 0.005, 0.015}, 0.3, 1.0), Eigen::Vector3d(0, 0, 0.05), true};
  return CompositeSurface({body, ped});
}

static void two_touching_spheres_volume_and_inertia(void** /*state*/) {
  const double R = 0.03, m = 0.4;
  const CompositeSurface s = two_spheres(R);
  SG_ASSERT_REL(s.volume_m3(), 2 * 4.0 / 3 * kPi * R * R * R, 0.01);
  SG_ASSERT_NEAR(s.centroid_m().norm(), 0, 1e-6);
  // Each sphere: 2/5 (m/2) R^2 about its centre; parallel axes add (m/2) R^2 about y and z.
  const Eigen::Matrix3d I = s.inertia_kg_m2(m);
  SG_ASSERT_REL(I(0, 0), 2.0 / 5 * m * R * R, 0.02);
  SG_ASSERT_REL(I(1, 1), 2.0 / 5 * m * R * R + m * R * R, 0.02);
  SG_ASSERT_REL(s.extent_m(), 2 * R, 1e-3);
}

static void admissibility_follows_the_parts(void** /*state*/) {
  const CompositeSurface s = fruit_with_peduncle();
  // The body's equator: allowed. The peduncle's side: excluded. The body's top pole lies
  // inside the peduncle (which reaches down to z = 0.035): covered, not allowed.
  assert_true(s.admissible(s.point_at(Eigen::Vector3d(0.04, 0, 0))));
  const SurfacePoint side = s.point_at(Eigen::Vector3d(0.005, 0, 0.055));
  assert_int_equal(s.part_of(side.p_B_m), 1);
  assert_false(s.admissible(side));
  SurfacePoint top = s.point_at(Eigen::Vector3d(0, 0, 0.04));
  assert_int_equal(s.part_of(top.p_B_m), 0);
  assert_false(s.admissible(top));
  // Candidates lie on the union's surface: never strictly inside another part.
  for (const auto& p : s.candidates(4000)) {
    const int i = s.part_of(p);
    SG_ASSERT_NEAR(s.radial_scale(i, p), 1, 1e-9);
    assert_true(s.radial_scale(1 - i, p) >= 1 - 1e-6);
  }
}

static void closest_point_is_the_nearest_part_point(void** /*state*/) {
  const double R = 0.03;
  const CompositeSurface s = two_spheres(R);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(-0.08, 0.08);
  for (int t = 0; t < 100; ++t) {
    const Eigen::Vector3d q(U(rng), U(rng), U(rng));
    const double dl = (q - Eigen::Vector3d(-R, 0, 0)).norm() - R, dr = (q - Eigen::Vector3d(R, 0, 0)).norm() - R;
    const ClosestPoint cp = s.closest(q);
    // Outside: the nearer sphere's distance; inside one sphere: its (negative) depth, since
    // its nearest surface point is never inside the other, touching sphere.
    SG_ASSERT_NEAR(cp.signed_distance_m, std::min(dl, dr), 1e-9);
  }
}

static void a_plan_never_touches_the_peduncle(void** /*state*/) {
  const ObjectPreset* apple = find_object_preset("apple");
  SynthesisProblem p;
  p.object = grasp_object(*apple);
  p.object.surface = std::make_shared<CompositeSurface>(fruit_with_peduncle());
  p.tip = find_fingertip_preset("dragon_skin_30")->tip;
  p.mu = apple->mu;
  p.k = 3;
  p.min_distance_m = 0.02;
  p.loads = gravity_loads(apple->mass_kg, 9.81, 8, Eigen::Vector3d::Zero());
  p.loads.push_back({"pull", wrench_of_force(Eigen::Vector3d(0, 0, 3), Eigen::Vector3d(0, 0, 0.065))});
  PlanOptions o;
  o.starts = 2;
  const Plan plan = plan_grasp(p, o);
  assert_true(plan.found);
  for (const auto& sp : plan.points) {
    assert_int_equal(p.object.surface->admissible(sp), 1);
    assert_true(sp.p_B_m.z() < 0.035);  // below the peduncle's foot
  }
  // The same sphere without the peduncle can only do as well or better (fewer restrictions).
  SynthesisProblem q = p;
  q.object.surface = nullptr;
  q.object.shape = make_superquadric({0.04, 0.04, 0.04}, 1, 1);
  const Plan free = plan_grasp(q, o);
  assert_true(free.found);
  assert_true(free.evaluation.quality <= plan.evaluation.quality * (1 + 0.02));
}

static void the_schema_reads_composites_and_names_bad_fields(void** /*state*/) {
  const std::string good =
      "object:\n  preset: apple\n  composite:\n"
      "    - {name: body, superquadric: {semi_axes_m: [0.04, 0.04, 0.04]}}\n"
      "    - {name: peduncle, superquadric: {semi_axes_m: [0.005, 0.005, 0.015], exponents: [0.3, 1]}, position_m: [0, 0, 0.05], exclude: true}\n"
      "k: 3\n";
  const PlanSetup s = read_plan_input(parse_document(good, "c.yaml"));
  const auto* c = dynamic_cast<const CompositeSurface*>(s.problem.object.surface.get());
  assert_non_null(c);
  assert_int_equal(static_cast<int>(c->parts().size()), 2);
  assert_true(c->parts()[1].exclude);
  // Moved so the union's centroid is the origin: the body sits a little below it.
  SG_ASSERT_NEAR(c->centroid_m().norm(), 0, 2e-5);
  assert_true(c->parts()[0].centre_m.z() < 0 && c->parts()[0].centre_m.z() > -1e-3);
  struct Bad { std::string doc, field, words; };
  const Bad bad[] = {
      {"object: {composite: []}\nk: 2\nmu: 0.5\nloads: [{wrench: [0, 0, -1, 0, 0, 0]}]\n", "object.composite", "empty"},
      {"object: {composite: [{superquadric: {semi_axes_m: [0.04, -1, 0.04]}}]}\nk: 2\nmu: 0.5\nloads: [{wrench: [0, 0, -1, 0, 0, 0]}]\n",
       "object.composite[0].superquadric.semi_axes_m[1]", "> 0"},
      {"object: {composite: [{superquadric: {semi_axes_m: [0.04, 0.04, 0.04]}, exclude: true}]}\nk: 2\nmu: 0.5\nloads: [{wrench: [0, 0, -1, 0, 0, 0]}]\n",
       "object.composite", "every part is excluded"},
      {"object: {composite: [{superquadric: {semi_axes_m: [0.04, 0.04, 0.04]}, colour: red}]}\nk: 2\nmu: 0.5\nloads: [{wrench: [0, 0, -1, 0, 0, 0]}]\n",
       "object.composite[0].colour", "unknown field"},
      {"object: {superquadric: {semi_axes_m: [0.04, 0.04, 0.04]}, mesh: {file: a.ply, units: m}}\nk: 2\nmu: 0.5\nloads: [{wrench: [0, 0, -1, 0, 0, 0]}]\n",
       "object", "give one shape"},
      {"object: {composite: [{superquadric: {semi_axes_m: [0.04, 0.04, 0.04]}}]}\nk: 2\nmu: 0.5\nconstraints: {fixed: [{index: 0, surface: [0, 0]}]}\n"
       "loads: [{wrench: [0, 0, -1, 0, 0, 0]}]\n", "constraints.fixed[0].surface", "point_m"},
  };
  for (const Bad& b : bad) {
    try {
      (void)read_plan_input(parse_document(b.doc, "bad.yaml"));
      fail_msg("accepted bad input for %s", b.field.c_str());
    } catch (const InputError& e) {
      SG_ASSERT_TRUE_MSG(e.field() == b.field, "expected field '%s', got '%s' (%s)", b.field.c_str(), e.field().c_str(), e.what());
      SG_ASSERT_TRUE_MSG(std::string(e.what()).find(b.words) != std::string::npos, "'%s' lacks '%s'", e.what(), b.words.c_str());
    }
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(two_touching_spheres_volume_and_inertia),
      cmocka_unit_test(admissibility_follows_the_parts),
      cmocka_unit_test(closest_point_is_the_nearest_part_point),
      cmocka_unit_test(a_plan_never_touches_the_peduncle),
      cmocka_unit_test(the_schema_reads_composites_and_names_bad_fields),
  };
  return cmocka_run_group_tests_name("geometry/composite_surface", tests, nullptr, nullptr);
}

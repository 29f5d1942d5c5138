// Tests for synthesis/planner: the multi-start plan reaches hand-derived optima, is never worse
// than the discrete search it starts from, honours the designer's constraints, and reports
// infeasible requests.
#include "sg_test.hpp"

#include <cmath>

#include "softgrasp/io/presets.hpp"
#include "softgrasp/synthesis/exhaustive_search.hpp"
#include "softgrasp/synthesis/planner.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;

static SynthesisProblem apple_problem(int k, int directions) {
  const ObjectPreset* a = find_object_preset("apple");
  SynthesisProblem p;
  p.object = grasp_object(*a);
  p.tip = find_fingertip_preset("dragon_skin_30")->tip;
  p.mu = a->mu;
  p.k = k;
  p.loads = gravity_loads(a->mass_kg, 9.81, directions, Eigen::Vector3d::Zero());
  return p;
}

static void single_load_optimum_on_a_sphere(void** /*state*/) {
  // One downward load W, k = 3 point contacts, mu = 0.4: t >= W / (k sqrt(1 + mu^2)), reached
  // below the equator at atan(1/mu) from horizontal (see test_continuous_synthesis).
  SynthesisProblem p;
  p.object.shape = make_superquadric({0.04, 0.04, 0.04}, 1, 1);
  p.mu = 0.4;
  p.k = 3;
  p.loads.push_back({"down", (Vector6d() << 0, 0, -3.0, 0, 0, 0).finished()});
  const Plan plan = plan_grasp(p, PlanOptions{});
  assert_true(plan.found);
  SG_ASSERT_REL(plan.evaluation.quality, 3.0 / (3 * std::sqrt(1 + 0.16)), 1e-5);
  assert_true(plan.winner >= 0);
  assert_int_equal(static_cast<int>(plan.local_optima.size()), static_cast<int>(plan.local_quality.size()));
}

static void continuous_is_no_worse_than_its_discrete_search(void** /*state*/) {
  const SynthesisProblem p = apple_problem(3, 26);
  const Plan plan = plan_grasp(p, PlanOptions{});
  assert_true(plan.found);
  assert_true(plan.evaluation.quality <= plan.seed_quality * (1 + 1e-12));
  // The exhaustive method over a denser node set is the reference: the continuous optimum must
  // be at least as good.
  PlanOptions ex;
  ex.method = PlanMethod::kExhaustive;
  ex.exhaustive_nodes = 60;
  const Plan ref = plan_grasp(p, ex);
  assert_true(ref.found);
  SG_ASSERT_TRUE_MSG(plan.evaluation.quality <= ref.evaluation.quality * (1 + 1e-9),
                     "continuous %g worse than exhaustive %g", plan.evaluation.quality, ref.evaluation.quality);
  // Every load's reported forces satisfy equilibrium (independent check of the plan's forces).
  for (const auto& l : plan.evaluation.loads) {
    Vector6d sum = l.w_B;
    for (size_t i = 0; i < l.contacts.size(); ++i) {
      sum.head<3>() += l.contacts[i].f_B_N;
      sum.tail<3>() += plan.points[i].p_B_m.cross(l.contacts[i].f_B_N);
    }
    assert_true(sum.norm() < 1e-6);
  }
}

static void constraints_are_honoured(void** /*state*/) {
  SynthesisProblem p = apple_problem(3, 26);
  p.min_distance_m = 0.05;
  p.exclusions.push_back({"stem", Eigen::Vector3d(0, 0, 1), 0.6});
  p.exclusions.push_back({"calyx", Eigen::Vector3d(0, 0, -1), 0.6});
  const Plan plan = plan_grasp(p, PlanOptions{});
  assert_true(plan.found);
  assert_true(min_pairwise_distance_m(plan.points) >= 0.05 * (1 - 1e-6));
  for (const auto& sp : plan.points) {
    assert_true(sp.n_B.z() <= std::cos(0.6) + 1e-6);
    assert_true(-sp.n_B.z() <= std::cos(0.6) + 1e-6);
  }
}

static void one_contact_cannot_hold_weight_in_every_orientation(void** /*state*/) {
  // A single contact cannot resist its weight pulling away from the finger.
  const Plan plan = plan_grasp(apple_problem(1, 26), PlanOptions{});
  assert_false(plan.found);
  assert_true(plan.message.find("no feasible grasp") != std::string::npos);
  // ... and why: no friction makes one contact hold a load pulling it off (no_grasp_reason).
  SG_ASSERT_TRUE_MSG(plan.message.find("no force closure") != std::string::npos, "%s", plan.message.c_str());
}

static void penetration_setpoint_inverts_hertz(void** /*state*/) {
  // The setpoint for fn must give fn back through P = (4/3) E* sqrt(R) delta^(3/2) (a sphere
  // point and a spherical tip: circular contact).
  SynthesisProblem p = apple_problem(3, 26);
  p.object.shape = make_superquadric({0.04, 0.04, 0.04}, 1, 1);
  const SurfacePoint sp = surface_point(p.object.shape, 0.3, 1.0);
  const GraspModel m = make_grasp_model(p, {sp});
  const double fn = 2.5, d = penetration_setpoint_m(m.contacts[0], fn);
  const double R = 1.0 / (25.0 + 80.0);
  const double E_star = 1.0 / ((1 - 0.385 * 0.385) / 2.0e6 + (1 - 0.49 * 0.49) / 0.9e6);
  SG_ASSERT_REL(4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(d, 1.5), fn, 1e-9);
  (void)kPi;
}

static void stiffness_objective_never_worsens_its_starts(void** /*state*/) {
  // The compass search accepts only improving moves, so each local optimum's 1/Q is at most
  // that of its start; the winner is stable and resists every load.
  SynthesisProblem p = apple_problem(3, 12);
  PlanOptions o;
  o.objective = PlanObjective::kStiffness;
  const Plan plan = plan_grasp(p, o);
  assert_true(plan.found);
  assert_true(plan.stability.evaluated && plan.stability.stable);
  assert_true(plan.evaluation.feasible);
  for (size_t s = 0; s < plan.local_quality.size(); ++s) assert_true(plan.local_quality[s] > 0);
  const double won = plan.local_quality[static_cast<size_t>(plan.winner)];
  for (double q : plan.local_quality) assert_true(won <= q);
}

static void an_optimum_on_the_spacing_bound_is_kept(void** /*state*/) {
  // Sphere R = 40 mm, k = 3, mu = 0.5, W = 2 N down, contacts at least 35 mm apart. Unspaced,
  // the optimum is W / (k sqrt(1 + mu^2)) = 0.596285 N at latitude -atan(1/mu), where three
  // contacts are only R cos(63.4 deg) sqrt(3) = 31.0 mm apart: the spacing binds. A feasible
  // layout by hand: the three on the circle where they are exactly 35 mm apart (cos(theta) =
  // 35 / (40 sqrt 3)), each pushing on its cone edge nearest the vertical, which lifts
  // fn (sin(theta) + mu cos(theta)); the radial parts cancel by symmetry: fn = W / (3 (sin + mu cos))
  // = 0.59765 N. The plan's optimum lies between the two, on the spacing bound; the discrete
  // start it improves on is 0.6669 N (a plan that throws the optimum away returns that).
  SynthesisProblem p;
  p.object.shape = make_superquadric({0.04, 0.04, 0.04}, 1, 1);
  p.mu = 0.5;
  p.k = 3;
  p.min_distance_m = 0.035;
  p.loads.push_back({"down", (Vector6d() << 0, 0, -2.0, 0, 0, 0).finished()});
  const Plan plan = plan_grasp(p, PlanOptions{});
  assert_true(plan.found);
  const double lower = 2.0 / (3 * std::sqrt(1.25));
  const double c = 0.035 / (0.04 * std::sqrt(3.0)), sn = std::sqrt(1 - c * c);
  const double upper = 2.0 / (3 * (sn + 0.5 * c));
  SG_ASSERT_TRUE_MSG(plan.evaluation.quality >= lower * (1 - 1e-9) && plan.evaluation.quality <= upper * (1 + 1e-6),
                     "quality %.9g N outside [%.9g, %.9g]", plan.evaluation.quality, lower, upper);
  assert_true(min_pairwise_distance_m(plan.points) >= 0.035 * (1 - kLayoutTolerance));
  assert_true(plan.evaluation.quality < plan.seed_quality);
  for (const auto& lo : plan.local_optima) assert_true(lo.rejected.empty());
}

static void tomato_four_contacts_converge_and_beat_exhaustive(void** /*state*/) {
  // The tomato preset at mu 0.18, k = 4 point contacts, its weight in 26 directions: every
  // start converges, and the plan is at least as good as the exhaustive search (section 3.4.1)
  // over 128 surface nodes, run here as the second method.
  const ObjectPreset* t = find_object_preset("tomato");
  SynthesisProblem p;
  p.object = grasp_object(*t);
  p.tip = find_fingertip_preset("dragon_skin_30")->tip;
  p.mu = 0.18;
  p.k = 4;
  p.loads = gravity_loads(t->mass_kg, 9.81, 26, Eigen::Vector3d::Zero());
  const Plan plan = plan_grasp(p, PlanOptions{});
  assert_true(plan.evaluation.feasible);
  for (const auto& lo : plan.local_optima) SG_ASSERT_TRUE_MSG(lo.converged, "a start ended %s", lo.status.c_str());
  ExhaustiveOptions eo;
  eo.n_nodes = 128;
  eo.quiet = true;
  const ExhaustiveResult ex = exhaustive_search(p, eo);
  assert_true(ex.feasible);
  SG_ASSERT_TRUE_MSG(plan.evaluation.quality <= ex.best.front().quality * (1 + 1e-9), "plan %.6g N, exhaustive(128) %.6g N",
                     plan.evaluation.quality, ex.best.front().quality);
}

static void fd_and_stochastic_plans_improve_on_their_discrete_search(void** /*state*/) {
  // The proposal's two numerical methods run like continuous: from the coarse search's starts,
  // each re-evaluated exactly; neither may end worse than the best discrete grasp, and the plan
  // says which method made it. With the constraints of constraints_are_honoured, they hold too.
  SynthesisProblem p = apple_problem(3, 26);
  p.min_distance_m = 0.05;
  p.exclusions.push_back({"stem", Eigen::Vector3d(0, 0, 1), 0.6});
  for (PlanMethod m : {PlanMethod::kFd, PlanMethod::kStochastic}) {
    PlanOptions o;
    o.method = m;
    o.starts = 3;
    const Plan plan = plan_grasp(p, o);
    assert_true(plan.found);
    assert_true(plan.method == m);
    assert_int_equal(static_cast<int>(plan.local_optima.size()), 3);
    SG_ASSERT_TRUE_MSG(plan.evaluation.quality <= plan.seed_quality * (1 + 1e-12), "%s: %g N worse than the discrete %g N",
                       to_string(m), plan.evaluation.quality, plan.seed_quality);
    assert_true(min_pairwise_distance_m(plan.points) >= 0.05 * (1 - 1e-9));
    for (const auto& sp : plan.points) assert_true(sp.n_B.z() <= std::cos(0.6) + 1e-6);
    for (const auto& lo : plan.local_optima) assert_true(lo.iterations > 1);
  }
  assert_string_equal(to_string(PlanMethod::kFd), "fd");
  assert_string_equal(to_string(PlanMethod::kStochastic), "stochastic");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(single_load_optimum_on_a_sphere),
      cmocka_unit_test(an_optimum_on_the_spacing_bound_is_kept),
      cmocka_unit_test(tomato_four_contacts_converge_and_beat_exhaustive),
      cmocka_unit_test(continuous_is_no_worse_than_its_discrete_search),
      cmocka_unit_test(constraints_are_honoured),
      cmocka_unit_test(one_contact_cannot_hold_weight_in_every_orientation),
      cmocka_unit_test(penetration_setpoint_inverts_hertz),
      cmocka_unit_test(stiffness_objective_never_worsens_its_starts),
      cmocka_unit_test(fd_and_stochastic_plans_improve_on_their_discrete_search),
  };
  return cmocka_run_group_tests_name("synthesis/planner", tests, nullptr, nullptr);
}

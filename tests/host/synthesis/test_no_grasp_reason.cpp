// Tests for synthesis/no_grasp_reason: when plan finds nothing it says why, with numbers that are
// derived here by hand (issue 18 item 2: plan said only "no feasible grasp").
// <regex> before cmocka (sg_test.hpp): cmocka's `fail` macro breaks libstdc++'s regex.
#include <cmath>
#include <regex>

#include "sg_test.hpp"

#include "sphere_fixture.hpp"
#include "softgrasp/synthesis/no_grasp_reason.hpp"
#include "softgrasp/synthesis/planner.hpp"

using namespace softgrasp;
using namespace sphere_fixture;

static double number_after(const std::string& text, const std::string& before) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(before + R"(([0-9.eE+-]+))"))) return NAN;
  return std::stod(m[1]);
}

// Two point contacts on the 40 mm sphere hold W = 2 N with mu = 0.5: the vertical components sum
// to W and each is at most fn sqrt(1 + mu^2), so some contact needs fn >= W / (2 sqrt(1.25)) =
// 0.894 N. A damage limit of 0.2 N binds.
static void a_binding_damage_limit_is_named_with_its_numbers(void** /*state*/) {
  SynthesisProblem p = sphere_problem(2);
  p.object.damage.max_normal_force_N = 0.2;
  PlanOptions o;
  o.quiet = true;
  const Plan plan = plan_grasp(p, o);
  assert_false(plan.found);
  const std::string& m = plan.message;
  SG_ASSERT_TRUE_MSG(m.find("the damage limit binds") != std::string::npos, "%s", m.c_str());
  const double need = number_after(m, "needs at least "), limit = number_after(m, R"(\(limit )");
  SG_ASSERT_TRUE_MSG(need >= kW / (2 * std::sqrt(1 + kMu * kMu)) - 1e-6 && std::fabs(limit - 0.2) < 1e-9, "need %g, limit %g: %s", need, limit,
                     m.c_str());
}

// Both contacts confined to the cap of normals within a = 0.5 rad of +z (patches): a contact at
// colatitude theta pushes up at most fn (mu sin theta - cos theta), so holding the weight needs
// mu > cot(theta) >= cot(0.5) = 1.83. With mu = 0.5 the reason is friction; of the factors tried
// (x1.5, 2, 3, 5: mu 0.75, 1, 1.5, 2.5) the first above 1.83 is 2.5; and with it a grasp exists.
static void too_little_friction_is_named_with_the_friction_needed(void** /*state*/) {
  SynthesisProblem p = sphere_problem(2);
  p.patches = {FingerPatch{{0, 0, 1}, 0.5}, FingerPatch{{0, 0, 1}, 0.5}};
  PlanOptions o;
  o.quiet = true;
  const Plan plan = plan_grasp(p, o);
  assert_false(plan.found);
  const std::string& m = plan.message;
  SG_ASSERT_TRUE_MSG(m.find("friction too low") != std::string::npos, "%s", m.c_str());
  const double mu = number_after(m, "one does with mu = ");
  SG_ASSERT_TRUE_MSG(std::fabs(mu - 2.5) < 1e-9 && 1 / std::tan(0.5) < mu, "mu %g: %s", mu, m.c_str());
  p.mu = mu;
  SG_ASSERT_TRUE_MSG(plan_grasp(p, o).found, "the friction it names finds no grasp either (%s)", m.c_str());
}

// A pure torque about the line through two point contacts is resisted by neither (their forces
// act along lines through the contacts); torques about all three axes, both signs, leave no
// layout of two point contacts at any friction.
static void no_force_closure_is_said_as_such(void** /*state*/) {
  SynthesisProblem p = sphere_problem(2);
  p.loads.clear();
  for (int a = 0; a < 3; ++a)
    for (const double s : {1.0, -1.0}) {
      Vector6d w = Vector6d::Zero();
      w[3 + a] = s * 0.05;
      p.loads.push_back({"torque" + std::to_string(a) + (s > 0 ? "+" : "-"), w});
    }
  PlanOptions o;
  o.quiet = true;
  o.method = PlanMethod::kExhaustive;
  o.exhaustive_nodes = 60;
  const std::string m = explain_no_grasp(p, 60, o);
  SG_ASSERT_TRUE_MSG(m.find("no force closure") == 0 && m.find("2 contacts") != std::string::npos, "%s", m.c_str());
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(a_binding_damage_limit_is_named_with_its_numbers),
      cmocka_unit_test(too_little_friction_is_named_with_the_friction_needed),
      cmocka_unit_test(no_force_closure_is_said_as_such),
  };
  return cmocka_run_group_tests_name("synthesis/no_grasp_reason", tests, nullptr, nullptr);
}

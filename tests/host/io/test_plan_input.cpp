// Tests for io/plan_input: defaults, constraints read into the problem, bad input named.
#include "sg_test.hpp"
#include "input_error_check.hpp"

#include <string>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/plan_input.hpp"

using namespace softgrasp;

static PlanSetup read(const std::string& text) { return read_plan_input(parse_document(text, "p.yaml")); }

static void defaults(void** /*state*/) {
  const PlanSetup s = read("object: {preset: apple}\n");
  assert_int_equal(s.problem.k, 3);
  SG_ASSERT_NEAR(s.problem.mu, 0.36, 0);             // from the preset
  assert_int_equal(static_cast<int>(s.problem.loads.size()), 26 + 26);  // weight + shaking
  // The shaking loads are the weight minus m a, |a| = 3 m/s^2.
  const Eigen::Vector3d weight(0, 0, -0.230 * kStandardGravity_m_s2);
  SG_ASSERT_NEAR((Eigen::Vector3d(s.problem.loads[30].w_B.head<3>()) - weight).norm(), 0.230 * 3.0, 1e-12);
  assert_true(s.options.method == PlanMethod::kContinuous);
  assert_string_equal(s.fingertip_name.c_str(), "dragon_skin_30");
}

static void constraints_are_read(void** /*state*/) {
  const PlanSetup s = read(R"(
object: {preset: sweet_pepper}
k: 3
model: soft
criterion: l2
loads: [{family: gravity, directions: 10}]
constraints:
  min_distance_m: 0.02
  exclusions: [{label: peduncle, axis: [0, 0, 1], half_angle_rad: 0.5}]
  patches: [null, {axis: [1, 0, 0], half_angle_rad: 1.2}, null]
  fixed: [{index: 2, surface: [0.1, 0.2]}]
method: exhaustive
nodes: 300
)");
  const SynthesisProblem& p = s.problem;
  assert_true(p.model == ContactModel::kSoft);
  assert_true(p.criterion == Criterion::kL2);
  SG_ASSERT_NEAR(p.min_distance_m, 0.02, 0);
  assert_int_equal(static_cast<int>(p.exclusions.size()), 1);
  assert_string_equal(p.exclusions[0].label.c_str(), "peduncle");
  assert_false(p.patches[0].has_value());
  SG_ASSERT_NEAR(p.patches[1]->half_angle_rad, 1.2, 0);
  assert_int_equal(p.fixed[0].index, 2);
  assert_true(s.options.method == PlanMethod::kExhaustive);
  assert_int_equal(s.options.exhaustive_nodes, 300);
}

static void expect_field_error(const std::string& text, const char* field, const char* words) {
  expect_input_error(read, text, field, words);
}

static void bad_inputs_name_their_field(void** /*state*/) {
  expect_field_error("k: 3\n", "object", "missing required field");
  expect_field_error("object: {preset: apple}\nk: 0\n", "k", "whole number in [1, 8]");
  expect_field_error("object: {preset: apple}\nk: 2.5\n", "k", "whole number");
  expect_field_error("object: {preset: apple}\nmethod: random\n", "method", "continuous, exhaustive, fd or stochastic");
  expect_field_error("object: {preset: apple}\nconstraints: {exclusions: [{axis: [0, 0, 2], half_angle_rad: 0.3}]}\n",
                     "constraints.exclusions[0].axis", "unit vector");
  expect_field_error("object: {preset: apple}\nconstraints: {patches: [null]}\n", "constraints.patches", "one entry per contact");
  expect_field_error("object: {preset: apple}\nconstraints: {fixed: [{index: 5, surface: [0, 0]}]}\n",
                     "constraints.fixed[0].index", "whole number in [0, 2]");
  expect_field_error("object: {preset: apple}\nconstraints: {min_distance_m: -1}\n", "constraints.min_distance_m", ">= 0");
  expect_field_error("object: {superquadric: {semi_axes_m: [0.04, 0.04, 0.04]}, mu: 0.5}\n", "", "needs object.mass_kg");
  expect_field_error("object: {preset: apple}\nspeed: fast\n", "speed", "unknown field");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(defaults),
      cmocka_unit_test(constraints_are_read),
      cmocka_unit_test(bad_inputs_name_their_field),
  };
  return cmocka_run_group_tests_name("io/plan_input", tests, nullptr, nullptr);
}

// Tests for sim/hold_test: a two-finger plan that holds its load, the same plan with a too small
// penetration (not enough grip for friction to carry the weight), and a document that is no plan.
#include "sg_test.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/sim/hold_test.hpp"

using namespace softgrasp;

namespace {

constexpr double kR = 0.04, kTip = 0.0125, kMass = 0.2, kMu = 0.5, kG = 9.80665;

// Circular Hertz between the sphere and the tip (Johnson 1985): delta = (9 P^2 / (16 E*^2 R))^(1/3).
double penetration_for(double P) {
  const double E_star = 1.0 / ((1 - 0.35 * 0.35) / 2e6 + (1 - 0.49 * 0.49) / 0.9e6);
  const double R = kR * kTip / (kR + kTip);
  return std::cbrt(9.0 * P * P / (16.0 * E_star * E_star * R));
}

// A softgrasp-plan/1 document, as `softgrasp plan --out` writes it (the fields the hold test reads):
// antipodal contacts on the x axis, the weight along -z carried by friction, which needs
// fn >= m g / (2 mu) = 1.96 N at each contact.
nlohmann::json two_finger_plan(double fn_N) {
  using nlohmann::json;
  json input = {
      {"object", {{"superquadric", {{"semi_axes_m", {kR, kR, kR}}, {"exponents", {1.0, 1.0}}}},
                  {"material", {{"E_Pa", 2e6}, {"nu", 0.35}}},
                  {"mass_kg", kMass},
                  {"mu", kMu},
                  {"damage", {{"max_normal_force_N", 10.0}}}}},
      {"fingertip", {{"radius_m", kTip}, {"material", {{"E_Pa", 0.9e6}, {"nu", 0.49}}}}},
      {"contacts", {{{"point_m", {kR, 0, 0}}, {"push_dir", {-1, 0, 0}}}, {{"point_m", {-kR, 0, 0}}, {"push_dir", {1, 0, 0}}}}},
      {"loads", {{{"label", "weight"}, {"wrench", {0, 0, -kMass * kG, 0, 0, 0}}}}}};
  json contacts = json::array();
  for (int s : {1, -1})
    contacts.push_back({{"point_m", {s * kR, 0, 0}}, {"push_dir", {-s, 0, 0}}, {"mu", kMu},
                        {"penetration_setpoint_m", penetration_for(fn_N)}, {"planned_normal_force_N", fn_N}});
  return {{"format", "softgrasp-plan/1"}, {"contacts", contacts}, {"input", input}};
}

}  // namespace

static void a_plan_with_enough_grip_holds(void**) {
  const HoldRig rig = make_hold_rig(two_finger_plan(4.0), HoldOptions{});
  // Settled: the two tips squeeze with the planned 4 N (the servo offset compensates its deflection).
  SG_ASSERT_REL(rig.settled.contacts[0].fn_N, 4.0, 0.02);
  SG_ASSERT_REL(rig.settled.contacts[1].fn_N, 4.0, 0.02);
  const HoldReport r = run_hold_test(rig);
  assert_true(r.all_held);
  assert_true(r.all_within_damage);
  const HoldLoadResult& l = r.loads[0];
  assert_true(l.held);
  assert_true(l.displacement_m < 1e-3);
  // Each contact carries half the weight tangentially; the peak normal force stays near the grip.
  for (const HoldContactResult& c : l.contacts) {
    assert_false(c.lost);
    assert_true(c.peak_fn_N > 3.5 && c.peak_fn_N < 5.0);
    SG_ASSERT_NEAR(c.fn_limit_N, 10.0, 1e-9);
  }
}

static void too_little_penetration_drops_the_object(void**) {
  // 0.5 N of grip: friction can carry 2 * 0.5 * 0.5 = 0.5 N < 1.96 N of weight.
  const HoldReport r = run_hold_test(make_hold_rig(two_finger_plan(0.5), HoldOptions{}));
  assert_false(r.all_held);
  assert_false(r.loads[0].held);
  assert_true(r.loads[0].displacement_m > 2e-3);
  assert_false(r.loads[0].reason.empty());
}

static void damage_limit_is_checked(void**) {
  // 12 N of grip exceeds the 10 N limit: held, but not within the damage limit.
  const HoldReport r = run_hold_test(make_hold_rig(two_finger_plan(12.0), HoldOptions{}));
  assert_true(r.all_held);
  assert_false(r.all_within_damage);
}

static void not_a_plan_names_the_field(void**) {
  nlohmann::json doc = two_finger_plan(4.0);
  doc["format"] = "softgrasp-eval/1";
  try {
    (void)make_hold_rig(doc, HoldOptions{});
    fail_msg("accepted a document that is not a plan");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "format");
  }
  doc = two_finger_plan(4.0);
  doc["contacts"][1].erase("penetration_setpoint_m");
  try {
    (void)make_hold_rig(doc, HoldOptions{});
    fail_msg("accepted a plan without penetration setpoints");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "contacts[1].penetration_setpoint_m");
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(a_plan_with_enough_grip_holds),
      cmocka_unit_test(too_little_penetration_drops_the_object),
      cmocka_unit_test(damage_limit_is_checked),
      cmocka_unit_test(not_a_plan_names_the_field),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

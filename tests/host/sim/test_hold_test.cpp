// Tests for sim/hold_test: a two-finger plan that holds its load, the same plan with a too small
// penetration (not enough grip for friction to carry the weight), a document that is no plan;
// the plan's hand (stiff, series, force fingers) and setpoints (preload_N) driven, checked
// against the closed-form tangential compliance in series; the prediction beside the verdict.
#include "host/in_child.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/common/strfmt.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/sim/hold_test.hpp"

using namespace softgrasp;

namespace {

constexpr double kR = 0.04, kTip = 0.0125, kMass = 0.2, kMu = 0.5, kG = 9.80665;
const double kRe = kR * kTip / (kR + kTip);

// Circular Hertz between the sphere and the tip (Johnson 1985): delta = (9 P^2 / (16 E*^2 R))^(1/3).
double penetration_for(double P) {
  const double E_star = 1.0 / ((1 - 0.35 * 0.35) / 2e6 + (1 - 0.49 * 0.49) / 0.9e6);
  return std::cbrt(9.0 * P * P / (16.0 * E_star * E_star * kRe));
}

// Walton's secant tangential stiffness (proposal A.7): k_t = (16/3) G* sqrt(R delta), with
// 1/G* = (2 - nu1)/G1 + (2 - nu2)/G2, G = E / (2 (1 + nu)).
double walton_kt(double P) {
  const double G1 = 2e6 / 2.7, G2 = 0.9e6 / 2.98;
  const double G_star = 1.0 / ((2 - 0.35) / G1 + (2 - 0.49) / G2);
  return 16.0 / 3.0 * G_star * std::sqrt(kRe * penetration_for(P));
}

// A softgrasp-plan/1 document, as `softgrasp plan --out` writes it (the fields the hold test reads):
// antipodal contacts on the x axis, the weight along -z carried by friction, which needs
// fn >= m g / (2 mu) = 1.96 N at each contact.
nlohmann::json two_finger_plan(double fn_N, const std::vector<double>& load = {0, 0, -kMass * kG, 0, 0, 0},
                               const char* label = "weight") {
  using nlohmann::json;
  json input = {
      {"object", {{"superquadric", {{"semi_axes_m", {kR, kR, kR}}, {"exponents", {1.0, 1.0}}}},
                  {"material", {{"E_Pa", 2e6}, {"nu", 0.35}}},
                  {"mass_kg", kMass},
                  {"mu", kMu},
                  {"damage", {{"max_normal_force_N", 10.0}}}}},
      {"fingertip", {{"radius_m", kTip}, {"material", {{"E_Pa", 0.9e6}, {"nu", 0.49}}}}},
      {"contacts", {{{"point_m", {kR, 0, 0}}, {"push_dir", {-1, 0, 0}}}, {{"point_m", {-kR, 0, 0}}, {"push_dir", {1, 0, 0}}}}},
      {"loads", {{{"label", label}, {"wrench", load}}}}};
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

// The weight W = m g along -z at the centre, contacts at +-x: by symmetry no turn and no change
// of the normal forces; each contact carries W/2 vertically. Let d be the sink of the object
// relative to the fingertip centres. The contact's tangential (Walton) spring carries k_t d; and
// the normal, which runs from the tip centre to the sphere's centre (L = R + R_tip - delta apart),
// turns by d / L, so the normal force P adds P d / L downward (the geometric stiffness -P/L of a
// ball, grasp_stiffness.hpp): k_t d - P d / L = W/2. The finger's tangential servo yields by
// (W/2) / k_finger on top:
//   u = (W/2) (1 / (k_t(P0) - P0 / L) + 1 / k_finger).
static double sink_m(double P0, double k_finger) {
  const double L = kR + kTip - penetration_for(P0);
  return 0.5 * kMass * kG * (1.0 / (walton_kt(P0) - P0 / L) + 1.0 / k_finger);
}

static void the_plans_hand_is_driven(void**) {
  const double P0 = 4.0;
  // Default (no input.hand): sim_cartesian, 2e4 N/m on every axis.
  HoldReport r = run_hold_test(make_hold_rig(two_finger_plan(P0), HoldOptions{}));
  assert_true(r.loads[0].held);
  SG_ASSERT_REL(r.loads[0].displacement_m, sink_m(P0, 2e4), 0.01);
  // A stiff hand: the servo of HoldOptions::stiff_servo_N_per_m (1e6 N/m) on every axis.
  nlohmann::json doc = two_finger_plan(P0);
  doc["input"]["hand"] = {{"control", "position"}};
  HoldRig rig = make_hold_rig(doc, HoldOptions{});
  SG_ASSERT_REL(rig.settled.contacts[0].fn_N, P0, 0.01);
  r = run_hold_test(rig);
  assert_true(r.loads[0].held);
  SG_ASSERT_REL(r.loads[0].displacement_m, sink_m(P0, 1e6), 0.01);
  // A soft tangential finger (2e3 N/m, about the contact's own k_t): the sink follows it.
  doc["input"]["hand"] = {{"control", "position"}, {"normal_N_per_m", 5e4}, {"tangential_N_per_m", 2e3}};
  r = run_hold_test(make_hold_rig(doc, HoldOptions{}));
  SG_ASSERT_REL(r.loads[0].displacement_m, sink_m(P0, 2e3), 0.01);
  // One force finger: its normal joint pushes with P0 whatever the object does, so the settled
  // normal force is P0 (and the position finger opposite balances it: P0 too).
  doc["input"]["hand"] = {{"fingers", {{{"control", "position"}, {"normal_N_per_m", 2e4}, {"tangential_N_per_m", 2e4}},
                                        {{"control", "force"}, {"tangential_N_per_m", 2e4}}}}};
  rig = make_hold_rig(doc, HoldOptions{});
  SG_ASSERT_REL(rig.settled.contacts[1].fn_N, P0, 1e-3);
  SG_ASSERT_REL(rig.settled.contacts[0].fn_N, P0, 1e-3);
  r = run_hold_test(rig);
  assert_true(r.loads[0].held);
  SG_ASSERT_REL(r.loads[0].displacement_m, sink_m(P0, 2e4), 0.01);
  // A push of 1 N along +x, toward finger 0 (at +x, pushing along -x): statics along x,
  // P_1 + 1 N - P_0 = 0, with the force finger's P_1 = P0 whatever the object does, gives
  // P_0 = P0 + 1 N.
  doc["input"]["loads"] = {{{"label", "push"}, {"wrench", {1.0, 0, 0, 0, 0, 0}}}};
  rig = make_hold_rig(doc, HoldOptions{});
  r = run_hold_test(rig);
  assert_true(r.loads[0].held);
  SG_ASSERT_REL(r.loads[0].contacts[1].peak_fn_N, P0, 0.02);   // the force finger holds P0 (to its damping's transient)
  SG_ASSERT_REL(r.loads[0].contacts[0].peak_fn_N, P0 + 1.0, 0.02);
}

static void preload_sets_the_setpoints(void**) {
  // planned_normal_force_N says 0.5 N (drops the object), input.contacts[].preload_N says 4 N:
  // the rig holds at 4 N, the penetration re-derived from Hertz at 4 N.
  nlohmann::json doc = two_finger_plan(0.5);
  for (auto& c : doc["input"]["contacts"]) c["preload_N"] = 4.0;
  const HoldRig rig = make_hold_rig(doc, HoldOptions{});
  assert_true(rig.preload_given);
  SG_ASSERT_REL(rig.contacts[0].penetration_m, penetration_for(4.0), 1e-6);
  SG_ASSERT_REL(rig.settled.contacts[0].fn_N, 4.0, 0.02);
  const HoldReport r = run_hold_test(rig);
  assert_true(r.all_held);
}

static void the_prediction_stands_beside_the_verdict(void**) {
  // Held at 4 N (friction needs m g / (2 mu) = 1.96 N), dropped at 0.5 N: the compliant response
  // says the same, and the table and JSON carry both.
  for (double P0 : {4.0, 0.5}) {
    const HoldRig rig = make_hold_rig(two_finger_plan(P0), HoldOptions{});
    const HoldReport r = run_hold_test(rig);
    assert_true(r.predicted);
    assert_int_equal(r.prediction.loads.size(), 1);
    assert_int_equal(r.prediction.loads[0].response.held, P0 > 1.96);
    assert_int_equal(r.loads[0].held, P0 > 1.96);
    assert_int_equal(r.agree, 1);
    // Predicted sink: the same closed form as the simulated one (sim_cartesian hand).
    if (P0 > 1.96) SG_ASSERT_REL(r.prediction.loads[0].response.displacement_m, sink_m(P0, 2e4), 1e-3);
    const nlohmann::json j = hold_report_json(rig, r);
    assert_int_equal(j["prediction"]["agree"].get<int>(), 1);
    assert_true(j["loads"][0]["agree"].get<bool>());
    assert_int_equal(j["loads"][0]["predicted"]["held"].get<bool>(), P0 > 1.96);
    assert_true(hold_report_table(rig, r).find("agrees on 1 of 1") != std::string::npos);
  }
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

// Issue 17, item 7: a load that spins the object without moving its centre (255 N m about the
// axis through the two contacts) was simulated to the end of its hold however long that was
// (over 120 s of computing for the default 0.15 s); like a load that carries the object away, it
// must stop once the object has turned far beyond the tolerance. The hold lasts 10^4 simulated
// seconds: only the early stop ends it, and the child's hang guard (in_child.hpp) reports a run
// that does not stop.
static void a_load_that_spins_the_object_is_stopped_and_named(void**) {
  HoldOptions o;
  o.hold_s = 1e4;
  const ChildOutcome c = run_in_child(
      [&] {
        const HoldRig rig = make_hold_rig(two_finger_plan(4.0, {0, 0, 0, 255.0, 0, 0}, "spin"), o);
        const HoldLoadResult r = run_hold_load(rig, rig.loads.at(0));
        // Turned, its centre not carried off: only the rotation can have stopped it (the
        // displacement stop needs 10 x max_displacement_m + 1 cm).
        if (r.held || r.reason.find("object turned") == std::string::npos || r.displacement_m > 10.0 * o.held.max_displacement_m + 0.01)
          throw std::runtime_error("verdict: " + r.reason + strfmt(" (displacement %g m)", r.displacement_m));
      },
      600);
  SG_ASSERT_TRUE_MSG(c.kind == ChildOutcome::kReturned, "the spinning load: %s", c.describe().c_str());
}

// The demo's plan (`make demo`: examples/apple_plan.yaml planned, 52 loads) at the default
// tolerance and 10 x tighter (accuracy.hpp): the same verdict for every load, and all held as the
// demo prints.
static void demo_verdicts_do_not_change_with_a_tighter_tolerance(void**) {
  char tmpl[] = "/tmp/softgrasp-hold-XXXXXX";
  const char* dir = mkdtemp(tmpl);
  assert_non_null(dir);
  const std::string plan = std::string(dir) + "/apple_plan.json";
  const std::string cmd = std::string(SOFTGRASP_BIN) + " plan " + SOFTGRASP_EXAMPLES + "/apple_plan.yaml --out " + plan + " > /dev/null";
  assert_int_equal(std::system(cmd.c_str()), 0);
  const nlohmann::json doc = load_document(plan);
  std::system(("rm -rf " + std::string(dir)).c_str());
  HoldOptions o;
  const HoldReport a = run_hold_test(make_hold_rig(doc, o));
  o.tolerance_m = 0.1 * kDefaultTolerance_m;
  const HoldReport b = run_hold_test(make_hold_rig(doc, o));
  assert_int_equal(a.loads.size(), 52);
  assert_int_equal(b.loads.size(), a.loads.size());
  int held = 0;
  double worst_m = 0;
  for (size_t i = 0; i < a.loads.size(); ++i) {
    SG_ASSERT_TRUE_MSG(a.loads[i].held == b.loads[i].held, "load %s: held %d at %g m, %d at %g m",
                       a.loads[i].label.c_str(), a.loads[i].held, kDefaultTolerance_m, b.loads[i].held, o.tolerance_m);
    held += a.loads[i].held ? 1 : 0;
    worst_m = std::max(worst_m, std::fabs(a.loads[i].displacement_m - b.loads[i].displacement_m));
  }
  std::printf("demo plan: %d / %zu held at %g m (%ld steps) and %g m (%ld steps); displacements differ by <= %.2e m\n",
              held, a.loads.size(), kDefaultTolerance_m, a.steps, o.tolerance_m, b.steps, worst_m);
  assert_int_equal(held, 52);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(a_plan_with_enough_grip_holds),
      cmocka_unit_test(too_little_penetration_drops_the_object),
      cmocka_unit_test(damage_limit_is_checked),
      cmocka_unit_test(not_a_plan_names_the_field),
      cmocka_unit_test(the_plans_hand_is_driven),
      cmocka_unit_test(preload_sets_the_setpoints),
      cmocka_unit_test(the_prediction_stands_beside_the_verdict),
      cmocka_unit_test(a_load_that_spins_the_object_is_stopped_and_named),
      cmocka_unit_test(demo_verdicts_do_not_change_with_a_tighter_tolerance),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

// Tests for the softgrasp command line: exit codes (0 ok, 1 infeasible, 2 bad input), one
// message naming the field on stderr, nothing on stdout when the input is bad, and the JSON
// output's contract fields.
#include "host/cli_run.hpp"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unistd.h>


static const char* kTwoFingers = R"(
object:
  superquadric: {semi_axes_m: [0.04, 0.04, 0.04]}
  material: {E_Pa: 2.0e6, nu: 0.35}
  mass_kg: 0.2
  mu: 0.5
fingertip: {radius_m: 0.01, material: rigid}
contacts:
  - {surface: [0, 0]}
  - {surface: [0, 3.141592653589793]}
loads:
  - {wrench: [0, 0, -1.962, 0, 0, 0], label: weight}
)";

static void eval_json_contract(void** /*state*/) {
  const Run r = run("eval --json " + write_file("two.yaml", kTwoFingers));
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d, stderr: %s", r.code, r.err.c_str());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  assert_true(j.at("feasible").get<bool>());
  assert_string_equal(j.at("criterion").get<std::string>().c_str(), "linf");
  // Each finger carries half the weight tangentially: fn = W / (2 mu) = 1.962 N.
  SG_ASSERT_REL(j.at("quality").get<double>(), 1.962, 1e-6);
  const auto& load = j.at("loads").at(0);
  assert_int_equal(static_cast<int>(load.at("wrench").size()), 6);
  assert_true(load.at("feasible").get<bool>());
  SG_ASSERT_REL(load.at("value").get<double>(), 1.962, 1e-6);
  const auto& c0 = load.at("contacts").at(0);
  assert_int_equal(static_cast<int>(c0.at("force_N").size()), 3);
  SG_ASSERT_REL(c0.at("normal_force_N").get<double>(), 1.962, 1e-6);
  // Force on the object from the +x contact: -fn x + W/2 z.
  SG_ASSERT_REL(c0.at("force_N").at(0).get<double>(), -1.962, 1e-6);
  SG_ASSERT_REL(c0.at("force_N").at(2).get<double>(), 0.981, 1e-6);
  assert_true(c0.at("penetration_m").get<double>() > 0);
  assert_true(c0.at("max_pressure_Pa").get<double>() > 0);
}

// Issue 18 item 4: criterion stiffness is named as such in the table and JSON (it said linf), the
// force criterion of its eq. 3.4 forces beside it, and a plan that buys stiffness with force, or
// comes near the bruise limit, says so.
static void stiffness_is_a_named_criterion_with_its_warnings(void** /*state*/) {
  const char* doc = "object: {preset: apple}\nfingertip: {preset: dragon_skin_30}\nk: 3\nloads: [{family: gravity, directions: 6}]\n";
  const std::string file = write_file("stiff.yaml", doc);
  Run r = run("plan --quiet --json --criterion stiffness " + file);
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  nlohmann::json j = nlohmann::json::parse(r.out);
  assert_string_equal(j.at("criterion").get<std::string>().c_str(), "stiffness");
  assert_string_equal(j.at("force_criterion").get<std::string>().c_str(), "linf");
  const double ratio = j.at("quality").get<double>() / j.at("discrete_search").at("best_quality").get<double>();
  bool said = false;
  for (const auto& w : j.at("warnings")) said = said || w.get<std::string>().find("criterion stiffness: the stiffest grasp needs") == 0;
  SG_ASSERT_TRUE_MSG(said == (ratio > 1.5), "ratio %g, warnings %s", ratio, j.at("warnings").dump().c_str());
  r = run("plan --quiet --criterion stiffness " + file);
  SG_ASSERT_TRUE_MSG(r.out.find("criterion stiffness") != std::string::npos && r.out.find("criterion linf,") == std::string::npos, "%s",
                     r.out.c_str());
  // eval judges a given grasp: stiffness is refused with the reason and the command that takes it.
  r = run("eval --criterion stiffness " + write_file("two.yaml", kTwoFingers));
  SG_ASSERT_TRUE_MSG(r.code == 2 && r.err.find("softgrasp plan --criterion stiffness") != std::string::npos, "exit %d: %s", r.code,
                     r.err.c_str());
  // A bruise limit of 3 N against the apple's linf optimum of about 2.5 N: margin under 1.5, warned.
  std::string text = doc;
  text.replace(text.find("{preset: apple}"), 15, "{preset: apple, damage: {max_normal_force_N: 3.0}}");
  r = run("plan --quiet --json " + write_file("near.yaml", text));
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  j = nlohmann::json::parse(r.out);
  const double margin = j.at("damage_margin").get<double>();
  SG_ASSERT_TRUE_MSG(margin < 1.5, "margin %g: the case does not test the warning", margin);
  SG_ASSERT_TRUE_MSG(j.at("warnings").dump().find("damage margin only") != std::string::npos, "%s", j.at("warnings").dump().c_str());
}

// Issue 18 item 5: plan's progress said "exhaustive" 100 % in a second and then nothing while
// Ipopt ran. Under a terminal (script(1) gives it one) each phase has its bar: the discrete search,
// the local optimisations with n/m and the best value so far (the JSON's best start), the preload
// synthesis; without a terminal stderr stays empty.
static void progress_has_a_bar_per_phase(void** /*state*/) {
  const std::string doc = std::string(SOFTGRASP_EXAMPLES) + "/apple_plan.yaml";
  const Run tty = run_shell("script -q -e -c \"" + std::string(SOFTGRASP_BIN) + " plan --starts 2 " + doc + " >/dev/null\" /dev/null");
  SG_ASSERT_TRUE_MSG(tty.code == 0, "exit %d: %s", tty.code, tty.err.c_str());
  const std::string& t = tty.out;
  const size_t a = t.find("discrete search for starts"), b = t.find("local optimisations (continuous)"), c = t.find("preload synthesis");
  SG_ASSERT_TRUE_MSG(a != std::string::npos && b != std::string::npos && c != std::string::npos && a < b && b < c, "%s", t.c_str());
  const Run j = run("plan --starts 2 --json " + doc);
  const nlohmann::json plan = nlohmann::json::parse(j.out);
  double best = 1e300;
  for (const auto& lo : plan.at("local_optima")) best = std::min(best, lo.at("quality").get<double>());
  char want[64];
  std::snprintf(want, sizeof want, "2/2, best %.5g N", best);
  SG_ASSERT_TRUE_MSG(t.find(want) != std::string::npos, "no '%s' in %s", want, t.c_str());
  const Run quiet = run("plan --starts 2 " + doc);
  SG_ASSERT_TRUE_MSG(quiet.code == 0 && quiet.err.empty(), "stderr without a terminal: %s", quiet.err.c_str());
}

static void criterion_flag_overrides(void** /*state*/) {
  const Run r = run("eval --json --criterion l2 " + write_file("two.yaml", kTwoFingers));
  assert_int_equal(r.code, 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  assert_string_equal(j.at("criterion").get<std::string>().c_str(), "l2");
  // 2 sqrt((W/2)^2 + (W/(2 mu))^2) with W = 1.962, mu = 0.5.
  SG_ASSERT_REL(j.at("quality").get<double>(), 2 * std::hypot(0.981, 1.962), 1e-6);
}

static void infeasible_exits_1(void** /*state*/) {
  std::string text = kTwoFingers;
  text += "  - {wrench: [0, 0, 0, 0.01, 0, 0], label: twist}\n";  // torque about the finger axis
  const Run r = run("eval " + write_file("twist.yaml", text));
  assert_int_equal(r.code, 1);
  SG_ASSERT_TRUE_MSG(r.out.find("no force closure") != std::string::npos, "%s", r.out.c_str());
}

static void table_output_by_default(void** /*state*/) {
  const Run r = run("eval " + write_file("two.yaml", kTwoFingers));
  assert_int_equal(r.code, 0);
  SG_ASSERT_TRUE_MSG(r.out.find("quality    1.962") != std::string::npos, "%s", r.out.c_str());
}

static void expect_bad(const std::string& args, const char* words) {
  const Run r = run(args);
  SG_ASSERT_TRUE_MSG(r.code == 2, "'%s': exit %d (stderr %s)", args.c_str(), r.code, r.err.c_str());
  SG_ASSERT_TRUE_MSG(r.out.empty(), "'%s': printed to stdout: %s", args.c_str(), r.out.c_str());
  SG_ASSERT_TRUE_MSG(r.err.find(words) != std::string::npos, "'%s': stderr '%s' lacks '%s'", args.c_str(), r.err.c_str(), words);
}

static void bad_input_exits_2_with_one_message(void** /*state*/) {
  expect_bad("eval " + scratch() + "/missing.yaml", "cannot read");
  expect_bad("eval " + write_file("nan.yaml", "contacts: [{point_m: [0, .nan, 0], push_dir: [0, 0, 1], mu: 1}]\n"
                                              "loads: [{wrench: [0, 0, -1, 0, 0, 0]}]\n"), "contacts[0].point_m[1]");
  expect_bad("eval " + write_file("unit.json", R"({"contacts": [{"point_m": [0,0,0], "push_dir": [0,0,3], "mu": 1}],
                                                  "loads": [{"wrench": [0,0,-1,0,0,0]}]})"), "contacts[0].push_dir");
  expect_bad("eval " + write_file("broken.json", "{\"contacts\": ["), "not valid JSON");
  expect_bad("eval " + write_file("preset.yaml", "object: {preset: banana}\ncontacts: [{surface: [0, 0]}]\nloads: [{wrench: [0,0,-1,0,0,0]}]\n"),
             "object.preset");
  expect_bad("eval --criterion l3 " + write_file("two.yaml", kTwoFingers), "--criterion");
  expect_bad("eval", "FILE");
  expect_bad("frobnicate", "frobnicate");
}

static std::string with_preloads(double p0, const std::string& extra) {
  std::string t = kTwoFingers;
  const std::string from = "  - {surface: [0, 0]}\n  - {surface: [0, 3.141592653589793]}\n";
  const std::string to = "  - {surface: [0, 0], preload_N: " + std::to_string(p0) + "}\n  - {surface: [0, 3.141592653589793], preload_N: " +
                         std::to_string(p0) + "}\n";
  t.replace(t.find(from), from.size(), to);
  return t + extra;
}

static void eval_reports_slip_and_damage_margins(void** /*state*/) {
  // Fixture: the two antipodal fingers held at 3 N each by stiff fingers. The weight W = 1.962 N
  // is tangential to both: each carries W/2 (symmetry), the normal forces stay 3 N (the closures
  // do not change to first order), so the friction use is (W/2) / (mu 3 N) = 0.654 and the slip
  // margin, the load scale at use 1, is 2 mu 3 N / W = 1.529.
  const Run r = run("eval --json " + write_file("pre.yaml", with_preloads(3.0, "hand: {preset: stiff}\n")));
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d, stderr: %s", r.code, r.err.c_str());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& h = j.at("hold");
  assert_true(h.at("evaluated").get<bool>());
  // (To first order. The response also turns the contact frames with the sinking ball: the
  // normals tilt by u/(R + h) and push the ball down a little, so the margin is slightly below
  // the first-order value, by under 2 %, never above it.)
  const double first_order = 2 * 0.5 * 3.0 / 1.962;
  const double slip = j.at("slip_margin").get<double>();
  SG_ASSERT_TRUE_MSG(slip <= first_order && slip >= 0.98 * first_order, "slip margin %.6g vs %.6g", slip, first_order);
  const double use = h.at("max_friction_use").get<double>();
  SG_ASSERT_TRUE_MSG(use >= 0.981 / 1.5 && use <= 1.02 * 0.981 / 1.5, "friction use %.6g", use);
  SG_ASSERT_REL(h.at("peak_normal_force_N").at(0).get<double>(), 3.0, 1e-9);
  assert_true(h.at("all_held").get<bool>() && h.at("safety_kept").get<bool>());
  assert_true(j.at("loads").at(0).at("hold").at("held").get<bool>());
  // No damage limit in the file: the damage margin is unbounded.
  assert_true(j.at("damage_margin_unbounded").get<bool>());
  // Without preload_N the setpoints are eq. 3.4's W/(2 mu) = 1.962 N: exactly at slip, margin 1.
  const Run d = run("eval --json " + write_file("two.yaml", kTwoFingers));
  const nlohmann::json jd = nlohmann::json::parse(d.out);
  SG_ASSERT_REL(jd.at("hold").at("setpoints_N").at(0).get<double>(), 1.962, 1e-6);
  const double slip_d = jd.at("slip_margin").get<double>();
  SG_ASSERT_TRUE_MSG(slip_d <= 1.0 && slip_d >= 0.98, "slip margin at eq. 3.4's setpoints %.6g", slip_d);
  assert_false(jd.at("hold").at("safety_kept").get<bool>());
  // The table names both margins.
  const Run t = run("eval " + write_file("pre.yaml", with_preloads(3.0, "")));
  SG_ASSERT_TRUE_MSG(t.out.find("slip margin    1.5") != std::string::npos && t.out.find("damage margin") != std::string::npos, "%s",
                     t.out.c_str());
}

static void eval_bad_hand_and_safety_exit_2(void** /*state*/) {
  expect_bad("eval " + write_file("h1.yaml", with_preloads(3.0, "hand: {control: position, normal_N_per_m: -5}\n")),
             "hand.normal_N_per_m");
  expect_bad("eval " + write_file("h2.yaml", with_preloads(3.0, "safety: {friction: 0.9}\n")), "safety.friction");
  expect_bad("eval " + write_file("h3.yaml", with_preloads(3.0, "hand: {fingers: [{control: force}, {control: force}, {control: force}]}\n")),
             "hand.fingers");
  expect_bad("eval " + write_file("h4.yaml", with_preloads(3.0, "hand: {preset: octopus}\n")), "hand.preset");
  expect_bad("eval " + write_file("h5.yaml", with_preloads(3.0, "hand: {control: force, normal_N_per_m: 100}\n")), "hand.normal_N_per_m");
  std::string one = kTwoFingers;
  one.replace(one.find("{surface: [0, 0]}"), 17, "{surface: [0, 0], preload_N: 2}");
  expect_bad("eval " + write_file("h6.yaml", one), "contacts[1]");
}

static void presets_lists_sources(void** /*state*/) {
  const Run r = run("presets");
  assert_int_equal(r.code, 0);
  for (const char* n : {"apple", "sweet_pepper", "tomato", "proposal_ellipsoid", "Table A.1", "dragon_skin_30"})
    SG_ASSERT_TRUE_MSG(r.out.find(n) != std::string::npos, "presets output lacks %s", n);
  const Run j = run("presets --json");
  assert_int_equal(j.code, 0);
  assert_int_equal(static_cast<int>(nlohmann::json::parse(j.out).at("objects").size()), 4);
}

static void demo_file_evaluates(void** /*state*/) {
  const Run r = run(std::string("eval --json ") + SOFTGRASP_EXAMPLES + "/apple_default.yaml");
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  // Lower bound by hand: the 5 N pull along the axis of the equatorial grasp is carried by
  // friction alone, 3 mu fn >= 5 N, so fn >= 5/(3 * 0.36) = 4.63 N.
  assert_true(j.at("quality").get<double>() >= 5.0 / (3 * 0.36) * (1 - 1e-6));
  assert_int_equal(static_cast<int>(j.at("loads").size()), 64 + 26 + 1);
}

static const char* kPlanSphere = R"(
object:
  superquadric: {semi_axes_m: [0.04, 0.04, 0.04]}
  material: {E_Pa: 2.0e6, nu: 0.35}
  mass_kg: 0.2
  mu: 0.4
fingertip: {radius_m: 0.01, material: rigid}
k: 3
loads: [{wrench: [0, 0, -3, 0, 0, 0], label: down}]
)";

static void plan_writes_plan_and_view(void** /*state*/) {
  const std::string out = scratch() + "/plan.json", view = scratch() + "/plan.html";
  const Run r = run("plan " + write_file("plan.yaml", kPlanSphere) + " --json --out " + out + " --view " + view);
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  assert_true(j.at("found").get<bool>());
  // One load W = 3 N, k = 3, mu = 0.4: W / (3 sqrt(1 + mu^2)) (see test_continuous_synthesis).
  SG_ASSERT_REL(j.at("quality").get<double>(), 3.0 / (3 * std::sqrt(1.16)), 1e-5);
  assert_int_equal(static_cast<int>(j.at("contacts").size()), 3);
  for (const auto& c : j.at("contacts")) {
    assert_int_equal(static_cast<int>(c.at("surface").size()), 2);
    assert_true(c.at("penetration_setpoint_m").get<double>() > 0);
  }
  assert_true(nlohmann::json::parse(slurp(out)) == j);
  // A linf plan commands eq. 3.4's per-contact maxima: its input carries them as the setpoints,
  // with the hand (default sim_cartesian) and the friction safety (default 1.25).
  const auto& in = j.at("input");
  assert_string_equal(in.at("hand").at("name").get<std::string>().c_str(), "sim_cartesian");
  SG_ASSERT_REL(in.at("safety").at("friction").get<double>(), 1.25, 1e-12);
  for (size_t i = 0; i < 3; ++i) {
    SG_ASSERT_REL(in.at("contacts").at(i).at("preload_N").get<double>(), j.at("contacts").at(i).at("planned_normal_force_N").get<double>(), 1e-12);
    assert_true(j.at("contacts").at(i).at("peak_normal_force_N").get<double>() > 0);
  }
  assert_true(j.at("preload").at("value_N").get<double>() > 0);
  SG_ASSERT_REL(j.at("preload").at("linf_value_N").get<double>(), j.at("quality").get<double>(), 1e-12);
  const std::string html = slurp(view);
  assert_true(html.find("<canvas") != std::string::npos && html.find("\"contacts\"") != std::string::npos);
  // eval reads the plan back and finds the same quality.
  const Run e = run("eval --json " + out);
  SG_ASSERT_TRUE_MSG(e.code == 0, "eval of plan: exit %d %s", e.code, e.err.c_str());
  SG_ASSERT_REL(nlohmann::json::parse(e.out).at("quality").get<double>(), j.at("quality").get<double>(), 1e-9);
}

// Two fingers fixed at +-x on an elastic sphere, the weight W = 2 N along -z and +y: tangential
// to both, so each contact carries W/2 at an unchanged normal force (first-order closure
// n . e = 0); stuck within safety 1.25: P = 1.25 W / (2 mu) = 1.25 * 2 / (2 * 0.5) = 2.5 N.
// Stiff position fingers: two force loops would leave the object free along their common axis
// (no stiffness there: not positive definite), and the plan would rightly be refused.
static const char* kPreloadPair = R"(
object:
  superquadric: {semi_axes_m: [0.04, 0.04, 0.04]}
  material: {E_Pa: 2.0e6, nu: 0.35}
  mu: 0.5
fingertip: {radius_m: 0.01, material: rigid}
k: 2
criterion: preload
hand: {control: position}
safety: {friction: 1.25}
loads: [{wrench: [0, 0, -2, 0, 0, 0], label: down}, {wrench: [0, 2, 0, 0, 0, 0], label: side}]
constraints:
  fixed: [{index: 0, surface: [0, 0]}, {index: 1, surface: [0, 3.141592653589793]}]
)";

static void plan_preload_json_contract(void** /*state*/) {
  const std::string out = scratch() + "/preload.json";
  const Run r = run("plan " + write_file("preload.yaml", kPreloadPair) + " --json --out " + out);
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  assert_string_equal(j.at("objective").get<std::string>().c_str(), "preload");
  const auto& pre = j.at("preload");
  // 2.5 N to first order; the exact judge's turning contact frames (the ball sinks, the normals
  // tilt) ask up to 3 % more of the common setpoint.
  const double value = pre.at("value_N").get<double>();
  SG_ASSERT_TRUE_MSG(value >= 2.5 * (1 - 1e-6) && value <= 2.5 * 1.03, "preload value %.6g", value);
  assert_true(pre.at("all_stuck").get<bool>() && pre.at("executable").get<bool>());
  SG_ASSERT_REL(pre.at("friction_safety").get<double>(), 1.25, 1e-12);
  assert_string_equal(pre.at("hand").at("fingers").at(0).at("control").get<std::string>().c_str(), "position");
  // Eq. 3.4 for the same layout: each load alone needs W / (2 mu) = 2 N (no safety factor).
  SG_ASSERT_REL(pre.at("linf_value_N").get<double>(), 2.0, 1e-6);
  // At the stuck limit of use 1/1.25 the load set can grow by 1.25 before a contact slips.
  SG_ASSERT_REL(pre.at("slip_margin").get<double>(), 1.25, 2e-2);
  for (size_t i = 0; i < 2; ++i) {
    const auto& c = j.at("contacts").at(i);
    SG_ASSERT_REL(c.at("planned_normal_force_N").get<double>(), value, 1e-2);
    SG_ASSERT_REL(c.at("peak_normal_force_N").get<double>(), value, 1e-4);
    SG_ASSERT_REL(j.at("input").at("contacts").at(i).at("preload_N").get<double>(), c.at("planned_normal_force_N").get<double>(), 1e-12);
  }
  assert_string_equal(j.at("input").at("hand").at("fingers").at(0).at("control").get<std::string>().c_str(), "position");
  // The table shows both numbers by name.
  const Run t = run("plan " + path_of("preload.yaml"));
  assert_int_equal(t.code, 0);
  for (const char* w : {"quality    2 N", "preload    2.5", "slip       margin", "damage     margin"})
    SG_ASSERT_TRUE_MSG(t.out.find(w) != std::string::npos, "table lacks '%s':\n%s", w, t.out.c_str());
  // eval reads the plan back (its input has the hand, the safety and the setpoints).
  const Run e = run("eval --json " + out);
  SG_ASSERT_TRUE_MSG(e.code == 0, "eval of the preload plan: exit %d %s", e.code, e.err.c_str());
}

static void plan_criterion_flag_accepts_every_criterion(void** /*state*/) {
  const std::string f = write_file("plan.yaml", kPlanSphere);
  const Run s = run("plan --starts 1 --json --criterion stiffness " + f);
  SG_ASSERT_TRUE_MSG(s.code == 0, "exit %d: %s", s.code, s.err.c_str());
  assert_string_equal(nlohmann::json::parse(s.out).at("objective").get<std::string>().c_str(), "stiffness");
  // Preload from the command line (the weight down and up: the linf layout holds at scaled setpoints).
  std::string two = kPlanSphere;
  two.replace(two.find("label: down}]"), 13, "label: down}, {wrench: [0, 0, 3, 0, 0, 0], label: up}]");
  const Run p = run("plan --starts 1 --json --criterion preload " + write_file("updown.yaml", two));
  SG_ASSERT_TRUE_MSG(p.code == 0, "exit %d: %s", p.code, p.err.c_str());
  assert_string_equal(nlohmann::json::parse(p.out).at("objective").get<std::string>().c_str(), "preload");
  expect_bad("plan --criterion l3 " + f, "--criterion");
  // A given option is used or refused, never ignored (issue 18: --starts 0 ran the default 6).
  expect_bad("plan --starts 0 " + f, "--starts: must be >= 1, got 0");
  expect_bad("plan --method exhaustive --starts 2 " + f, "--starts: applies to --method continuous");
  expect_bad("plan --nodes 50 " + f, "--nodes: applies to --method exhaustive");
  expect_bad("plan --method exhaustive --nodes 0 " + f, "--nodes: must be >= 1");
  expect_bad("plan -k 0 " + f, "-k: must be >= 1");
}

static void plan_preload_bad_input_exits_2(void** /*state*/) {
  const std::string pair = kPreloadPair;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = pair;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  expect_bad("plan " + write_file("sf.yaml", with("friction: 1.25", "friction: 0.9")), "safety.friction");
  expect_bad("plan " + write_file("kn.yaml", with("{control: position}", "{control: position, normal_N_per_m: -5}")), "hand.normal_N_per_m");
  expect_bad("plan " + write_file("fingers.yaml", with("{control: position}", "{fingers: [{control: force}, {control: force}, {control: force}]}")),
             "hand.fingers");
  const std::string two_fingers = with("hand: {control: position}", "hand: {fingers: [{control: force}, {control: force}]}");
  const std::string fixed = "constraints:\n  fixed: [{index: 0, surface: [0, 0]}, {index: 1, surface: [0, 3.141592653589793]}]\n";
  std::string free_pair = two_fingers;
  free_pair.erase(free_pair.find(fixed), fixed.size());
  expect_bad("plan -k 3 " + write_file("k3.yaml", free_pair), "-k");
  // No material: the contacts have no compliance to plan a preload with.
  const std::string material = "  material: {E_Pa: 2.0e6, nu: 0.35}\n";
  std::string rigid = pair;
  rigid.erase(rigid.find(material), material.size());
  expect_bad("plan " + write_file("rigid.yaml", rigid), "criterion");
  rigid.replace(rigid.find("criterion: preload"), 18, "criterion: linf");
  expect_bad("plan --criterion preload " + write_file("rigid_linf.yaml", rigid), "--criterion");
}

static void plan_bad_input_exits_2(void** /*state*/) {
  expect_bad("plan " + write_file("pk.yaml", std::string(kPlanSphere) + "method: magic\n"), "method");
  expect_bad("plan --method magic " + write_file("p.yaml", kPlanSphere), "--method");
  expect_bad("plan " + write_file("pk0.yaml", "object: {preset: apple}\nk: 0\n"), "k:");
  const std::string out = scratch() + "/never.json";
  expect_bad("plan " + write_file("pk0.yaml", "object: {preset: apple}\nk: 0\n") + " --out " + out, "k:");
  assert_true(slurp(out).empty());  // no half-written file
}

static void plan_runs_the_proposal_methods_fd_and_stochastic(void** /*state*/) {
  // The sphere of kPlanSphere: W = 3 N, k = 3, mu = 0.4, bound W / (3 sqrt(1 + mu^2)) (see
  // test_fd_descent). fd and stochastic come within 5 % of it from two coarse starts (measured:
  // fd 2.4 % above, stopped at a kink of the nonsmooth value); the plan names its method.
  const std::string f = write_file("plan.yaml", kPlanSphere);
  const double bound = 3.0 / (3 * std::sqrt(1.16));
  for (const char* m : {"fd", "stochastic"}) {
    const Run r = run(std::string("plan --json --starts 2 --method ") + m + " " + f);
    SG_ASSERT_TRUE_MSG(r.code == 0, "%s: exit %d: %s", m, r.code, r.err.c_str());
    const nlohmann::json j = nlohmann::json::parse(r.out);
    assert_true(j.at("found").get<bool>());
    assert_string_equal(j.at("method").get<std::string>().c_str(), m);
    const double q = j.at("quality").get<double>();
    SG_ASSERT_TRUE_MSG(q >= bound * (1 - 1e-6) && q <= bound * 1.05, "%s: quality %g N, bound %g N", m, q, bound);
    assert_int_equal(static_cast<int>(j.at("local_optima").size()), 2);
  }
  // The document's method: and seed: fields; the same seed gives the same plan.
  const std::string g = write_file("plan_st.yaml", std::string(kPlanSphere) + "method: stochastic\nseed: 5\n");
  const Run a = run("plan --json --starts 1 " + g), b = run("plan --json --starts 1 " + g);
  assert_int_equal(a.code, 0);
  assert_true(nlohmann::json::parse(a.out).at("contacts") == nlohmann::json::parse(b.out).at("contacts"));
  assert_string_equal(nlohmann::json::parse(a.out).at("method").get<std::string>().c_str(), "stochastic");
  const Run t = run("plan --starts 1 --method fd " + f);
  SG_ASSERT_TRUE_MSG(t.out.find("method fd") != std::string::npos, "%s", t.out.c_str());
  const Run h = run("plan --help");
  SG_ASSERT_TRUE_MSG(h.out.find("fd (finite-difference") != std::string::npos && h.out.find("stochastic (simulated annealing") != std::string::npos,
                     "%s", h.out.c_str());
  expect_bad("plan --method bogus " + f, "--method");
  expect_bad("plan --seed -1 --method stochastic " + f, "--seed");
  expect_bad("plan " + write_file("pb.yaml", std::string(kPlanSphere) + "method: bogus\n"), "method");
}

static void plan_infeasible_exits_1(void** /*state*/) {
  const Run r = run("plan -k 1 " + write_file("p1.yaml", "object: {preset: apple}\nloads: [{family: gravity, directions: 12}]\n"));
  assert_int_equal(r.code, 1);
  assert_true(r.out.find("no feasible") != std::string::npos);
}

static void batch_prints_one_line_per_job(void** /*state*/) {
  const std::string f = write_file("b.yaml", R"(
objects: [{preset: apple}, {preset: tomato}]
load_sets: [{label: w, loads: [{family: gravity, directions: 6}]}, {label: up, loads: [{wrench: [0, 0, 1, 0, 0, 0]}]}]
plan: {k: 3}
)");
  const Run r = run("batch " + f + " --shard 1/2");
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  std::istringstream lines(r.out);
  std::string line;
  std::vector<int> jobs;
  while (std::getline(lines, line)) jobs.push_back(nlohmann::json::parse(line).at("job").get<int>());
  assert_int_equal(static_cast<int>(jobs.size()), 2);
  assert_int_equal(jobs[0], 1);
  assert_int_equal(jobs[1], 3);
  expect_bad("batch " + f + " --shard 2/2", "--shard");
}

static int teardown(void** /*state*/) {
  const std::string cmd = "rm -rf " + scratch();
  return std::system(cmd.c_str()) == 0 ? 0 : -1;
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(eval_json_contract),
      cmocka_unit_test(criterion_flag_overrides),
      cmocka_unit_test(progress_has_a_bar_per_phase),
      cmocka_unit_test(stiffness_is_a_named_criterion_with_its_warnings),
      cmocka_unit_test(infeasible_exits_1),
      cmocka_unit_test(table_output_by_default),
      cmocka_unit_test(bad_input_exits_2_with_one_message),
      cmocka_unit_test(eval_reports_slip_and_damage_margins),
      cmocka_unit_test(eval_bad_hand_and_safety_exit_2),
      cmocka_unit_test(presets_lists_sources),
      cmocka_unit_test(demo_file_evaluates),
      cmocka_unit_test(plan_writes_plan_and_view),
      cmocka_unit_test(plan_bad_input_exits_2),
      cmocka_unit_test(plan_preload_json_contract),
      cmocka_unit_test(plan_criterion_flag_accepts_every_criterion),
      cmocka_unit_test(plan_preload_bad_input_exits_2),
      cmocka_unit_test(plan_runs_the_proposal_methods_fd_and_stochastic),
      cmocka_unit_test(plan_infeasible_exits_1),
      cmocka_unit_test(batch_prints_one_line_per_job),
  };
  return cmocka_run_group_tests_name("apps/softgrasp_cli", tests, nullptr, teardown);
}

// Tests for `softgrasp sim` (host/apps/softgrasp/cmd_sim.cpp): the proposal's scenario end to
// end (CSV columns, the object at rest until contact, then driven toward the target), the hold
// test's exit codes and JSON, bad files exiting 2 with the field named, and mesh and composite
// objects planned, hold-tested and simulated.
#include "host/cli_run.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

namespace {


std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> v;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
  return v;
}

const std::string kProposal = std::string(SOFTGRASP_EXAMPLES) + "/sim_proposal_llr.yaml";

}  // namespace

static void proposal_scenario_end_to_end(void**) {
  const std::string out = scratch() + "/proposal";
  const Run r = run("sim " + kProposal + " --out " + out);
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  std::ifstream csv(out + "/timeseries.csv");
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> head = split(line);
  assert_true(head.size() > 20);
  assert_string_equal(head[0].c_str(), "t_s");
  assert_string_equal(head[1].c_str(), "object_x_m");
  assert_string_equal(head[2].c_str(), "object_y_m");
  assert_string_equal(head[3].c_str(), "object_z_m");
  auto col = [&](const char* name) {
    for (size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return i;
    fail_msg("no column %s", name);
    return size_t(0);
  };
  const size_t fn0 = col("contact0_fn_N"), fn1 = col("contact1_fn_N"), vy = col("object_vy_m_s");
  col("finger0_grasp_fx_N");
  col("finger1_pos_fz_N");
  col("right_swing_q_rad");
  double t_contact = -1, last_t = 0, x = 0, y = 0, z = 0;
  int rows = 0, rows_free_after_grasp = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> c = split(line);
    assert_int_equal(c.size(), head.size());
    const double t = std::stod(c[0]);
    ++rows;
    if (t_contact < 0 && (std::stod(c[fn0]) > 0 || std::stod(c[fn1]) > 0)) t_contact = t;
    if (t_contact < 0) {
      // A.5.1: the object is stationary until the fingers reach it.
      SG_ASSERT_NEAR(std::stod(c[1]), 0.0, 1e-12);
      SG_ASSERT_NEAR(std::stod(c[2]), 0.2, 1e-12);
      SG_ASSERT_NEAR(std::stod(c[3]), 0.1, 1e-12);
      SG_ASSERT_NEAR(std::stod(c[vy]), 0.0, 1e-12);
    }
    // Once grasped the object is never let go: both fingers in contact at every sample after
    // 1.3 s (the first touch at ~1.1 s bounces for a few ms, the grip holds from ~1.22 s).
    if (t > 1.3 && !(std::stod(c[fn0]) > 0 && std::stod(c[fn1]) > 0)) ++rows_free_after_grasp;
    last_t = t;
    x = std::stod(c[1]);
    y = std::stod(c[2]);
    z = std::stod(c[3]);
  }
  assert_true(rows > 500);
  SG_ASSERT_NEAR(last_t, 5.0, 1e-9);
  // "About one second" until contact (Figure A.4(a)).
  SG_ASSERT_TRUE_MSG(t_contact > 0.6 && t_contact < 1.5, "first contact at %g s", t_contact);
  SG_ASSERT_TRUE_MSG(rows_free_after_grasp == 0, "%d samples after 1.3 s without both contacts", rows_free_after_grasp);
  // Then driven to the target at the origin (0.224 m from the start): 2.0 mm away at 5 s.
  const double dist = std::sqrt(x * x + y * y + z * z);
  SG_ASSERT_TRUE_MSG(dist < 0.005, "object at %g m from the target after 5 s", dist);
  assert_true(r.out.find("figure_a4.png") != std::string::npos);
  if (r.out.find("not drawn") == std::string::npos) assert_true(access((out + "/figure_a4.png").c_str(), R_OK) == 0);
}

static void fixed_step_option(void**) {
  const std::string out = scratch() + "/fixed";
  const Run r = run("sim " + kProposal + " --out " + out + " --duration 0.5 --dt 0.001");
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  assert_true(r.out.find("RK4 fixed") != std::string::npos);
}

static void bad_scenarios_exit_2_naming_the_field(void**) {
  const std::string base = slurp(kProposal);
  struct Case {
    std::string from, to, field;
  };
  const std::vector<Case> cases = {
      {"kp_pos: [10, 10, 10]", "kp_pos: [10, -1, 10]", "controller.kp_pos[1]"},
      {"hand: {preset: proposal_llr_2f}", "hand: {preset: robotiq}", "hand.preset"},
      {"duration_s: 5.0", "duration_s: -5.0", "duration_s"},
      {"  object: {position_m: [0.0, 0.2, 0.1]}", "  object: {position_m: [0.0, 0.2]}", "initial.object.position_m"},
      {"gravity_m_s2: [0, 0, 0]", "gravity: [0, 0, 0]", "gravity"},
      {"integrator: {method: adaptive", "integrator: {method: implicit", "integrator.method"},
      {"tolerance_m: 1.0e-", "tolerance_m: -1.0e-", "integrator.tolerance_m"},
      {"mu: 1.0 ", "mu: -1.0 ", "contact.mu"},
      {"latch_position: false,", "latch_position: 3,", "controller.engage.latch_position"},
      {"penetration_approach_m: 0.05}", "penetration_approach_m: -0.05}", "controller.engage.penetration_approach_m"},
  };
  for (const Case& c : cases) {
    std::string text = base;
    const size_t at = text.find(c.from);
    SG_ASSERT_TRUE_MSG(at != std::string::npos, "fixture lacks '%s'", c.from.c_str());
    text.replace(at, c.from.size(), c.to);
    const std::string f = write_file("bad.yaml", text);
    const Run r = run("sim " + f + " --out " + scratch() + "/bad");
    SG_ASSERT_TRUE_MSG(r.code == 2, "%s: exit %d (%s)", c.field.c_str(), r.code, r.err.c_str());
    SG_ASSERT_TRUE_MSG(r.err.find(c.field) != std::string::npos, "message '%s' does not name %s", r.err.c_str(),
                       c.field.c_str());
    assert_true(r.out.empty());
  }
  // An object without a mass: the simulator needs it.
  const std::string f = write_file("nomass.yaml", "hand: {preset: proposal_llr_2f}\nobject: {superquadric: {semi_axes_m: [0.05, 0.05, 0.05]}, material: {E_Pa: 1e6, nu: 0.4}}\n");
  const Run r = run("sim " + f + " --out " + scratch() + "/bad");
  assert_int_equal(r.code, 2);
  assert_true(r.err.find("object.mass_kg") != std::string::npos);
  // No output directory.
  assert_int_equal(run("sim " + kProposal).code, 2);
  // Missing file.
  assert_int_equal(run("sim " + scratch() + "/none.yaml --out " + scratch() + "/bad").code, 2);
  // A tolerance that is no accuracy (accuracy.hpp's [1e-9, 1e-3] m), and one beside a fixed step.
  for (const char* bad : {"0", "-1e-6", "0.01", "nan", "1e-10"}) {
    const Run t = run("sim " + kProposal + " --out " + scratch() + "/bad --tolerance-m " + bad);
    SG_ASSERT_TRUE_MSG(t.code == 2, "--tolerance-m %s: exit %d (%s)", bad, t.code, t.err.c_str());
    SG_ASSERT_TRUE_MSG(t.err.find("--tolerance-m") != std::string::npos, "message '%s' does not name --tolerance-m",
                       t.err.c_str());
  }
  const Run t = run("sim " + kProposal + " --out " + scratch() + "/bad --tolerance-m 1e-6 --dt 1e-4");
  assert_int_equal(t.code, 2);
  assert_true(t.err.find("--tolerance-m") != std::string::npos && t.err.find("--dt") != std::string::npos);
  assert_int_equal(run("sim --hold " + scratch() + "/none.json --tolerance-m 0").code, 2);
}

static void hold_test_exit_codes_and_json(void**) {
  // A plan written by hand in the softgrasp-plan/1 format: two antipodal fingertips on a 40 mm
  // sphere; 4 N of grip carries 1.96 N of weight with mu = 0.5, 0.5 N does not.
  auto plan = [](double fn, double pen) {
    char buf[4096];
    std::snprintf(buf, sizeof buf, R"({"format": "softgrasp-plan/1",
 "contacts": [{"point_m": [0.04, 0, 0], "push_dir": [-1, 0, 0], "mu": 0.5, "penetration_setpoint_m": %.9g, "planned_normal_force_N": %g},
              {"point_m": [-0.04, 0, 0], "push_dir": [1, 0, 0], "mu": 0.5, "penetration_setpoint_m": %.9g, "planned_normal_force_N": %g}],
 "input": {"object": {"superquadric": {"semi_axes_m": [0.04, 0.04, 0.04]}, "material": {"E_Pa": 2e6, "nu": 0.35}, "mass_kg": 0.2, "mu": 0.5},
           "fingertip": {"radius_m": 0.0125, "material": {"E_Pa": 9e5, "nu": 0.49}},
           "contacts": [{"point_m": [0.04, 0, 0], "push_dir": [-1, 0, 0]}, {"point_m": [-0.04, 0, 0], "push_dir": [1, 0, 0]}],
           "loads": [{"label": "weight", "wrench": [0, 0, -1.96, 0, 0, 0]}]}})", pen, fn, pen, fn);
    return std::string(buf);
  };
  // Penetrations from circular Hertz, R = 40*12.5/52.5 mm, E* = 1/((1-.35^2)/2e6 + (1-.49^2)/9e5).
  const double E = 1.0 / ((1 - 0.35 * 0.35) / 2e6 + (1 - 0.49 * 0.49) / 0.9e6), R = 0.04 * 0.0125 / 0.0525;
  auto pen = [&](double P) { return std::cbrt(9 * P * P / (16 * E * E * R)); };
  Run r = run("sim --hold " + write_file("good.json", plan(4.0, pen(4.0))) + " --json");
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  assert_true(j["all_held"].get<bool>());
  assert_true(j["loads"][0]["held"].get<bool>());
  assert_int_equal(j["loads"][0]["contacts"].size(), 2);
  r = run("sim --hold " + write_file("weak.json", plan(0.5, pen(0.5))));
  assert_int_equal(r.code, 1);
  assert_true(r.out.find("NO") != std::string::npos);
  r = run("sim --hold " + write_file("notplan.json", "{\"object\": {}}"));
  assert_int_equal(r.code, 2);
  assert_true(r.err.find("format") != std::string::npos);
}

// Mesh and composite objects (issue 4's gap: the simulator used to take superquadrics only).
static void mesh_and_composite_plans_hold_test(void**) {
  const std::string mesh = std::string(SOFTGRASP_EXAMPLES) + "/objects/pepper_lobed.ply";
  // The meshed pepper (examples/plan_pepper_mesh.yaml with fewer loads and one start, to stay
  // quick): plan it, then hold-test the plan.
  const std::string yaml = write_file("pepper_mesh.yaml",
                                      "object:\n  preset: sweet_pepper\n  mesh: {file: " + mesh + ", units: mm}\n"
                                      "fingertip: {preset: dragon_skin_30}\nk: 3\nloads:\n  - {family: gravity, directions: 6}\n"
                                      "constraints:\n  min_distance_m: 0.025\n"
                                      "  exclusions: [{label: stem, axis: [0, 0, 1], half_angle_rad: 0.5}]\nstarts: 1\n");
  // The plan goes to another directory than its input: it must still find the mesh.
  Run r = run("plan " + yaml + " --out " + scratch() + "/pepper_mesh_plan.json");
  SG_ASSERT_TRUE_MSG(r.code == 0, "plan: exit %d: %s", r.code, r.err.c_str());
  const nlohmann::json plan = nlohmann::json::parse(slurp(scratch() + "/pepper_mesh_plan.json"));
  r = run("sim --hold " + scratch() + "/pepper_mesh_plan.json --json");
  SG_ASSERT_TRUE_MSG(r.code == 0 || r.code == 1, "hold: exit %d: %s", r.code, r.err.c_str());
  nlohmann::json j = nlohmann::json::parse(r.out);
  assert_true(j["format"] == "softgrasp-hold/1");
  assert_int_equal(j["loads"].size(), 6);
  for (const auto& l : j["loads"]) {
    assert_true(l["held"].is_boolean());
    assert_int_equal(l["contacts"].size(), 3);
    for (const auto& c : l["contacts"]) assert_true(c["peak_normal_force_N"].get<double>() > 0.0);
  }
  // The settled grasp carries the planned forces: the servos are set for the planned force at
  // the planned penetration; the facets' depth error (O(h^2), ~8 % of the 0.6 mm penetration
  // on this 5120-triangle mesh) moves it by at most ~15 %.
  for (size_t i = 0; i < 3; ++i) {
    const double planned = plan["contacts"][i]["planned_normal_force_N"].get<double>();
    const double settled = j["settled_normal_force_N"][i].get<double>();
    SG_ASSERT_TRUE_MSG(std::fabs(settled / planned - 1.0) < 0.15, "contact %zu: settled %.4g N, planned %.4g N", i, settled,
                       planned);
  }
  // The composite pepper (body + excluded peduncle) of examples/plan_pepper_composite.yaml,
  // fewer loads and one start: every load held.
  const std::string comp = write_file(
      "pepper_comp.yaml",
      "object:\n  preset: sweet_pepper\n  composite:\n"
      "    - {name: body, superquadric: {semi_axes_m: [0.040, 0.040, 0.045], exponents: [0.8, 0.6]}}\n"
      "    - {name: peduncle, superquadric: {semi_axes_m: [0.006, 0.006, 0.015], exponents: [0.3, 1.0]},\n"
      "       position_m: [0, 0, 0.055], exclude: true}\n"
      "fingertip: {preset: dragon_skin_30}\nk: 3\nloads:\n  - {family: gravity, directions: 6}\n"
      "  - {family: pull, magnitude_N: 4, direction: [0, 0, 1], point_m: [0, 0, 0.065], label: stem-pull}\n"
      "constraints:\n  min_distance_m: 0.025\nstarts: 1\n");
  r = run("plan " + comp + " --out " + scratch() + "/pepper_comp_plan.json");
  SG_ASSERT_TRUE_MSG(r.code == 0, "plan: exit %d: %s", r.code, r.err.c_str());
  r = run("sim --hold " + scratch() + "/pepper_comp_plan.json --json");
  SG_ASSERT_TRUE_MSG(r.code == 0, "hold: exit %d: %s %s", r.code, r.err.c_str(), r.out.c_str());
  j = nlohmann::json::parse(r.out);
  assert_true(j["all_held"].get<bool>());
  // A scenario with the mesh object: the LLR fingers close on the meshed pepper.
  const std::string scn = write_file("mesh_scenario.yaml",
                                     "hand: {preset: proposal_llr_2f}\nobject:\n  preset: sweet_pepper\n"
                                     "  mesh: {file: " + mesh + ", units: mm}\n"
                                     "initial:\n  object: {position_m: [0.0, 0.05, 0.0]}\n"
                                     "controller:\n  penetration_m: 0.3\n  engage: {gain_per_m: 2.0e3, radius_m: 1.0e-3, on: surface, latch: true,"
                                     " latch_normal: false, latch_position: false, penetration_approach_m: 0.05}\n"
                                     "duration_s: 1.0\n");
  r = run("sim " + scn + " --out " + scratch() + "/mesh_scenario");
  SG_ASSERT_TRUE_MSG(r.code == 0, "sim: exit %d: %s", r.code, r.err.c_str());
  assert_true(r.out.find("first at 0.") != std::string::npos);  // the tips touched the mesh within the second
  assert_true(slurp(scratch() + "/mesh_scenario/timeseries.csv").rfind("t_s,object_x_m,object_y_m,object_z_m,", 0) == 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(proposal_scenario_end_to_end),
      cmocka_unit_test(fixed_step_option),
      cmocka_unit_test(bad_scenarios_exit_2_naming_the_field),
      cmocka_unit_test(hold_test_exit_codes_and_json),
      cmocka_unit_test(mesh_and_composite_plans_hold_test),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

// Tests for sim/scenario_input: every field the scenario reader checks is rejected with that
// field named (InputError::field()), the documented defaults are applied when a field is left
// out, and the values given land where they belong (model, initial state, controller,
// integrator). Fixture: a minimal valid scenario (JSON), patched per case (RFC 7386 merge patch:
// null removes a key).
#include "sg_test.hpp"
#include "../io/input_error_check.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/sim/hand_presets.hpp"
#include "softgrasp/sim/scenario_input.hpp"

using namespace softgrasp;
using nlohmann::json;

namespace {

json base() {
  return json::parse(R"({
    "hand": {"preset": "proposal_llr_2f"},
    "object": {"preset": "proposal_ellipsoid"}
  })");
}

Scenario read_patched(const std::string& patch) {
  json d = base();
  d.merge_patch(json::parse(patch));
  return read_scenario(d, "");
}

}  // namespace

static void defaults_are_the_documented_ones(void**) {
  const Scenario sc = read_patched("{}");
  // Contact: no `contact` block -> relaxation 2 ms (scenario_input.cpp), torsion 0.01 (Table A.1).
  SG_ASSERT_NEAR(sc.model.contact.relaxation_time_s, 2e-3, 0);
  SG_ASSERT_NEAR(sc.model.contact.torsion_viscosity, 0.01, 0);
  assert_true(sc.model.g_W_m_s2 == Eigen::Vector3d::Zero());  // Table A.1: g = 0
  SG_ASSERT_NEAR(sc.duration_s, 5.0, 0);
  SG_ASSERT_NEAR(sc.output_dt_s, 0.005, 0);
  assert_true(sc.integrator.method == IntegratorMethod::kDormandPrince45);
  // Default accuracy: tolerance_m (accuracy.hpp), an absolute control, 1e-8 m -> default_atol.
  SG_ASSERT_NEAR(sc.tolerance_m, kDefaultTolerance_m, 0);
  SG_ASSERT_NEAR(sc.integrator.rtol, 0, 0);
  SG_ASSERT_NEAR(sc.integrator.atol[0], kDefaultTolerance_m, 1e-12 * kDefaultTolerance_m);
  SG_ASSERT_NEAR(sc.integrator.atol[7], 10 * kDefaultTolerance_m, 1e-10 * kDefaultTolerance_m);  // object velocity /s
  SG_ASSERT_NEAR(sc.integrator.h_max_s, 5e-3, 0);
  SG_ASSERT_NEAR(sc.integrator.fixed_dt_s, 1e-4, 0);
  assert_int_equal(sc.integrator.atol.size(), sc.model.n_state);
  // Initial state: object at rest at the origin, fingers at their home (folded) positions.
  assert_true(sc.initial_object.p_W_m == Eigen::Vector3d::Zero());
  SG_ASSERT_NEAR(sc.initial_object.q_WB.w(), 1.0, 0);
  const HandModel preset = hand_preset("proposal_llr_2f");
  assert_int_equal(sc.q0.size(), preset.fingers.size());
  for (size_t i = 0; i < preset.fingers.size(); ++i)
    for (int j = 0; j < preset.fingers[i].dofs(); ++j) {
      SG_ASSERT_NEAR(sc.q0[i][j], preset.fingers[i].joints[j].q_home, 0);
      SG_ASSERT_NEAR(sc.qd0[i][j], 0.0, 0);
    }
  // Controller: the struct's defaults (controller.hpp) and the target at the origin.
  SG_ASSERT_NEAR(sc.grip.penetration_m, 0.005, 0);
  SG_ASSERT_NEAR(sc.grip.kp_grasp.x(), 5, 0);
  SG_ASSERT_NEAR(sc.grip.kd_grasp.y(), 1, 0);
  SG_ASSERT_NEAR(sc.grip.kp_pos.z(), 10, 0);
  SG_ASSERT_NEAR(sc.grip.kd_pos.x(), 2, 0);
  SG_ASSERT_NEAR(sc.grip.engage_gain_per_m, 2e3, 0);
  SG_ASSERT_NEAR(sc.grip.engage_radius_m, 5e-3, 0);
  assert_false(sc.grip.engage_on_surface);
  assert_false(sc.grip.latch_contact);
  assert_true(sc.grip.target_p_W_m == Eigen::Vector3d::Zero());
  // Default nominal contacts: on the ray from the object's centre toward each finger's base
  // (the LLR bases are at x = +-0.25 m: the ellipsoid's x vertices (+-0.05, 0, 0), normal -+x).
  const Superquadric e = make_superquadric({0.05, 0.07, 0.1}, 1, 1);
  for (size_t i = 0; i < 2; ++i) {
    const double sx = preset.fingers[i].X_world_base.translation().x() > 0 ? 1.0 : -1.0;
    SG_ASSERT_NEAR((sc.grip.r_B_m[i] - Eigen::Vector3d(sx * 0.05, 0, 0)).norm(), 0.0, 1e-12);
    SG_ASSERT_NEAR((sc.grip.n_in_B[i] - Eigen::Vector3d(-sx, 0, 0)).norm(), 0.0, 1e-9);
    SG_ASSERT_NEAR(inside_outside(e, sc.grip.r_B_m[i]), 1.0, 1e-12);
    SG_ASSERT_NEAR(sc.grip.tip_radius_m[i], preset.fingers[i].tip.radius_m, 0);
  }
}

static void given_values_land_where_they_belong(void**) {
  const Scenario sc = read_patched(R"({
    "fingertip": {"radius_m": 0.01, "material": {"G_Pa": 5e5, "nu": 0.45}},
    "initial": {"object": {"position_m": [0, 0.2, 0.1], "rpy_rad": [0, 0, 1.0], "velocity_m_s": [1, 2, 3],
                           "angular_velocity_rad_s": [0.1, 0.2, 0.3]},
                "q": [[0.01, 0.02, 0.3], [-0.01, -0.02, 0.2]]},
    "target": {"position_m": [0.01, 0.02, 0.03], "rpy_rad": [0.5, 0, 0]},
    "contact": {"mu": 0.7, "relaxation_time_s": 0.004, "torsion_viscosity": 0.02},
    "controller": {"penetration_m": 0.3, "kp_grasp": 7, "kd_grasp": [1, 2, 3], "kp_pos": [4, 5, 6], "kd_pos": 0,
                   "engage": {"gain_per_m": 1000, "radius_m": 0.002, "on": "surface", "latch": true,
                              "latch_normal": false, "latch_position": false, "penetration_approach_m": 0.05},
                   "contacts": [{"point_m": [0.1, 0, 0]}, {"surface": [0, 3.141592653589793]}]},
    "gravity_m_s2": [0, 0, -9.81],
    "duration_s": 2, "output_dt_s": 0.01,
    "integrator": {"method": "fixed", "rtol": 1e-5, "max_step_s": 0.002, "dt_s": 2e-4}
  })");
  for (const FingerModel& f : sc.model.hand.fingers) {
    SG_ASSERT_NEAR(f.tip.radius_m, 0.01, 0);
    SG_ASSERT_NEAR(f.tip.material.G_Pa(), 5e5, 1e-6);
  }
  SG_ASSERT_NEAR(sc.model.pairs[0].tip_radius_m, 0.01, 0);
  SG_ASSERT_NEAR(sc.initial_object.p_W_m.y(), 0.2, 0);
  SG_ASSERT_NEAR(rotation_angle_rad(sc.initial_object.q_WB, Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()))), 0.0, 1e-12);
  SG_ASSERT_NEAR(sc.initial_object.v_W_m_s.z(), 3, 0);
  SG_ASSERT_NEAR(sc.initial_object.w_W_rad_s.y(), 0.2, 0);
  SG_ASSERT_NEAR(sc.q0[0][2], 0.3, 0);
  SG_ASSERT_NEAR(sc.q0[1][1], -0.02, 0);
  SG_ASSERT_NEAR(sc.grip.target_p_W_m.z(), 0.03, 0);
  SG_ASSERT_NEAR(rotation_angle_rad(sc.grip.target_q_WB, Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()))), 0.0, 1e-12);
  SG_ASSERT_NEAR(sc.model.contact.mu, 0.7, 0);
  SG_ASSERT_NEAR(sc.model.contact.relaxation_time_s, 0.004, 0);
  SG_ASSERT_NEAR(sc.model.contact.torsion_viscosity, 0.02, 0);
  SG_ASSERT_NEAR(sc.grip.penetration_m, 0.3, 0);
  assert_true(sc.grip.kp_grasp == Eigen::Vector3d::Constant(7));  // a number means all three axes
  assert_true(sc.grip.kd_grasp == Eigen::Vector3d(1, 2, 3));
  assert_true(sc.grip.kp_pos == Eigen::Vector3d(4, 5, 6));
  assert_true(sc.grip.kd_pos == Eigen::Vector3d::Zero());
  SG_ASSERT_NEAR(sc.grip.engage_gain_per_m, 1000, 0);
  SG_ASSERT_NEAR(sc.grip.engage_radius_m, 0.002, 0);
  assert_true(sc.grip.engage_on_surface && sc.grip.latch_contact && !sc.grip.latch_normal && !sc.grip.latch_position);
  SG_ASSERT_NEAR(sc.grip.penetration_approach_m, 0.05, 0);
  // point_m is projected radially onto the surface: (0.1, 0, 0) -> the x vertex (0.05, 0, 0).
  SG_ASSERT_NEAR((sc.grip.r_B_m[0] - Eigen::Vector3d(0.05, 0, 0)).norm(), 0.0, 1e-12);
  // surface [eta, omega] = [0, pi]: (a cos(pi), b sin(pi), 0) = (-0.05, ~0, 0), inward normal +x.
  SG_ASSERT_NEAR((sc.grip.r_B_m[1] - Eigen::Vector3d(-0.05, 0, 0)).norm(), 0.0, 1e-9);
  SG_ASSERT_NEAR(sc.grip.n_in_B[1].x(), 1.0, 1e-9);
  SG_ASSERT_NEAR(sc.model.g_W_m_s2.z(), -9.81, 0);
  SG_ASSERT_NEAR(sc.duration_s, 2, 0);
  SG_ASSERT_NEAR(sc.output_dt_s, 0.01, 0);
  assert_true(sc.integrator.method == IntegratorMethod::kRk4Fixed);
  SG_ASSERT_NEAR(sc.integrator.rtol, 1e-5, 0);
  SG_ASSERT_NEAR(sc.integrator.h_max_s, 0.002, 0);
  SG_ASSERT_NEAR(sc.integrator.fixed_dt_s, 2e-4, 0);
  // The object's mu is the contact default when `contact.mu` is absent (sweet_pepper has one).
  const Scenario s2 = read_patched(R"({"object": {"preset": "sweet_pepper"}})");
  assert_true(s2.model.contact.mu > 0.0);
}

static void bad_fields_are_named(void**) {
  auto r = [](const std::string& t) { return read_patched(t); };
  (void)r("{}");  // the fixture is good
  expect_input_error(r, R"({"colour": 1})", "colour", "unknown field");
  expect_input_error(r, R"({"hand": {"preset": "barrett"}})", "hand.preset", "known:");
  expect_input_error(r, R"({"hand": {"preset": null, "file": "/nonexistent/hand.yaml"}})", "", "/nonexistent/hand.yaml");
  expect_input_error(r, R"({"hand": {"preset": null, "file": "x.yaml", "extra": 1}})", "hand.extra", "unknown field");
  expect_input_error(r, R"({"fingertip": {"preset": "nope"}})", "fingertip.preset", "nope");
  expect_input_error(r, R"({"object": null})", "object", "missing required field");
  expect_input_error(r, R"({"object": {"preset": null, "superquadric": {"semi_axes_m": [0.05, 0.05, 0.05], "exponents": [1, 1]},
                            "material": {"E_Pa": 1e6, "nu": 0.4}}})", "object.mass_kg", "mass");
  expect_input_error(r, R"({"object": {"preset": null, "superquadric": {"semi_axes_m": [0.05, 0.05, 0.05], "exponents": [1, 1]},
                            "mass_kg": 0.2}})", "object.material", "material");
  expect_input_error(r, R"({"contact": {"mu": -1}})", "contact.mu", ">= 0");
  expect_input_error(r, R"({"contact": {"relaxation_time_s": -1}})", "contact.relaxation_time_s", ">= 0");
  expect_input_error(r, R"({"contact": {"torsion_viscosity": -1}})", "contact.torsion_viscosity", ">= 0");
  expect_input_error(r, R"({"contact": {"stiction": 1}})", "contact.stiction", "unknown field");
  expect_input_error(r, R"({"gravity_m_s2": [0, 0]})", "gravity_m_s2", "list of 3");
  expect_input_error(r, R"({"initial": {"pose": 1}})", "initial.pose", "unknown field");
  expect_input_error(r, R"({"initial": {"object": {"position_m": [0, 0]}}})", "initial.object.position_m", "list of 3");
  expect_input_error(r, R"({"initial": {"object": {"spin": 1}}})", "initial.object.spin", "unknown field");
  expect_input_error(r, R"({"initial": {"q": [[0, 0, 0]]}})", "initial.q", "one joint vector per finger (2)");
  expect_input_error(r, R"({"initial": {"q": [[0, 0, 0], [0, 0]]}})", "initial.q[1]", "list of 3");
  expect_input_error(r, R"({"initial": {"q": [[0, 0, 0], [0, 0, 2.0]]}})", "initial.q[1][2]", "outside the joint's limits");
  expect_input_error(r, R"({"target": {"position": [0, 0, 0]}})", "target.position", "unknown field");
  expect_input_error(r, R"({"target": {"rpy_rad": [0, 0]}})", "target.rpy_rad", "list of 3");
  expect_input_error(r, R"({"controller": {"type": "pid"}})", "controller.type", "unknown controller");
  expect_input_error(r, R"({"controller": {"gain": 1}})", "controller.gain", "unknown field");
  expect_input_error(r, R"({"controller": {"penetration_m": -0.1}})", "controller.penetration_m", ">= 0");
  expect_input_error(r, R"({"controller": {"kp_grasp": -5}})", "controller.kp_grasp", ">= 0");
  expect_input_error(r, R"({"controller": {"kd_grasp": [1, -1, 1]}})", "controller.kd_grasp[1]", "gain must be >= 0");
  expect_input_error(r, R"({"controller": {"kp_pos": [10, 10, -10]}})", "controller.kp_pos[2]", "gain must be >= 0");
  expect_input_error(r, R"({"controller": {"kd_pos": [1, 1]}})", "controller.kd_pos", "list of 3");
  expect_input_error(r, R"({"controller": {"engage": {"gain": 1}}})", "controller.engage.gain", "unknown field");
  expect_input_error(r, R"({"controller": {"engage": {"gain_per_m": 0}}})", "controller.engage.gain_per_m", "> 0");
  expect_input_error(r, R"({"controller": {"engage": {"radius_m": -1}}})", "controller.engage.radius_m", "> 0");
  expect_input_error(r, R"({"controller": {"engage": {"on": "contact"}}})", "controller.engage.on",
                     "expected nominal_point or surface");
  expect_input_error(r, R"({"controller": {"engage": {"latch": 1}}})", "controller.engage.latch", "true or false");
  expect_input_error(r, R"({"controller": {"engage": {"latch": true}}})", "controller.engage.latch", "needs on: surface");
  expect_input_error(r, R"({"controller": {"engage": {"latch_normal": "no"}}})", "controller.engage.latch_normal",
                     "true or false");
  expect_input_error(r, R"({"controller": {"engage": {"latch_position": 0}}})", "controller.engage.latch_position",
                     "true or false");
  expect_input_error(r, R"({"controller": {"engage": {"penetration_approach_m": -1}}})",
                     "controller.engage.penetration_approach_m", ">= 0");
  expect_input_error(r, R"({"controller": {"contacts": [{"point_m": [0.05, 0, 0]}]}})", "controller.contacts",
                     "one nominal contact per finger (2)");
  expect_input_error(r, R"({"controller": {"contacts": [{"point_m": [0.05, 0, 0]}, {}]}})", "controller.contacts[1]",
                     "exactly one of point_m");
  expect_input_error(r, R"({"controller": {"contacts": [{"point_m": [0.05, 0, 0]}, {"point_m": [0.05, 0, 0], "surface": [0, 0]}]}})",
                     "controller.contacts[1]", "exactly one of point_m");
  expect_input_error(r, R"({"controller": {"contacts": [{"point_m": [0, 0, 0]}, {"surface": [0, 0]}]}})",
                     "controller.contacts[0].point_m", "centre is not a surface point");
  expect_input_error(r, R"({"controller": {"contacts": [{"point_m": [0.05, 0, 0]}, {"surface": [0]}]}})",
                     "controller.contacts[1].surface", "list of 2");
  expect_input_error(r, R"({"controller": {"contacts": [{"point_m": [0.05, 0, 0]}, {"normal": [1, 0, 0]}]}})",
                     "controller.contacts[1].normal", "unknown field");
  // Default nominal contacts need the finger bases away from the target.
  expect_input_error(r, R"({"target": {"position_m": [0.25, 0, 0]}})", "controller.contacts", "has its base at the target");
  expect_input_error(r, R"({"duration_s": 0})", "duration_s", "> 0");
  expect_input_error(r, R"({"output_dt_s": -1})", "output_dt_s", "> 0");
  expect_input_error(r, R"({"duration_s": 100, "output_dt_s": 1e-6})", "output_dt_s", "more than 1e7 output rows");
  expect_input_error(r, R"({"integrator": {"method": "euler"}})", "integrator.method", "unknown method 'euler'");
  expect_input_error(r, R"({"integrator": {"rtol": 0}})", "integrator.rtol", "> 0");
  expect_input_error(r, R"({"integrator": {"rtol": 0.5}})", "integrator.rtol", "no error control");
  expect_input_error(r, R"({"integrator": {"max_step_s": 0}})", "integrator.max_step_s", "> 0");
  expect_input_error(r, R"({"integrator": {"dt_s": -1e-4}})", "integrator.dt_s", "> 0");
  expect_input_error(r, R"({"integrator": {"order": 4}})", "integrator.order", "unknown field");
  expect_input_error(r, R"({"integrator": {"tolerance_m": 0}})", "integrator.tolerance_m", "must be in [1e-09, 0.001] m");
  expect_input_error(r, R"({"integrator": {"tolerance_m": 0.01}})", "integrator.tolerance_m", "must be in");
  expect_input_error(r, R"({"integrator": {"tolerance_m": "fine"}})", "integrator.tolerance_m", "number");
  expect_input_error(r, R"({"integrator": {"tolerance_m": 1e-6, "rtol": 1e-6}})", "integrator.rtol", "not both");
}

static void relative_hand_file_is_resolved_against_the_scenario(void**) {
  // The shipped three-finger hand file, named relative to examples/.
  json d = base();
  d["hand"] = {{"file", "hands/three_finger_3j.yaml"}};
  d["object"] = {{"preset", "proposal_ellipsoid"}};
  const Scenario sc = read_scenario(d, SOFTGRASP_EXAMPLES);
  assert_int_equal(sc.model.hand.fingers.size(), 3);
  assert_int_equal(sc.q0.size(), 3);
}

static void mesh_and_composite_objects_are_accepted(void**) {
  const std::string mesh = std::string(SOFTGRASP_EXAMPLES) + "/objects/pepper_lobed.ply";
  const Scenario sc = read_patched(R"({"object": {"preset": "sweet_pepper", "mesh": {"file": ")" + mesh +
                                   R"(", "units": "mm"}}})");
  assert_true(sc.model.object.surface != nullptr);
  assert_true(std::string(sc.model.object.surface->kind()) == "mesh");
  assert_true(sc.grip.surface == sc.model.object.surface);
  // Inertia of the uniform solid the mesh encloses (about its centroid, the frame's origin).
  const Eigen::Matrix3d I = sc.model.object.surface->inertia_kg_m2(sc.model.object.body.mass_kg);
  SG_ASSERT_NEAR((sc.model.object.body.inertia_B_kg_m2 - I).norm(), 0.0, 1e-15);
  // Default nominal contacts: on the mesh, on the rays toward the finger bases (+-x).
  for (size_t i = 0; i < 2; ++i) {
    const ClosestPoint cp = sc.model.object.surface->closest(sc.grip.r_B_m[i]);
    SG_ASSERT_NEAR(cp.signed_distance_m, 0.0, 1e-12);
    SG_ASSERT_NEAR(sc.grip.r_B_m[i].normalized().cwiseAbs().x(), 1.0, 1e-12);
    assert_true(sc.grip.n_in_B[i].dot(sc.grip.r_B_m[i]) < 0.0);  // inward
  }
  // A composite: nominal points given as points are projected onto the union along their ray.
  const Scenario sc2 = read_patched(R"({"object": {"preset": "sweet_pepper", "composite": [
      {"name": "body", "superquadric": {"semi_axes_m": [0.04, 0.04, 0.045], "exponents": [0.8, 0.6]}},
      {"name": "peduncle", "superquadric": {"semi_axes_m": [0.006, 0.006, 0.015], "exponents": [0.3, 1.0]},
       "position_m": [0, 0, 0.055], "exclude": true}]},
    "controller": {"contacts": [{"point_m": [1, 0, 0]}, {"point_m": [-1, 0, 0]}]}})");
  assert_true(std::string(sc2.model.object.surface->kind()) == "composite");
  for (size_t i = 0; i < 2; ++i)
    SG_ASSERT_NEAR(sc2.model.object.surface->closest(sc2.grip.r_B_m[i]).signed_distance_m, 0.0, 1e-12);
  // Surface coordinates need a superquadric.
  auto r = [&](const std::string& t) { return read_patched(t); };
  expect_input_error(r,
                     R"({"object": {"preset": "sweet_pepper", "mesh": {"file": ")" + mesh +
                         R"(", "units": "mm"}}, "controller": {"contacts": [{"point_m": [1, 0, 0]}, {"surface": [0, 0]}]}})",
                     "controller.contacts[1].surface", "need a superquadric object");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(defaults_are_the_documented_ones),
      cmocka_unit_test(given_values_land_where_they_belong),
      cmocka_unit_test(bad_fields_are_named),
      cmocka_unit_test(relative_hand_file_is_resolved_against_the_scenario),
      cmocka_unit_test(mesh_and_composite_objects_are_accepted),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

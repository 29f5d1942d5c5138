// Tests for sim/hand_input: the shipped hand files are the presets, write/read round trips,
// preset overrides, and every bad-input class rejected with the field that is wrong.
#include "sg_test.hpp"
#include "../io/input_error_check.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/presets.hpp"
#include "softgrasp/sim/hand_input.hpp"
#include "softgrasp/sim/hand_presets.hpp"

using namespace softgrasp;
using Eigen::Vector3d;

static HandModel read(const std::string& text) { return read_hand(parse_document(text, "hand.yaml")); }

/// Field-by-field equality within `tol` (lengths, angles, masses; inertias relative).
static void assert_same_hand(const HandModel& a, const HandModel& b, double tol) {
  assert_string_equal(a.name.c_str(), b.name.c_str());
  assert_int_equal(static_cast<int>(a.fingers.size()), static_cast<int>(b.fingers.size()));
  for (size_t i = 0; i < a.fingers.size(); ++i) {
    const FingerModel &fa = a.fingers[i], &fb = b.fingers[i];
    assert_string_equal(fa.name.c_str(), fb.name.c_str());
    SG_ASSERT_NEAR((fa.X_world_base.matrix() - fb.X_world_base.matrix()).cwiseAbs().maxCoeff(), 0, tol);
    assert_int_equal(fa.dofs(), fb.dofs());
    for (size_t k = 0; k < fa.joints.size(); ++k) {
      const JointModel &ja = fa.joints[k], &jb = fb.joints[k];
      assert_string_equal(ja.name.c_str(), jb.name.c_str());
      assert_true(ja.type == jb.type);
      SG_ASSERT_NEAR((ja.X_parent_joint.matrix() - jb.X_parent_joint.matrix()).cwiseAbs().maxCoeff(), 0, tol);
      SG_ASSERT_NEAR((ja.axis - jb.axis).norm(), 0, tol);
      SG_ASSERT_NEAR(ja.q_min, jb.q_min, tol);
      SG_ASSERT_NEAR(ja.q_max, jb.q_max, tol);
      SG_ASSERT_NEAR(ja.damping, jb.damping, tol);
      SG_ASSERT_NEAR(ja.mass_kg, jb.mass_kg, tol);
      SG_ASSERT_NEAR((ja.com_m - jb.com_m).norm(), 0, tol);
      SG_ASSERT_NEAR((ja.inertia_kg_m2 - jb.inertia_kg_m2).norm(), 0, tol * ja.inertia_kg_m2.norm());
      SG_ASSERT_NEAR(ja.q_home, jb.q_home, tol);
    }
    SG_ASSERT_NEAR((fa.tip.center_m - fb.tip.center_m).norm(), 0, tol);
    SG_ASSERT_NEAR(fa.tip.radius_m, fb.tip.radius_m, tol);
    SG_ASSERT_REL(fa.tip.material.E_Pa, fb.tip.material.E_Pa, tol);
    SG_ASSERT_NEAR(fa.tip.material.nu, fb.tip.material.nu, tol);
  }
}

static void example_files_are_the_presets(void** /*state*/) {
  for (const std::string& name : hand_preset_names()) {
    const HandModel from_file = load_hand(std::string(SOFTGRASP_EXAMPLES) + "/hands/" + name + ".yaml");
    // The files print 13-17 significant digits: equal to the preset within 1e-12 (relative for inertias).
    assert_same_hand(from_file, hand_preset(name), 1e-12);
  }
}

static void write_then_read_reproduces_the_hand(void** /*state*/) {
  for (const std::string& name : hand_preset_names()) {
    const HandModel h = hand_preset(name);
    const nlohmann::json doc = write_hand(h);
    assert_same_hand(read_hand(doc), h, 1e-15);
    // Through text, JSON and YAML alike (nlohmann prints round-trip precision).
    assert_same_hand(read_hand(parse_document(doc.dump(), "h.json")), h, 1e-15);
  }
  // A material that is no preset is written as numbers.
  HandModel h = hand_preset("three_finger_3j");
  h.fingers[1].tip.material = make_elastic(3.1e6, 0.45);
  const HandModel back = read_hand(write_hand(h));
  SG_ASSERT_NEAR(back.fingers[1].tip.material.E_Pa, 3.1e6, 0);
  SG_ASSERT_NEAR(back.fingers[1].tip.material.nu, 0.45, 0);
  assert_true(read_hand(write_hand(hand_preset("three_finger_3j"))).fingers[0].tip.material.E_Pa ==
              find_fingertip_preset("dragon_skin_30")->tip.material.E_Pa);
}

static void preset_with_overrides(void** /*state*/) {
  const HandModel h = read(R"(
hand:
  preset: three_finger_3j
  name: mine
  fingers:
    - tip: {radius_m: 0.01, material: rigid}
    - {}
    - joints: [{}, {damping: 0.1, limits: [-0.4, 1.5], armature: 6.5e-4}]
)");
  const HandModel p = hand_preset("three_finger_3j");
  assert_string_equal(h.name.c_str(), "mine");
  assert_int_equal(static_cast<int>(h.fingers.size()), 3);
  SG_ASSERT_NEAR(h.fingers[0].tip.radius_m, 0.01, 0);
  assert_true(h.fingers[0].tip.material.rigid());
  SG_ASSERT_NEAR((h.fingers[0].tip.center_m - p.fingers[0].tip.center_m).norm(), 0, 0);  // untouched sibling field
  SG_ASSERT_NEAR(h.fingers[2].joints[1].damping, 0.1, 0);
  SG_ASSERT_NEAR(h.fingers[2].joints[1].armature, 6.5e-4, 0);  // a geared servo's reflected rotor
  SG_ASSERT_NEAR(h.fingers[2].joints[0].armature, 0.0, 0);      // default: none
  SG_ASSERT_NEAR(read_hand(write_hand(h)).fingers[2].joints[1].armature, 6.5e-4, 0);
  SG_ASSERT_NEAR(h.fingers[2].joints[1].q_min, -0.4, 0);
  SG_ASSERT_NEAR(h.fingers[2].joints[1].q_max, 1.5, 0);
  SG_ASSERT_NEAR(h.fingers[2].joints[1].mass_kg, p.fingers[2].joints[1].mass_kg, 0);
  SG_ASSERT_NEAR(h.fingers[2].joints[2].damping, p.fingers[2].joints[2].damping, 0);
  SG_ASSERT_NEAR(h.fingers[1].tip.radius_m, p.fingers[1].tip.radius_m, 0);
  // The preset name alone is the preset.
  assert_same_hand(read("hand: proposal_llr_2f\n"), hand_preset("proposal_llr_2f"), 0);
  assert_same_hand(read("hand: {preset: proposal_llr_2f}\n"), hand_preset("proposal_llr_2f"), 0);
}

static void defaults_of_optional_fields(void** /*state*/) {
  const HandModel h = read(R"(
hand:
  fingers:
    - name: only
      joints:
        - {name: j, type: revolute, axis: [0, 0, 1], limits: [-1, 1], mass_kg: 0.1, inertia_kg_m2: [1e-4, 1e-4, 1e-4, 0, 0, 0]}
      tip: {center_m: [0, 0, 0.05], radius_m: 0.01}
)");
  assert_string_equal(h.name.c_str(), "custom");
  const JointModel& j = h.fingers[0].joints[0];
  SG_ASSERT_NEAR(j.damping, 0, 0);
  SG_ASSERT_NEAR(j.q_home, 0, 0);
  SG_ASSERT_NEAR(j.com_m.norm(), 0, 0);
  assert_true(j.X_parent_joint.isApprox(Eigen::Isometry3d::Identity()));
  assert_true(h.fingers[0].X_world_base.isApprox(Eigen::Isometry3d::Identity()));
  SG_ASSERT_NEAR(h.fingers[0].tip.material.E_Pa, find_fingertip_preset(kDefaultFingertip)->tip.material.E_Pa, 0);
  // Off-diagonal inertia entries are the tensor entries (URDF order ixx iyy izz ixy ixz iyz).
  const HandModel g = read(R"(
hand:
  fingers:
    - name: only
      joints:
        - {name: j, type: prismatic, axis: [0, 0, 1], limits: [0, 0.1], mass_kg: 0.1,
           inertia_kg_m2: [3e-4, 4e-4, 5e-4, 1e-5, 2e-5, 3e-5]}
      tip: {center_m: [0, 0, 0.05], radius_m: 0.01, material: {E_Pa: 1.0e6, nu: 0.45}}
)");
  const Eigen::Matrix3d& I = g.fingers[0].joints[0].inertia_kg_m2;
  SG_ASSERT_NEAR(I(0, 1), 1e-5, 0);
  SG_ASSERT_NEAR(I(2, 0), 2e-5, 0);
  SG_ASSERT_NEAR(I(1, 2), 3e-5, 0);
  SG_ASSERT_NEAR(I(1, 1), 4e-4, 0);
  assert_true(g.fingers[0].joints[0].type == JointType::kPrismatic);
}

// Two fingers; each error case sets (or adds) one field of the second finger's second joint,
// or replaces its tip.
static const char* kTip = "{center_m: [0, 0, 0.05], radius_m: 0.01, material: rigid}";

static std::string doc(std::vector<std::pair<std::string, std::string>> set, const std::string& tip = kTip) {
  std::vector<std::pair<std::string, std::string>> j1 = {
      {"name", "j1"}, {"type", "revolute"}, {"axis", "[0, 0, 1]"}, {"limits", "[-1, 1]"}, {"mass_kg", "0.1"},
      {"inertia_kg_m2", "[1e-4, 1e-4, 1e-4, 0, 0, 0]"}};
  for (const auto& kv : set) {
    bool found = false;
    for (auto& f : j1)
      if (f.first == kv.first) found = true, f.second = kv.second;
    if (!found) j1.push_back(kv);
  }
  std::string joint = "{";
  for (const auto& f : j1) joint += (joint.size() > 1 ? ", " : "") + f.first + ": " + f.second;
  joint += "}";
  return "hand:\n  name: t\n  fingers:\n    - name: a\n      base: {position_m: [0, 0, 0], rpy_rad: [0, 0, 0]}\n"
         "      joints:\n        - {name: j0, type: revolute, axis: [0, 1, 0], limits: [-1, 1], mass_kg: 0.1,"
         " inertia_kg_m2: [1e-4, 1e-4, 1e-4, 0, 0, 0]}\n"
         "      tip: {center_m: [0, 0, 0.05], radius_m: 0.01}\n"
         "    - name: b\n      joints:\n"
         "        - {name: j0, type: revolute, axis: [0, 1, 0], limits: [-1, 1], mass_kg: 0.1,"
         " inertia_kg_m2: [1e-4, 1e-4, 1e-4, 0, 0, 0]}\n"
         "        - " + joint + "\n      tip: " + tip + "\n";
}

static void bad_files_name_the_field(void** /*state*/) {
  auto r = [](const std::string& t) { return read(t); };
  (void)r(doc({}));  // the fixture is good
  expect_input_error(r, doc({{"axis", "[0, 0, 1.1]"}}), "hand.fingers[1].joints[1].axis", "unit vector");
  expect_input_error(r, doc({{"type", "helical"}}), "hand.fingers[1].joints[1].type", "unknown joint type 'helical'");
  expect_input_error(r, doc({{"limits", "[0.5, 0.2]"}}), "hand.fingers[1].joints[1].limits", "> max");
  expect_input_error(r, doc({{"limits", "[0.5]"}}), "hand.fingers[1].joints[1].limits", "list of 2");
  expect_input_error(r, doc({}, "{center_m: [0, 0, 0.05]}"),
                     "hand.fingers[1].tip.radius_m", "missing required field");
  expect_input_error(r, doc({}, "{center_m: [0, 0, 0.05], radius_m: -0.01}"),
                     "hand.fingers[1].tip.radius_m", "> 0");
  expect_input_error(r, doc({{"stiffness", "3"}}), "hand.fingers[1].joints[1].stiffness", "unknown field");
  expect_input_error(r, doc({}, "{center_m: [0, 0, 0.05], radius_m: 0.01, colour: red}"),
                     "hand.fingers[1].tip.colour", "unknown field");
  expect_input_error(r, doc({}, "{center_m: [0, 0, 0.05], radius_m: 0.01, material: jelly}"),
                     "hand.fingers[1].tip.material", "unknown fingertip material 'jelly'");
  expect_input_error(r, doc({},
                            "{center_m: [0, 0, 0.05], radius_m: 0.01, material: {E_Pa: 1.0e6, G_Pa: 3.0e5, nu: 0.4}}"),
                     "hand.fingers[1].tip.material", "exactly one of E_Pa and G_Pa");
  expect_input_error(r, doc({},
                            "{center_m: [0, 0, 0.05], radius_m: 0.01, material: {E_Pa: 1.0e6, nu: 0.7}}"),
                     "hand.fingers[1].tip.material", "nu");
  expect_input_error(r, doc({{"mass_kg", "-1"}}), "hand.fingers[1].joints[1].mass_kg", "> 0");
  expect_input_error(r, doc({{"damping", "-0.1"}}), "hand.fingers[1].joints[1].damping", ">= 0");
  expect_input_error(r, doc({{"home", "3"}}), "hand.fingers[1].joints[1].home", "outside the limits");
  expect_input_error(r, doc({{"inertia_kg_m2", "[1, 2, 3]"}}), "hand.fingers[1].joints[1].inertia_kg_m2", "list of 6");
  expect_input_error(r, doc({{"inertia_kg_m2", "[1e-4, 1e-4, -1e-4, 0, 0, 0]"}}), "hand.fingers[1].joints[1].inertia_kg_m2",
                     "positive definite");
  expect_input_error(r, doc({{"origin", "{position_m: [0, 0, 0], rpy: [0, 0, 0]}"}}), "hand.fingers[1].joints[1].origin.rpy",
                     "unknown field");
  expect_input_error(r, doc({{"name", "j0"}}), "hand.fingers[1].joints[1].name", "duplicate joint name 'j0'");
  expect_input_error(r, "hand: {fingers: [], colour: red}\n", "hand.colour", "unknown field");
  expect_input_error(r, "hand: {fingers: []}\n", "hand.fingers", "at least one finger");
  expect_input_error(r, "robot: {}\n", "hand", "missing required field");
  expect_input_error(r, "hand: {preset: barrett}\n", "hand.preset", "known: proposal_llr_2f, three_finger_3j");
  expect_input_error(r, "hand: barrett\n", "hand", "known: proposal_llr_2f, three_finger_3j");
  expect_input_error(r, "hand: {preset: three_finger_3j, fingers: [{joints: [{axis: [1, 1, 0]}]}]}\n",
                     "hand.fingers[0].joints[0].axis", "unit vector");
  expect_input_error(r, "hand: {preset: three_finger_3j, fingers: [{nails: 2}]}\n", "hand.fingers[0].nails", "unknown field");
  // A file that cannot be read names the file.
  try {
    (void)load_hand("/nonexistent/hand.yaml");
    fail_msg("read a missing file");
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find("/nonexistent/hand.yaml") != std::string::npos, "%s", e.what());
  }
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(example_files_are_the_presets),
      cmocka_unit_test(write_then_read_reproduces_the_hand),
      cmocka_unit_test(preset_with_overrides),
      cmocka_unit_test(defaults_of_optional_fields),
      cmocka_unit_test(bad_files_name_the_field),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

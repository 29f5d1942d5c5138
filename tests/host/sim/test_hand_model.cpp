// Tests for sim/hand_model: pose conventions (roll-pitch-yaw by hand), hand bookkeeping, and
// validate() rejecting each bad model with the field that is wrong.
#include "sg_test.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/sim/hand_model.hpp"

using namespace softgrasp;
using Eigen::Matrix3d;
using Eigen::Vector3d;

static constexpr double kPi = 3.14159265358979323846;

static JointModel good_joint(const char* name) {
  JointModel j;
  j.name = name;
  j.type = JointType::kRevolute;
  j.axis = Vector3d(0, 0, 1);
  j.q_min = -1;
  j.q_max = 1;
  j.damping = 0.01;
  j.mass_kg = 0.05;
  j.com_m = Vector3d(0, 0, 0.02);
  j.inertia_kg_m2 = Vector3d(2e-5, 2e-5, 1e-5).asDiagonal();
  return j;
}

static HandModel good_hand() {
  HandModel h;
  h.name = "test";
  for (int f = 0; f < 2; ++f) {
    FingerModel fm;
    fm.name = "f" + std::to_string(f);
    fm.joints = {good_joint("a"), good_joint("b"), good_joint("c")};
    fm.tip.center_m = Vector3d(0, 0, 0.05);
    fm.tip.radius_m = 0.01;
    h.fingers.push_back(fm);
  }
  h.fingers[1].joints.pop_back();
  return h;
}

static void rpy_follows_the_urdf_convention(void** /*state*/) {
  // Yaw pi/2 alone maps x to y; roll pi/2 alone maps y to z; pitch pi/2 alone maps z to x.
  SG_ASSERT_NEAR((rotation_from_rpy(Vector3d(0, 0, kPi / 2)) * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 0, 1e-15);
  SG_ASSERT_NEAR((rotation_from_rpy(Vector3d(kPi / 2, 0, 0)) * Vector3d::UnitY() - Vector3d::UnitZ()).norm(), 0, 1e-15);
  SG_ASSERT_NEAR((rotation_from_rpy(Vector3d(0, kPi / 2, 0)) * Vector3d::UnitZ() - Vector3d::UnitX()).norm(), 0, 1e-15);
  // Composition order R = Rz(y) Ry(p) Rx(r): roll first (about the fixed x), yaw last.
  // roll pi/2 then yaw pi/2: y -> z (roll) -> z (yaw keeps z).  x -> x (roll) -> y (yaw).
  const Matrix3d R = rotation_from_rpy(Vector3d(kPi / 2, 0, kPi / 2));
  SG_ASSERT_NEAR((R * Vector3d::UnitY() - Vector3d::UnitZ()).norm(), 0, 1e-15);
  SG_ASSERT_NEAR((R * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 0, 1e-15);
  // Round trip away from gimbal lock, and at it (the rotation is what must survive).
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-3.1, 3.1), p(-1.5, 1.5);
  for (int i = 0; i < 100; ++i) {
    const Vector3d rpy(u(rng), p(rng), u(rng));
    SG_ASSERT_NEAR((rpy_from_rotation(rotation_from_rpy(rpy)) - rpy).norm(), 0, 1e-12);
  }
  // At and near gimbal lock (pitch -> +-pi/2) the angles are ill-conditioned but the rotation
  // they give back must still be the same to rounding.
  for (int k = 0; k <= 16; ++k)
    for (double sign : {1.0, -1.0}) {
      const Matrix3d R = rotation_from_rpy(Vector3d(0.3, sign * (kPi / 2 - (k == 16 ? 0.0 : std::pow(10.0, -k))), -0.2));
      SG_ASSERT_NEAR((rotation_from_rpy(rpy_from_rotation(R)) - R).norm(), 0, 1e-14);
    }
  const Eigen::Isometry3d X = make_pose(Vector3d(1, 2, 3), Vector3d(0, 0, kPi / 2));
  SG_ASSERT_NEAR((X * Vector3d(1, 0, 0) - Vector3d(1, 3, 3)).norm(), 0, 1e-15);
}

static void hand_counts_joints(void** /*state*/) {
  HandModel h = good_hand();
  h.fingers[0].joints[1].q_home = 0.5;
  assert_int_equal(h.dofs(), 5);
  assert_int_equal(h.joint_offset(0), 0);
  assert_int_equal(h.joint_offset(1), 3);
  assert_int_equal(h.joint_offset(2), 5);
  const Eigen::VectorXd q = h.q_home();
  assert_int_equal(static_cast<int>(q.size()), 5);
  SG_ASSERT_NEAR(q[1], 0.5, 0);
  SG_ASSERT_NEAR(q.cwiseAbs().sum(), 0.5, 0);
  assert_string_equal(joint_type_name(JointType::kPrismatic), "prismatic");
  validate(h);  // the fixture is good
}

template <typename Edit>
static void expect_rejected(Edit&& edit, const char* field, const char* words) {
  HandModel h = good_hand();
  edit(h);
  try {
    validate(h, "hand.");
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(e.field() == field, "expected field '%s', got '%s' (%s)", field, e.field().c_str(), e.what());
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find(words) != std::string::npos, "message '%s' lacks '%s'", e.what(), words);
    return;
  }
  fail_msg("validate accepted a bad %s", field);
}

static void validate_names_the_bad_field(void** /*state*/) {
  expect_rejected([](HandModel& h) { h.fingers.clear(); }, "hand.fingers", "at least one finger");
  expect_rejected([](HandModel& h) { h.fingers[1].name = "f0"; }, "hand.fingers[1].name", "duplicate");
  expect_rejected([](HandModel& h) { h.fingers[1].joints.clear(); }, "hand.fingers[1].joints", "at least one joint");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[2].name = "a"; }, "hand.fingers[0].joints[2].name", "duplicate");
  expect_rejected([](HandModel& h) { h.fingers[1].joints[0].axis = Vector3d(0, 0, 2); }, "hand.fingers[1].joints[0].axis",
                  "unit vector");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[1].type = static_cast<JointType>(7); },
                  "hand.fingers[0].joints[1].type", "revolute or prismatic");
  expect_rejected(
      [](HandModel& h) {
        h.fingers[0].joints[1].q_min = 0.5;
        h.fingers[0].joints[1].q_max = 0.2;
      },
      "hand.fingers[0].joints[1].limits", "min 0.5 > max 0.2");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[0].q_home = 2; }, "hand.fingers[0].joints[0].home", "outside");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[0].damping = -1; }, "hand.fingers[0].joints[0].damping", ">= 0");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[2].mass_kg = -0.1; }, "hand.fingers[0].joints[2].mass_kg", "> 0");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[2].mass_kg = 0; }, "hand.fingers[0].joints[2].mass_kg", "> 0");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[0].inertia_kg_m2(0, 1) = 1e-6; },
                  "hand.fingers[0].joints[0].inertia_kg_m2", "not symmetric");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[0].inertia_kg_m2(2, 2) = -1e-6; },
                  "hand.fingers[0].joints[0].inertia_kg_m2", "positive definite");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[0].inertia_kg_m2(2, 2) = 1e-4; },
                  "hand.fingers[0].joints[0].inertia_kg_m2", "triangle inequality");
  expect_rejected([](HandModel& h) { h.fingers[1].tip.radius_m = 0; }, "hand.fingers[1].tip.radius_m", "> 0");
  expect_rejected([](HandModel& h) { h.fingers[1].tip.material.nu = 0.5; }, "hand.fingers[1].tip.material", "nu");
  expect_rejected([](HandModel& h) { h.fingers[0].X_world_base.linear() *= 2.0; }, "hand.fingers[0].base", "orthonormal");
  expect_rejected([](HandModel& h) { h.fingers[0].joints[1].X_parent_joint.translation()[0] = NAN; },
                  "hand.fingers[0].joints[1].origin", "non-finite");
  // Without a prefix the fields are relative to the hand.
  HandModel h = good_hand();
  h.fingers[1].joints[0].axis = Vector3d(1, 1, 0);
  try {
    validate(h);
    fail_msg("accepted a non-unit axis");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "fingers[1].joints[0].axis");
  }
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(rpy_follows_the_urdf_convention),
      cmocka_unit_test(hand_counts_joints),
      cmocka_unit_test(validate_names_the_bad_field),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

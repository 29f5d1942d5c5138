// Tests for sim/controller: A.19's smooth step, A.9-A.13 by hand, the joint PD.
#include "sg_test.hpp"

#include "softgrasp/sim/controller.hpp"

using namespace softgrasp;

static void smooth_step_values(void**) {
  SG_ASSERT_NEAR(smooth_step(0.0, 100.0), 0.5, 0);
  SG_ASSERT_NEAR(smooth_step(0.01, 100.0), 0.5 * (1.0 + std::tanh(1.0)), 1e-15);  // 0.880797...
  SG_ASSERT_NEAR(smooth_step(0.01, 100.0), 0.8807970779778823, 1e-12);
  SG_ASSERT_NEAR(smooth_step(-0.01, 100.0) + smooth_step(0.01, 100.0), 1.0, 1e-15);  // odd about 1/2
  assert_true(smooth_step(-1.0, 100.0) < 1e-40);
  SG_ASSERT_NEAR(smooth_step(1.0, 100.0), 1.0, 1e-15);
}

// One finger, object at d0 = (0, 0.2, 0.1) turned 90 deg about z, nominal point r = (0.05, 0, 0)
// with inward normal (-1, 0, 0) in B: in W, cp = (0, 0.25, 0.1), cp_n = (0, -1, 0).
static void grip_terms_by_hand(void**) {
  GripControllerParams p;
  p.r_B_m = {Eigen::Vector3d(0.05, 0, 0)};
  p.n_in_B = {Eigen::Vector3d(-1, 0, 0)};
  p.tip_radius_m = {0.01};
  p.penetration_m = 0.02;
  p.kp_grasp = Eigen::Vector3d(5, 6, 7);
  p.kd_grasp = Eigen::Vector3d(1, 1, 1);
  p.kp_pos = Eigen::Vector3d(10, 10, 10);
  p.kd_pos = Eigen::Vector3d(2, 3, 4);
  p.engage_radius_m = 0.005;
  p.engage_gain_per_m = 1000;
  RigidBodyState obj;
  obj.p_W_m = Eigen::Vector3d(0, 0.2, 0.1);
  obj.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  obj.v_W_m_s = Eigen::Vector3d(0.1, 0, 0);
  FingerSensing f;
  f.tip_W_m = Eigen::Vector3d(0.01, 0.3, 0.1);   // ft = tip + R cp_n = (0.01, 0.29, 0.1)
  f.tip_v_W_m_s = Eigen::Vector3d(0, -0.2, 0);
  const GripTerms g = grip_terms(p, 0, obj, f);
  // A.9: e = cp + delta cp_n - ft = (0, 0.25 - 0.02 - 0.29, 0.1 - 0.1) + (-0.01, 0, 0) = (-0.01, -0.06, 0)
  // A.10 derivative: cp_v - ft_v = (0.1, 0, 0) - (0, -0.2, 0) = (0.1, 0.2, 0)   (no rotation)
  SG_ASSERT_NEAR(g.grasp_N.x(), 5 * -0.01 + 0.1, 1e-12);
  SG_ASSERT_NEAR(g.grasp_N.y(), 6 * -0.06 + 0.2, 1e-12);
  SG_ASSERT_NEAR(g.grasp_N.z(), 0.0, 1e-12);
  // A.11-A.12 with target at the origin, identity: cp_des = (0.05, 0, 0); cp_err = (0.05, -0.25, -0.1).
  SG_ASSERT_NEAR(g.pos_N.x(), 10 * 0.05 - 2 * 0.1, 1e-12);
  SG_ASSERT_NEAR(g.pos_N.y(), 10 * -0.25, 1e-12);
  SG_ASSERT_NEAR(g.pos_N.z(), 10 * -0.1, 1e-12);
  // A.19: |ft - cp| = |(0.01, 0.04, 0)| = 0.041231 > rho: x = 0.005 - 0.041231.
  SG_ASSERT_NEAR(g.engage, smooth_step(0.005 - std::sqrt(0.01 * 0.01 + 0.04 * 0.04), 1000), 1e-15);
}

static void grip_controller_maps_through_the_jacobian(void**) {
  GripControllerParams p;
  p.r_B_m = {Eigen::Vector3d(0.05, 0, 0)};
  p.n_in_B = {Eigen::Vector3d(-1, 0, 0)};
  p.tip_radius_m = {0.01};
  GripController c(p);
  ControlInput in;
  FingerSensing f;
  f.q = Eigen::VectorXd::Zero(2);
  f.qd = Eigen::VectorXd::Zero(2);
  f.tip_W_m = Eigen::Vector3d(0.2, 0, 0);
  f.J_W = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 2);
  f.J_W(0, 0) = 1.0;   // joint 0 moves the tip along x
  f.J_W(1, 1) = 0.5;   // joint 1 along y, half speed
  in.fingers = {f};
  ControlOutput out;
  c.compute(in, out);
  const GripTerms g = grip_terms(p, 0, in.object, f);
  const Eigen::Vector3d F = g.grasp_N + g.engage * g.pos_N;
  SG_ASSERT_NEAR(out.tau[0][0], F.x(), 1e-12);
  SG_ASSERT_NEAR(out.tau[0][1], 0.5 * F.y(), 1e-12);
  assert_int_equal(out.channels.size(), c.channel_names().size());
}

static void joint_pd(void**) {
  JointPdController c({Eigen::Vector2d(1.0, 2.0)}, {Eigen::Vector2d(10, 20)}, {Eigen::Vector2d(1, 2)});
  ControlInput in;
  FingerSensing f;
  f.q = Eigen::Vector2d(0.5, 2.5);
  f.qd = Eigen::Vector2d(0.1, -0.1);
  in.fingers = {f};
  ControlOutput out;
  c.compute(in, out);
  SG_ASSERT_NEAR(out.tau[0][0], 10 * 0.5 - 0.1, 1e-12);
  SG_ASSERT_NEAR(out.tau[0][1], 20 * -0.5 + 0.2, 1e-12);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(smooth_step_values),
      cmocka_unit_test(grip_terms_by_hand),
      cmocka_unit_test(grip_controller_maps_through_the_jacobian),
      cmocka_unit_test(joint_pd),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

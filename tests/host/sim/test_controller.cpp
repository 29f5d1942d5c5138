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

// penetration_approach_m: delta = d0 + s (delta_pen - d0). Same pose as grip_terms_by_hand, where
// e_y = 0.25 - delta - 0.29 and s is the engagement computed there (unchanged by the option).
static void penetration_engaged_through_the_step(void**) {
  GripControllerParams p;
  p.r_B_m = {Eigen::Vector3d(0.05, 0, 0)};
  p.n_in_B = {Eigen::Vector3d(-1, 0, 0)};
  p.tip_radius_m = {0.01};
  p.penetration_m = 0.02;
  p.penetration_approach_m = 0.005;
  p.kp_grasp = Eigen::Vector3d(5, 6, 7);
  p.engage_radius_m = 0.04;  // |ft - cp| = 0.041231: s = smooth_step(-0.001231, 1000) = 0.079
  p.engage_gain_per_m = 1000;
  RigidBodyState obj;
  obj.p_W_m = Eigen::Vector3d(0, 0.2, 0.1);
  obj.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  FingerSensing f;
  f.tip_W_m = Eigen::Vector3d(0.01, 0.3, 0.1);
  const GripTerms g = grip_terms(p, 0, obj, f);
  const double s = smooth_step(0.04 - std::sqrt(0.01 * 0.01 + 0.04 * 0.04), 1000);
  SG_ASSERT_NEAR(g.engage, s, 1e-12);
  assert_true(s > 0.05 && s < 0.9);
  SG_ASSERT_NEAR(g.grasp_N.y(), 6 * (-0.04 - (0.005 + s * 0.015)), 1e-12);
  SG_ASSERT_NEAR(g.grasp_N.x(), 5 * -0.01, 1e-12);
  // Far from the object (s ~ 0) the approach aims only d0 inside; in full contact, delta_pen.
  f.tip_W_m = Eigen::Vector3d(0.01, 0.5, 0.1);  // e_y = 0.25 - delta - 0.49
  SG_ASSERT_NEAR(grip_terms(p, 0, obj, f).grasp_N.y(), 6 * (-0.24 - 0.005), 1e-9);
  p.penetration_approach_m = -1;  // off: A.9 as written
  SG_ASSERT_NEAR(grip_terms(p, 0, obj, f).grasp_N.y(), 6 * (-0.24 - 0.02), 1e-12);
}

// Latch on a sphere of radius 0.05 at the origin: the tip (radius 0.01) touches at 45 deg in the
// x-y plane, off the nominal point (0.05, 0, 0). latch_normal false keeps the nominal normal
// (-1, 0, 0); latch_position false keeps A.11-A.12 on the nominal point.
static void latch_keeps_nominal_normal_and_position_point(void**) {
  GripControllerParams p;
  p.r_B_m = {Eigen::Vector3d(0.05, 0, 0)};
  p.n_in_B = {Eigen::Vector3d(-1, 0, 0)};
  p.tip_radius_m = {0.01};
  p.penetration_m = 0.1;
  p.kp_grasp = Eigen::Vector3d(5, 5, 5);
  p.kd_grasp = Eigen::Vector3d::Zero();
  p.kp_pos = Eigen::Vector3d(10, 10, 10);
  p.kd_pos = Eigen::Vector3d::Zero();
  p.target_p_W_m = Eigen::Vector3d(0, 0, -0.1);
  p.engage_on_surface = true;
  p.engage_radius_m = 1e-3;
  p.shape = make_superquadric(Eigen::Vector3d(0.05, 0.05, 0.05), 1, 1);
  p.latch_contact = true;
  p.latch_normal = false;
  p.latch_position = false;
  const double c45 = std::sqrt(0.5);
  const Eigen::Vector3d touch(0.05 * c45, 0.05 * c45, 0);
  ControlInput in;
  FingerSensing f;
  f.q = Eigen::VectorXd::Zero(3);
  f.qd = Eigen::VectorXd::Zero(3);
  f.tip_W_m = touch * (0.06 / 0.05);  // tip centre 0.01 outside the touched point: gap 0
  f.J_W = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, 3);
  f.J_W.topRows<3>().setIdentity();
  in.fingers = {f};
  GripController c(p);
  ControlOutput out;
  // The latch is an event (integrator.hpp): g = s - 1/2 while not latched, located by the
  // integrator, then on_event; compute() alone never latches.
  assert_int_equal(c.event_count(), 1);
  assert_true(c.events_armed());
  const double s = smooth_step(1e-3, 2e3);
  double g = 0;
  c.event_values(in, &g);
  SG_ASSERT_NEAR(g, s - 0.5, 1e-12);
  c.compute(in, out);
  assert_false(c.latched()[0]);
  c.on_event(0, in);
  assert_true(c.latched()[0]);
  assert_false(c.events_armed());
  c.event_values(in, &g);
  SG_ASSERT_NEAR(g, -1.0, 0);
  c.compute(in, out);
  SG_ASSERT_NEAR((c.params().r_B_m[0] - touch).norm(), 0.0, 1e-6);
  SG_ASSERT_NEAR((c.params().n_in_B[0] - Eigen::Vector3d(-1, 0, 0)).norm(), 0.0, 1e-12);
  // s = smooth_step(1e-3, 2000) = 0.982. A.9 on the latched point with the nominal normal:
  // ft = tip + R n = tip - (0.01, 0, 0); e = touch + 0.1 (-1, 0, 0) - ft.
  const Eigen::Vector3d ft = f.tip_W_m - Eigen::Vector3d(0.01, 0, 0);
  const Eigen::Vector3d e = touch + Eigen::Vector3d(-0.1, 0, 0) - ft;
  // A.11 on the nominal point: cp_des - cp = (0.05, 0, -0.1) - (0.05, 0, 0) = (0, 0, -0.1).
  const Eigen::Vector3d F = 5 * e + s * Eigen::Vector3d(0, 0, -1.0);
  SG_ASSERT_NEAR((out.tau[0] - F).norm(), 0.0, 1e-6);
  // Default latch: the normal and A.11's point are the touched ones.
  p.latch_normal = true;
  p.latch_position = true;
  GripController d(p);
  d.on_event(0, in);
  d.compute(in, out);
  SG_ASSERT_NEAR((d.params().n_in_B[0] + touch.normalized()).norm(), 0.0, 1e-6);
  const Eigen::Vector3d e2 = touch - 0.1 * touch.normalized() - (f.tip_W_m - 0.01 * touch.normalized());
  const Eigen::Vector3d F2 = 5 * e2 + s * 10 * (Eigen::Vector3d(0, 0, -0.1));
  SG_ASSERT_NEAR((out.tau[0] - F2).norm(), 0.0, 1e-6);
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
      cmocka_unit_test(penetration_engaged_through_the_step),
      cmocka_unit_test(latch_keeps_nominal_normal_and_position_point),
      cmocka_unit_test(joint_pd),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

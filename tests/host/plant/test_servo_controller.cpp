// The simulator's controller seam filled by AX-12A models (host/softgrasp/plant/servo_controller.hpp):
// the firmware's joint <-> servo mapping (servo_map.h), and a servo holding a pendulum against
// gravity at the deflection the compliance law predicts (worked out by hand from the e-manual's
// factory compliance margin, slope and punch), or letting it drop when its torque limit is below
// the load.
#include "sg_test.hpp"

#include "softgrasp/contact/material.hpp"
#include "softgrasp/plant/servo_controller.hpp"
#include "softgrasp/sim/simulator.hpp"

using namespace softgrasp;
using namespace softgrasp::plant;

namespace {

const double kRpu = static_cast<double>(SG_AX_RAD_PER_UNIT);

void write_word(Ax12Servo& s, uint8_t addr, uint16_t v) {
  const uint8_t b[2] = {static_cast<uint8_t>(v & 0xFF), static_cast<uint8_t>(v >> 8)};
  assert_int_equal(s.write(addr, b, 2) & ~SG_DXL_ERR_ANGLE, 0);
}

// A horizontal arm (COM at x = l at q = 0) on a revolute joint about +y, gravity -z: gravity
// turns it toward positive q with torque m g l cos q. An object far away (no contact).
struct Pendulum {
  SimModel m;
  double mass = 0.2, l = 0.153, g = 9.81;
  explicit Pendulum(double armature, double damping) {
    HandModel h;
    h.name = "pendulum";
    FingerModel f;
    f.name = "arm";
    JointModel j;
    j.name = "hinge";
    j.axis = Eigen::Vector3d::UnitY();
    j.q_min = -2.5;
    j.q_max = 2.5;
    j.damping = damping;
    j.armature = armature;
    j.mass_kg = mass;
    j.com_m = Eigen::Vector3d(l, 0, 0);
    j.inertia_kg_m2 = Eigen::Vector3d(1e-5, 1e-5, 1e-5).asDiagonal();
    f.joints.push_back(j);
    f.tip.center_m = Eigen::Vector3d(2 * l, 0, 0);
    f.tip.radius_m = 0.0125;
    f.tip.material = make_elastic_from_shear(6e5, 0.4);
    h.fingers.push_back(f);
    SimObject o;
    o.shape = make_superquadric(Eigen::Vector3d(0.04, 0.04, 0.04), 1.0, 1.0);
    o.body = make_rigid_body(0.1, Eigen::Matrix3d::Identity() * 6.4e-5);
    o.material = make_elastic(2e6, 0.385);
    m = make_sim_model(h, o, ContactParams{}, Eigen::Vector3d(0, 0, -g));
  }
  SimData data(std::shared_ptr<Controller> c) const {
    SimData d = make_sim_data(m, std::move(c));
    RigidBodyState far;
    far.p_W_m = Eigen::Vector3d(5, 0, 0);
    set_state(m, d, far, {Eigen::VectorXd::Zero(1)}, {Eigen::VectorXd::Zero(1)});
    d.settings.h_max_s = 1e-3;
    return d;
  }
};

}  // namespace

static void mapping_is_the_firmwares(void** /*state*/) {
  const ServoJointMap m{1, 512};
  SG_ASSERT_NEAR(servo_units_of(m, 0.0), 512.0, 0.0);
  SG_ASSERT_NEAR(servo_units_of(m, 0.5), 512.0 + 0.5 / kRpu, 1e-9);
  SG_ASSERT_NEAR(joint_angle_of(m, 609.0), 97.0 * kRpu, 1e-12);
  SG_ASSERT_NEAR(servo_speed_of(m, 1.0), 1.0 / kRpu, 1e-9);
  // 300 deg over 1023 units (servo_map.h), and the firmware's own conversion agrees.
  SG_ASSERT_NEAR(1023 * kRpu, 300.0 * 3.14159265358979323846 / 180.0, 1e-6);
  const sg_servo_joint_cfg_t fw{-1, 500, 9.0f, 1.5f, 2.0f};
  const ServoJointMap mm{-1, 500};
  for (uint16_t u : {0, 100, 500, 777, 1023})
    SG_ASSERT_NEAR(joint_angle_of(mm, u), sg_servo_units_to_rad(&fw, u), 1e-6);
  for (double q : {-1.2, -0.3, 0.0, 0.41, 1.9}) {
    assert_int_equal(sg_servo_rad_to_units(&fw, static_cast<float>(q)), static_cast<int>(std::lround(servo_units_of(mm, q))));
  }
}

static void torque_sign_and_present_position(void** /*state*/) {
  Ax12Servo a(1), b(2);
  for (Ax12Servo* s : {&a, &b}) {
    const uint8_t on = 1;
    s->write(SG_AX_ADDR_TORQUE_ENABLE, &on, 1);
    write_word(*s, SG_AX_ADDR_GOAL_POSITION, 530);
  }
  ServoController c({{&a, &b}}, {{ServoJointMap{1, 512}, ServoJointMap{-1, 512}}});
  ControlInput in;
  in.fingers.resize(1);
  in.fingers[0].q = Eigen::Vector2d(0.0, 0.0);
  in.fingers[0].qd = Eigen::Vector2d(0.0, 0.0);
  ControlOutput out;
  c.compute(in, out);
  // Both servos at 512 driving CCW toward 530 (e = 18): the same servo torque, the joint torques
  // of opposite sign (servo_map.h's sign).
  const double tau_servo = a.torque_Nm(512.0, 0.0);
  assert_true(tau_servo > 0.0);
  SG_ASSERT_NEAR(out.tau[0][0], tau_servo, 1e-15);
  SG_ASSERT_NEAR(out.tau[0][1], -tau_servo, 1e-15);
  assert_int_equal(static_cast<int>(out.channels.size()), 2);
  // The plant's update stores the present position (rounded units) the firmware then reads.
  c.update_servos({Eigen::Vector2d(-0.3, -0.3)}, {Eigen::Vector2d(0.0, 0.0)}, 1e-3);
  assert_int_equal(a.word(SG_AX_ADDR_PRESENT_POSITION), static_cast<int>(std::lround(512.0 - 0.3 / kRpu)));  // 453
  assert_int_equal(b.word(SG_AX_ADDR_PRESENT_POSITION), static_cast<int>(std::lround(512.0 + 0.3 / kRpu)));  // 571
  bool threw = false;
  try {
    ServoController bad({{&a, nullptr}}, {{ServoJointMap{}, ServoJointMap{}}});
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  assert_true(threw);
}

static void servo_holds_a_pendulum_where_the_compliance_law_says(void** /*state*/) {
  Ax12Servo s(1);
  const uint8_t on = 1;
  s.write(SG_AX_ADDR_TORQUE_ENABLE, &on, 1);
  write_word(s, SG_AX_ADDR_GOAL_POSITION, 512);  // q = 0: the arm horizontal
  // e-manual factory values: margin 1 unit, slope 32 units, punch 32 (of 1023 of the stall torque).
  assert_int_equal(s.byte(26), 1);
  assert_int_equal(s.byte(28), 32);
  assert_int_equal(s.word(48), 32);
  const double stall = s.params().stall_torque_Nm;  // 1.5 N m
  const Pendulum p(s.params().reflected_inertia_kg_m2, 0.5);
  auto ctl = std::make_shared<ServoController>(std::vector<std::vector<Ax12Servo*>>{{&s}},
                                               std::vector<std::vector<ServoJointMap>>{{ServoJointMap{1, 512}}});
  SimData d = p.data(ctl);
  advance_to(p.m, d, 1.0);
  // Equilibrium: stall (punch / 1023 + (|e| - margin) / slope) = m g l cos q with q = |e| rad/unit
  // (gravity pushes q positive, the servo pulls back CW); fixed point in |e|.
  double e = 6.0;
  for (int i = 0; i < 50; ++i)
    e = 1.0 + 32.0 * (p.mass * p.g * p.l * std::cos(e * kRpu) / stall - 32.0 / 1023.0);
  const double q_expected = e * kRpu;  // ~0.0327 rad (6.4 units)
  SG_ASSERT_NEAR(finger_q(p.m, d, 0)[0], q_expected, 2e-5);
  SG_ASSERT_NEAR(finger_qd(p.m, d, 0)[0], 0.0, 1e-4);
  // The servo's load register reports that torque (CW: bit 10), in 1/1023 of the stall torque.
  ctl->update_servos({finger_q(p.m, d, 0)}, {finger_qd(p.m, d, 0)}, 1e-3);
  const uint16_t load = s.word(SG_AX_ADDR_PRESENT_LOAD);
  assert_true(load & SG_AX_LOAD_DIR_BIT);
  SG_ASSERT_NEAR((load & 0x3FF) / 1023.0 * stall, p.mass * p.g * p.l * std::cos(q_expected), 1.5 / 1023.0);
}

static void torque_limit_below_the_load_lets_it_drop(void** /*state*/) {
  Ax12Servo s(1);
  const uint8_t on = 1;
  s.write(SG_AX_ADDR_TORQUE_ENABLE, &on, 1);
  write_word(s, SG_AX_ADDR_GOAL_POSITION, 512);
  write_word(s, SG_AX_ADDR_TORQUE_LIMIT, 100);  // 100 / 1023 x 1.5 = 0.147 N m < m g l = 0.30 N m
  const Pendulum p(s.params().reflected_inertia_kg_m2, 0.05);
  auto ctl = std::make_shared<ServoController>(std::vector<std::vector<Ax12Servo*>>{{&s}},
                                               std::vector<std::vector<ServoJointMap>>{{ServoJointMap{1, 512}}});
  SimData d = p.data(ctl);
  advance_to(p.m, d, 0.4);
  // Held only where m g l cos q = 0.147 N m: q = acos(0.147 / 0.300) = 1.06 rad or beyond.
  assert_true(finger_q(p.m, d, 0)[0] > 0.5);
  // The torque the servo applies there is its limit.
  const double u = servo_units_of(ServoJointMap{1, 512}, finger_q(p.m, d, 0)[0]);
  SG_ASSERT_NEAR(s.torque_Nm(u, 0.0), -100.0 / 1023.0 * 1.5, 1e-12);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(mapping_is_the_firmwares),
      cmocka_unit_test(torque_sign_and_present_position),
      cmocka_unit_test(servo_holds_a_pendulum_where_the_compliance_law_says),
      cmocka_unit_test(torque_limit_below_the_load_lets_it_drop),
  };
  return cmocka_run_group_tests_name("plant/servo_controller", tests, nullptr, nullptr);
}

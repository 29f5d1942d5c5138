// The plant model (host/softgrasp/plant/plant.hpp) without processes: the firmware's hand and
// devices, the fixture and loads against closed forms, the F/T sensor read through the
// firmware's own driver (ft_sensor.c) against the simulator's contact force, the servo bus, the
// test-rig commands and the ground truth.
#include "sg_test.hpp"

#include "plant_test_support.hpp"
#include "softgrasp/plant/plant.hpp"
extern "C" {
#include "softgrasp_fw/hand.h"
}

using namespace softgrasp;
using namespace softgrasp::plant;

namespace {

const double kRpu = static_cast<double>(SG_AX_RAD_PER_UNIT);

PlantModel model_at(const Eigen::Vector3d& p, FixtureParams fx = {}) {
  PlantOptions o;
  o.object_p_H_m = p;
  o.fixture = fx;
  return make_plant_model(nlohmann::json::parse(planttest::kApplePlan), o);
}

softgrasp::plant_command_t cmd(const std::string& kind, int target = 0, double value = 0, std::array<double, 6> w = {},
                               double ramp = 0, double dur = 0) {
  softgrasp::plant_command_t c{};
  c.kind = kind;
  c.target = target;
  c.value = value;
  for (int i = 0; i < 6; ++i) c.wrench[i] = w[static_cast<size_t>(i)];
  c.ramp_s = ramp;
  c.duration_s = dur;
  return c;
}

}  // namespace

static void the_hand_is_the_firmwares(void** /*state*/) {
  const PlantModel m = model_at(Eigen::Vector3d(0, 0, 0.5));
  sg_hand_config_t cfg;
  sg_hand_default_config(&cfg);
  for (int f = 0; f < 3; ++f) {
    assert_int_equal(m.ft[f].base_id, 1 + f);
    for (int j = 0; j < 3; ++j) {
      assert_int_equal(m.servo_id[f][j], 1 + 3 * f + j);
      assert_int_equal(m.joint_map[f][j].sign, 1);
      SG_ASSERT_NEAR(m.joint_map[f][j].zero_units, 512.0, 0.0);
      SG_ASSERT_NEAR(m.sim.hand.fingers[f].joints[j].armature, 254.0 * 254.0 * 1.0e-8, 1e-12);
    }
    // The plant's kinematics are the firmware's (kinematics.c on hand_config.c), tip and frame.
    std::mt19937 rng(11 + f);
    std::uniform_real_distribution<double> u(-0.4, 1.2);
    FingerData fd = make_finger_data(m.sim.hand.fingers[f]);
    for (int k = 0; k < 20; ++k) {
      Eigen::VectorXd q(3);
      float qf[3];
      for (int j = 0; j < 3; ++j) qf[j] = static_cast<float>(q[j] = u(rng));
      forward_kinematics(m.sim.hand.fingers[f], fd, q);
      sg_fk_out_t out;
      assert_int_equal(sg_fk(&cfg.finger[f].chain, qf, &out), 0);
      for (int r = 0; r < 3; ++r) {
        SG_ASSERT_NEAR(fd.p_world_tip_m[r], out.p_HT_m[r], 2e-6);
        for (int c = 0; c < 3; ++c) SG_ASSERT_NEAR(fd.X_world_joint.back().linear()(r, c), out.R_HT[r][c], 2e-6);
      }
    }
  }
  // The apple preset as the plan names it; its bruise limit.
  SG_ASSERT_NEAR(m.sim.object.body.mass_kg, 0.23, 1e-12);
  SG_ASSERT_NEAR(m.damage_pressure_Pa, 0.29e6, 1e-6);
}

static void free_object_stays_put_and_limp_fingers_stay_home(void** /*state*/) {
  const PlantModel m = model_at(Eigen::Vector3d(0.01, -0.02, 0.5));
  PlantData d = make_plant_data(m);
  std::string why;
  assert_int_equal(static_cast<int>(plant_command(m, d, cmd("fixture", 0, 0.0), 0.0, &why)), static_cast<int>(CommandResult::kDone));
  for (int k = 1; k <= 500; ++k) assert_int_equal(static_cast<int>(plant_step_to(m, d, 1e-3 * k)), 0);
  const RigidBodyState o = object_state(m.sim, d.sim);
  SG_ASSERT_NEAR((o.p_W_m - m.object_start.p_W_m).norm(), 0.0, 1e-12);
  SG_ASSERT_NEAR(o.v_W_m_s.norm(), 0.0, 1e-12);
  for (int f = 0; f < 3; ++f)
    for (int j = 0; j < 3; ++j) SG_ASSERT_NEAR(finger_q(m.sim, d.sim, f)[j], m.sim.hand.fingers[f].joints[j].q_home, 1e-12);
  softgrasp::plant_state_t s;
  fill_plant_state(m, d, s, 123);
  assert_false(s.fixture);
  for (int f = 0; f < 3; ++f) {
    assert_false(s.contact_active[f]);
    SG_ASSERT_NEAR(s.q_rad[f][1], -0.3, 1e-12);
    assert_int_equal(s.servo_error[f][0], 0);
  }
  SG_ASSERT_NEAR(s.t_s, 0.5, 1e-12);
}

static void fixture_deflects_by_load_over_stiffness(void** /*state*/) {
  const PlantModel m = model_at(Eigen::Vector3d(0, 0, 0.5));
  PlantData d = make_plant_data(m);
  // 2 N up and 0.01 N m about z, ramped over 50 ms: x = F / k = 2 / 2e4 = 0.1 mm, theta = T / k_rot
  // = 0.01 / 50 = 0.2 mrad once the critically damped fixture has settled.
  assert_int_equal(static_cast<int>(plant_command(m, d, cmd("load", 0, 0, {0, 0, 2.0, 0, 0, 0.01}, 0.05), 0.0)),
                   static_cast<int>(CommandResult::kDone));
  plant_step_to(m, d, 0.025);
  softgrasp::plant_state_t s;
  fill_plant_state(m, d, s, 0);
  SG_ASSERT_NEAR(s.load[2], 1.0, 1e-12);  // half-way up the ramp
  plant_step_to(m, d, 0.4);
  RigidBodyState o = object_state(m.sim, d.sim);
  SG_ASSERT_REL(o.p_W_m.z() - 0.5, 2.0 / 2e4, 1e-3);
  SG_ASSERT_REL(rotation_angle_rad(m.object_start.q_WB, o.q_WB), 0.01 / 50.0, 1e-3);
  // Released, with the load ramped away: the object is free and 1 N accelerates it at F / m.
  plant_command(m, d, cmd("clear_load", 0, 0, {}, 0.0), 0.4);
  plant_step_to(m, d, 0.6);
  o = object_state(m.sim, d.sim);
  SG_ASSERT_NEAR(o.p_W_m.z() - 0.5, 0.0, 1e-7);
  plant_command(m, d, cmd("fixture", 0, 0.0), 0.6);
  plant_command(m, d, cmd("mark"), 0.6);
  plant_command(m, d, cmd("push", 0, 0, {1.0, 0, 0, 0, 0, 0}, 0, 0.1), 0.6);
  plant_step_to(m, d, 0.7);
  o = object_state(m.sim, d.sim);
  const double a = 1.0 / 0.23;
  SG_ASSERT_REL(o.p_W_m.x() - d.mark_pose.p_W_m.x(), 0.5 * a * 0.01, 2e-3);  // (1/2) (F/m) t^2
  plant_step_to(m, d, 0.8);  // the push has ended: constant velocity a * 0.1 s
  SG_ASSERT_REL(object_state(m.sim, d.sim).v_W_m_s.x(), a * 0.1, 2e-3);
}

static void ft_sensor_reads_the_contact_force_through_the_firmware_driver(void** /*state*/) {
  // Finger 0's home fingertip; the apple (40 mm radius about z) placed radially inward of it so
  // that the tip (12.5 mm) penetrates it by 1 mm.
  const PlantModel probe = model_at(Eigen::Vector3d(0, 0, 0.5));
  PlantData pd = make_plant_data(probe);
  const Eigen::Vector3d tip = tip_position_H(probe, pd, 0);
  const Eigen::Vector3d in = -Eigen::Vector3d(tip.x(), tip.y(), 0).normalized();
  const Eigen::Vector3d centre = tip + in * (0.040 + 0.0125 - 0.001);
  const PlantModel m = model_at(Eigen::Vector3d(0, 0, 0.5));
  PlantData d = make_plant_data(m);

  // The firmware's driver initialises the sensor (calibration rows, counts, units) and tares it
  // with no contact, over the plant's CAN handler.
  sg_hand_config_t cfg;
  sg_hand_default_config(&cfg);
  const sg_ft_cfg_t& fc = cfg.finger[0].ft;
  sg_ft_t ft;
  sg_ft_init(&ft, 0);
  auto exchange = [&](uint32_t now_ms) {
    sg_can_frame_t req;
    if (!sg_ft_poll(&ft, &fc, now_ms, &req)) return;
    std::vector<CanFrame> out;
    plant_can_frame(m, d, req, 0, 1000LL * now_ms, out);
    for (const CanFrame& f : out) sg_ft_on_frame(&ft, &fc, &f, now_ms);
  };
  for (uint32_t t = 0; t < 200 && !sg_ft_ready(&ft); ++t) exchange(t);
  assert_true(sg_ft_ready(&ft));
  assert_int_equal(static_cast<int>(ft.faults), 0);

  // Into contact (the state set directly: the servos are limp, the tip stays where it is).
  std::vector<Eigen::VectorXd> q, qd;
  for (int f = 0; f < 3; ++f) {
    q.push_back(finger_q(m.sim, d.sim, f));
    qd.push_back(Eigen::VectorXd::Zero(3));
  }
  RigidBodyState o;
  o.p_W_m = centre;
  set_state(m.sim, d.sim, o, q, qd);
  d.wrench_fresh = false;
  ft.fresh = false;
  for (uint32_t t = 1000; t < 1004 && !ft.fresh; ++t) exchange(t);
  assert_true(ft.fresh);
  const Vector6d truth = true_tip_wrench_S(m, d, 0);
  const ContactEval& c = d.sim.contacts[0];
  assert_true(c.active);
  assert_true(c.fn_N > 0.5);  // ~1 mm of Hertz penetration: a real force
  // Gauge noise 2 counts (~10 mN per axis), the tare's residual (16 samples), rounding (3 mN).
  for (int r = 0; r < 3; ++r) SG_ASSERT_NEAR(ft.wrench_S[r], truth[r], 0.06);
  for (int r = 3; r < 6; ++r) SG_ASSERT_NEAR(ft.wrench_S[r], truth[r], 2e-3);
  // In the hand frame through the firmware's own tip rotation: the force on the tip is the
  // reaction of the simulator's contact, its normal part the contact's normal force.
  float qf[3];
  for (int j = 0; j < 3; ++j) qf[j] = static_cast<float>(q[0][j]);
  sg_fk_out_t fk;
  sg_fk(&cfg.finger[0].chain, qf, &fk);
  Eigen::Vector3d f_H = Eigen::Vector3d::Zero();
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) f_H[r] += fk.R_HT[r][k] * ft.wrench_S[k];
  for (int r = 0; r < 3; ++r) SG_ASSERT_NEAR(f_H[r], c.f_tip_W_N[r], 0.06);
  SG_ASSERT_NEAR(-c.n_in_W.dot(f_H), c.fn_N, 0.06);
  // Silent on command: no answer at all.
  plant_command(m, d, cmd("ft_silent", 0, 1.0), d.sim.t_s);
  sg_can_frame_t req{};
  req.id = sg_ft_id(fc.base_id, SG_FT_OP_DATA_A);
  req.dlc = 0;
  std::vector<CanFrame> out;
  plant_can_frame(m, d, req, 0, 0, out);
  assert_int_equal(static_cast<int>(out.size()), 0);
  plant_command(m, d, cmd("ft_silent", 0, 0.0), d.sim.t_s);
  plant_can_frame(m, d, req, 0, 0, out);
  assert_int_equal(static_cast<int>(out.size()), 2);
}

static void servo_bus_answers_with_the_plants_joint_angles(void** /*state*/) {
  const PlantModel m = model_at(Eigen::Vector3d(0, 0, 0.5));
  PlantData d = make_plant_data(m);
  // READ present position .. load (36, 6 bytes) of ID 2 (finger 0, flex1, home -0.3 rad).
  uint8_t pkt[16];
  size_t n = sg_dxl_build_read(pkt, sizeof pkt, 2, SG_AX_ADDR_PRESENT_POSITION, 6);
  std::vector<TimedReply> r = plant_servo_bytes(m, d, 0, pkt, n, 0.0, 0, 0);
  assert_int_equal(static_cast<int>(r.size()), 1);
  sg_dxl_parser_t p;
  sg_dxl_parser_reset(&p);
  sg_dxl_status_t st{};
  sg_dxl_rx_t rx = SG_DXL_RX_NONE;
  for (uint8_t b : r[0].bytes) rx = sg_dxl_parse_byte(&p, b, &st);
  assert_int_equal(rx, SG_DXL_RX_PACKET);
  assert_int_equal(st.id, 2);
  assert_int_equal(st.error, 0);
  assert_int_equal(st.n_params, 6);
  assert_int_equal(st.params[0] | (st.params[1] << 8), std::lround(512.0 - 0.3 / kRpu));  // 453
  // The same servo is not on finger 1's bus.
  assert_int_equal(static_cast<int>(plant_servo_bytes(m, d, 1, pkt, n, 0.0, 0, 0).size()), 0);
  // Sync writes feed the loop-period figure (arrival times, monotonic).
  const uint8_t ids[3] = {1, 2, 3};
  uint8_t data[18] = {0};
  n = sg_dxl_build_sync_write(pkt, sizeof pkt, SG_AX_ADDR_GOAL_POSITION, 6, ids, data, 1);
  uint8_t big[64];
  const size_t nb = sg_dxl_build_sync_write(big, sizeof big, SG_AX_ADDR_GOAL_POSITION, 6, ids, data, 3);
  for (int k = 0; k < 4; ++k) plant_servo_bytes(m, d, 0, big, nb, 0.001 * k, 0, 1000 * k + (k == 2 ? 100 : 0));
  assert_int_equal(d.loop.sync_writes(0), 4);
  assert_int_equal(d.loop.period_us(0).count(), 3);
  assert_int_equal(d.loop.period_us(0).max(), 1100);
  assert_int_equal(d.loop.period_us(0).min(), 900);
  (void)n;
}

static void commands_are_checked_and_faults_injected(void** /*state*/) {
  const PlantModel m = model_at(Eigen::Vector3d(0, 0, 0.5));
  PlantData d = make_plant_data(m);
  std::string why;
  assert_int_equal(static_cast<int>(plant_command(m, d, cmd("explode"), 0, &why)), static_cast<int>(CommandResult::kRefused));
  assert_non_null(std::strstr(why.c_str(), "known: load"));
  assert_int_equal(static_cast<int>(plant_command(m, d, cmd("ft_silent", 3, 1.0), 0, &why)), static_cast<int>(CommandResult::kRefused));
  assert_int_equal(static_cast<int>(plant_command(m, d, cmd("servo_overload", 10, 1.0), 0, &why)), static_cast<int>(CommandResult::kRefused));
  assert_int_equal(static_cast<int>(plant_command(m, d, cmd("push", 0, 0, {1, 0, 0, 0, 0, 0}, 0, 0.0), 0, &why)),
                   static_cast<int>(CommandResult::kRefused));
  softgrasp::plant_command_t nan = cmd("load", 0, 0, {0, 0, 0, 0, 0, 0}, 0.1);
  nan.wrench[2] = std::nan("");
  assert_int_equal(static_cast<int>(plant_command(m, d, nan, 0, &why)), static_cast<int>(CommandResult::kRefused));
  assert_int_equal(static_cast<int>(d.counters.bad_commands), 5);
  // Overload on servo ID 5 (finger 1, joint 1): its error byte has bit 5, in the ground truth too.
  assert_int_equal(static_cast<int>(plant_command(m, d, cmd("servo_overload", 5, 1.0), 0)), static_cast<int>(CommandResult::kDone));
  plant_step_to(m, d, 0.002);
  softgrasp::plant_state_t s;
  fill_plant_state(m, d, s, 0);
  assert_int_equal(s.servo_error[1][1] & SG_DXL_ERR_OVERLOAD, SG_DXL_ERR_OVERLOAD);
  assert_int_equal(s.servo_error[0][0], 0);
  assert_int_equal(static_cast<int>(plant_command(m, d, cmd("quit"), 0.002)), static_cast<int>(CommandResult::kQuit));
  const nlohmann::json r = plant_report_json(m, d, 0);
  assert_string_equal(r["format"].get<std::string>().c_str(), "softgrasp-plant-report/1");
  assert_int_equal(r["servo_error"][1][1].get<int>() & SG_DXL_ERR_OVERLOAD, SG_DXL_ERR_OVERLOAD);
  assert_int_equal(r["counters"]["plant_commands_refused"].get<int>(), 5);
  SG_ASSERT_NEAR(r["damage"]["max_pressure_Pa"].get<double>(), 0.29e6, 1e-6);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_hand_is_the_firmwares),
      cmocka_unit_test(free_object_stays_put_and_limp_fingers_stay_home),
      cmocka_unit_test(fixture_deflects_by_load_over_stiffness),
      cmocka_unit_test(ft_sensor_reads_the_contact_force_through_the_firmware_driver),
      cmocka_unit_test(servo_bus_answers_with_the_plants_joint_angles),
      cmocka_unit_test(commands_are_checked_and_faults_injected),
  };
  return cmocka_run_group_tests_name("plant/plant", tests, nullptr, nullptr);
}

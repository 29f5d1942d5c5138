// The LCM <-> CAN bridge (host/softgrasp/comm/bridge.hpp) against an in-process fake bus, on
// memq:// LCM, with the test's own clock: what it forwards (values checked against the frame
// scales of hand_protocol.h, worked out here), how often (100 Hz refresh only while the host
// talks, 10 Hz heartbeat), what it publishes from the hand's frames (joint angles, forward
// kinematics in closed form, forces, status and missed transitions), and how it survives bad
// input: malformed and unknown frames, malformed messages, a silent hand, a bus that goes down.
#include "fake_can.hpp"

#include <lcm/lcm-cpp.hpp>

#include "softgrasp/comm/bridge.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/lcm_util.hpp"

using namespace softgrasp;
using namespace softgrasp::comm;

struct Catcher {
  std::vector<hand_state_t> states;
  std::vector<fingertip_wrench_t> wrenches;
  std::vector<hand_status_t> statuses;
  std::vector<bridge_status_t> bridge;
  void on(const lcm::ReceiveBuffer* rb, const std::string& ch) {
    if (ch == channels::kHandState) states.emplace_back(), assert_true(decode_checked(rb->data, rb->data_size, states.back()) == DecodeStatus::kOk);
    if (ch == channels::kWrench) wrenches.emplace_back(), assert_true(decode_checked(rb->data, rb->data_size, wrenches.back()) == DecodeStatus::kOk);
    if (ch == channels::kHandStatus) statuses.emplace_back(), assert_true(decode_checked(rb->data, rb->data_size, statuses.back()) == DecodeStatus::kOk);
    if (ch == channels::kBridgeStatus) bridge.emplace_back(), assert_true(decode_checked(rb->data, rb->data_size, bridge.back()) == DecodeStatus::kOk);
  }
};

struct Fixture {
  lcm::LCM lcm{"memq://"};
  std::shared_ptr<FakeWire> wire = std::make_shared<FakeWire>();
  std::vector<std::string> log;
  int reopens_asked = 0;
  std::unique_ptr<Bridge> bridge;
  Catcher catcher;
  Fixture() {
    assert_true(lcm.good());
    lcm.subscribe("SOFTGRASP_(HAND_STATE|WRENCH|HAND_STATUS|BRIDGE_STATUS)", &Catcher::on, &catcher);
    bridge = std::make_unique<Bridge>(
        lcm, std::make_unique<FakeBus>(wire),
        [this]() -> std::unique_ptr<CanBus> {
          ++reopens_asked;
          if (wire->down) return nullptr;
          return std::make_unique<FakeBus>(wire);
        },
        BridgeConfig{}, [this](const std::string& s) { log.push_back(s); });
  }
  void step(int64_t t) {
    bridge->step(t);
    while (lcm.handleTimeout(0) > 0) {
    }
  }
  std::vector<CanFrame> sent(uint16_t id) const {
    std::vector<CanFrame> v;
    for (const CanFrame& f : wire->from_bridge)
      if (f.id == id) v.push_back(f);
    return v;
  }
  bool logged(const char* words) const {
    for (const std::string& s : log)
      if (s.find(words) != std::string::npos) return true;
    return false;
  }
};

static hand_command_t command(int mode, int mask) {
  hand_command_t c{};
  c.seq = 1;
  c.mode = static_cast<int8_t>(mode);
  c.finger_mask = static_cast<int8_t>(mask);
  c.clear_faults = 1;
  c.clear_mask = 0x00FF;
  c.send_gains = 1;
  for (int f = 0; f < 3; ++f) {
    c.force_limit_N[f] = 10.0 + f;
    c.kp_grasp_N_per_m[f] = 800 + f;
    c.kd_grasp_Ns_per_m[f] = 2.5;
    c.kp_pos_N_per_m[f] = 300;
    c.kd_pos_Ns_per_m[f] = 1.25;
  }
  c.tlm_period_ms = 20;
  c.status_period_ms = -1;
  return c;
}

static hand_setpoints_t setpoints() {
  hand_setpoints_t s{};
  s.finger_mask = 7;
  for (int f = 0; f < 3; ++f) {
    const double a = 2.0943951 * f;
    s.finger[f].p_HC_m[0] = 0.03 * std::cos(a) + 0.00004;  // 0.04 mm: rounds to 0.0 or 0.1 mm
    s.finger[f].p_HC_m[1] = 0.03 * std::sin(a);
    s.finger[f].p_HC_m[2] = 0.0912345;
    s.finger[f].n_H[0] = -std::cos(a) * 0.6;
    s.finger[f].n_H[1] = -std::sin(a) * 0.6;
    s.finger[f].n_H[2] = 0.8;
    s.finger[f].target_is_force = f == 2;
    s.finger[f].target = f == 2 ? 2.6182 : 0.000871;
  }
  return s;
}

// Fixture: a command for fingers 0 and 2 plus setpoints of all three; one step.
static void forwards_command_and_setpoints_with_the_protocol_scales(void** state) {
  (void)state;
  Fixture fx;
  const hand_setpoints_t sp = setpoints();
  fx.lcm.publish(channels::kSetpoints, &sp);
  fx.step(0);  // setpoints alone go nowhere until a command names the fingers
  assert_int_equal(fx.sent(SG_ID_SP_POINT).size(), 0);
  const hand_command_t c = command(SG_MODE_APPROACH, 0b101);
  fx.lcm.publish(channels::kCommand, &c);
  fx.step(1000);
  // SP frames of fingers 0 and 2 only, then COMMAND.
  assert_int_equal(fx.sent(SG_ID_SP_POINT + 0).size(), 1);
  assert_int_equal(fx.sent(SG_ID_SP_POINT + 1).size(), 0);
  assert_int_equal(fx.sent(SG_ID_SP_DIR + 2).size(), 1);
  const std::vector<CanFrame> cmds = fx.sent(SG_ID_COMMAND);
  assert_int_equal(cmds.size(), 1);
  assert_true(fx.wire->from_bridge.back().id == SG_ID_COMMAND);  // committed after its setpoints
  // Values, against the scales by hand: 0.1 mm position steps, Q15 direction, 1 um / 1 mN target.
  const CanFrame pt0 = fx.sent(SG_ID_SP_POINT)[0];
  assert_int_equal(sg_get_i16(&pt0.data[0]), static_cast<int>(std::lround((0.03 + 0.00004) / 1e-4)));  // 300
  assert_int_equal(sg_get_i16(&pt0.data[4]), 912);                                                      // 91.2345 mm
  assert_int_equal(sg_get_u16(&pt0.data[6]), 871);                                                      // 871 um, kind bit 0
  const CanFrame pt2 = fx.sent(SG_ID_SP_POINT + 2)[0];
  assert_int_equal(sg_get_u16(&pt2.data[6]), 0x8000 | 2618);                                            // force 2.618 N
  const CanFrame dir2 = fx.sent(SG_ID_SP_DIR + 2)[0];
  assert_int_equal(sg_get_i16(&dir2.data[4]), static_cast<int>(std::lround(0.8 * 32767)));
  assert_int_equal(sg_get_u16(&dir2.data[6]), 12000);                                                   // 12 N limit in mN
  sg_msg_command_t cm;
  assert_true(sg_unpack_command(&cmds[0], &cm));
  assert_int_equal(cm.mode, SG_MODE_APPROACH);
  assert_int_equal(cm.finger_mask, 0b101);
  assert_int_equal(cm.flags, SG_CMD_FLAG_CLEAR_FAULTS);
  assert_int_equal(cm.clear_mask, 0x00FF);
  // Gains of all three fingers (Kd in 0.01 N s/m), telemetry period 20 ms with STATUS nominal.
  const std::vector<CanFrame> g1 = fx.sent(SG_ID_GAINS + 1);
  assert_int_equal(g1.size(), 1);
  assert_int_equal(sg_get_u16(&g1[0].data[0]), 801);
  assert_int_equal(sg_get_u16(&g1[0].data[2]), 250);
  const std::vector<CanFrame> tc = fx.sent(SG_ID_TLM_CFG);
  assert_int_equal(tc.size(), 1);
  assert_int_equal(sg_get_u16(&tc[0].data[0]), 20);
  assert_int_equal(sg_get_u16(&tc[0].data[2]), 1000 / SG_NOMINAL_STATUS_HZ);
  // The same command repeated: no second clear, no second TLM_CFG or GAINS (unchanged).
  fx.lcm.publish(channels::kCommand, &c);
  fx.step(2000);
  const std::vector<CanFrame> cmds2 = fx.sent(SG_ID_COMMAND);
  assert_int_equal(cmds2.size(), 2);
  assert_true(sg_unpack_command(&cmds2[1], &cm));
  assert_int_equal(cm.flags, 0);
  assert_int_equal(cm.seq, 1);  // CAN seq counts COMMAND frames
  assert_int_equal(fx.sent(SG_ID_TLM_CFG).size(), 1);
  assert_int_equal(fx.sent(SG_ID_GAINS).size(), 1);
}

// 100 Hz refresh while the host talks, none once it has been quiet for 250 ms; HB at 10 Hz.
static void refreshes_while_the_host_talks_and_heartbeats_always(void** state) {
  (void)state;
  Fixture fx;
  const hand_setpoints_t sp = setpoints();
  const hand_command_t c = command(SG_MODE_GRASP, 7);
  fx.lcm.publish(channels::kSetpoints, &sp);
  fx.lcm.publish(channels::kCommand, &c);
  for (int64_t t = 0; t <= 600000; t += 1000) fx.step(t);
  // At t = 0 on the command, then every 10 ms through t = 250 ms (the host timeout): 26.
  const size_t n = fx.sent(SG_ID_COMMAND).size();
  assert_int_equal(n, 26);
  assert_int_equal(fx.sent(SG_ID_SP_POINT + 1).size(), 26);  // the setpoints go with every COMMAND
  assert_int_equal(fx.sent(SG_ID_HOST_HB).size(), 7);        // t = 0, 100, ..., 600 ms
  assert_true(fx.logged("host silent"));
  assert_false(fx.bridge->counters().can_tx_failures);
}

static void publishes_state_wrench_and_status_from_the_hand(void** state) {
  (void)state;
  Fixture fx;
  CanFrame f{};
  for (uint8_t fi = 0; fi < 3; ++fi) {
    sg_msg_tlm_joints_t tj{};
    tj.q_rad[0] = 0.0f;
    tj.q_rad[1] = fi == 0 ? 1.5707963f : 0.0f;  // finger 0: second joint at 90 deg
    tj.q_rad[2] = 0.0f;
    tj.flags = fi == 1 ? (SG_TLM_FLAG_CONTACT | SG_TLM_FLAG_SENSOR_OK) : SG_TLM_FLAG_SERVOS_OK;
    tj.contact_step = fi == 1 ? 1.0f : 0.0f;
    sg_pack_tlm_joints(fi, &tj, &f);
    fx.wire->to_bridge.push_back(f);
    const float force[3] = {0.5f * fi, -1.25f, 2.0f};
    sg_pack_tlm_force(fi, force, 2.61f + fi, &f);
    fx.wire->to_bridge.push_back(f);
    const float torque[3] = {0.0012f, -0.0034f, 0.0f};
    sg_pack_tlm_torque(fi, torque, &f);
    fx.wire->to_bridge.push_back(f);
  }
  sg_msg_status_t st{SG_MODE_GRASP, SG_MODE_APPROACH, SG_REASON_HOST_REQUEST, 10, 0, 0, 7};
  sg_pack_status(&st, &f);
  fx.wire->to_bridge.push_back(f);
  st.counter = 13;  // two transitions missed
  st.reason = SG_REASON_FAULT;
  st.mode = SG_MODE_RELEASE;
  st.faults = SG_FAULT_FORCE_LIMIT | SG_FAULT_FT_SILENT;
  sg_pack_status(&st, &f);
  fx.wire->to_bridge.push_back(f);
  fx.step(0);
  assert_int_equal(fx.catcher.states.size(), 1);
  const hand_state_t& s = fx.catcher.states[0];
  assert_int_equal(s.fingers_valid, 7);
  SG_ASSERT_NEAR(s.q_rad[0][1], 1.5708, 1e-6);  // 15708 x 1e-4 rad (float)
  // Forward kinematics in closed form (hand_config.c): base at 40 mm radius, angle 120 f deg;
  // links 20 + 70 + 55 mm along base z at q = 0; the second joint at 90 deg about -y turns the
  // last 125 mm toward the palm axis (-x of finger 0's base), at height 20 mm.
  SG_ASSERT_NEAR(s.p_tip_m[0][0], 0.040 - 0.125, 2e-5);
  SG_ASSERT_NEAR(s.p_tip_m[0][1], 0.0, 1e-6);
  SG_ASSERT_NEAR(s.p_tip_m[0][2], 0.020, 2e-5);
  SG_ASSERT_NEAR(s.p_tip_m[1][0], 0.040 * std::cos(2.0943951), 1e-6);
  SG_ASSERT_NEAR(s.p_tip_m[1][1], 0.040 * std::sin(2.0943951), 1e-6);
  SG_ASSERT_NEAR(s.p_tip_m[1][2], 0.145, 1e-6);
  assert_true(s.in_contact[1] && !s.in_contact[0]);
  assert_true(s.sensor_ok[1] && !s.servos_ok[1] && s.servos_ok[2]);
  SG_ASSERT_NEAR(s.contact_step[1], 1.0, 1e-9);
  assert_int_equal(fx.catcher.wrenches.size(), 1);
  const fingertip_wrench_t& w = fx.catcher.wrenches[0];
  assert_int_equal(w.fingers_valid, 7);
  SG_ASSERT_NEAR(w.force_N[2][0], 1.0, 1e-6);
  SG_ASSERT_NEAR(w.force_N[1][1], -1.25, 1e-6);
  SG_ASSERT_NEAR(w.normal_force_N[1], 3.61, 1e-5);   // 361 x 0.01 N
  SG_ASSERT_NEAR(w.torque_Nm[0][1], -0.0034, 1e-7);  // -34 x 1e-4 N m
  assert_int_equal(fx.catcher.statuses.size(), 2);
  assert_int_equal(fx.catcher.statuses[1].mode, SG_MODE_RELEASE);
  assert_int_equal(fx.catcher.statuses[1].missed_transitions, 2);
  assert_true(fx.catcher.statuses[1].text.find("FORCE_LIMIT") != std::string::npos);
  assert_true(fx.catcher.statuses[1].text.find("FT_SILENT") != std::string::npos);
  assert_int_equal(fx.bridge->counters().missed_transitions, 2);
}

static void malformed_and_unknown_frames_are_counted_not_fatal(void** state) {
  (void)state;
  Fixture fx;
  CanFrame f{};
  sg_msg_status_t st{SG_MODE_IDLE, SG_MODE_IDLE, SG_REASON_PERIODIC, 0, 0, 0, 7};
  sg_pack_status(&st, &f);
  f.dlc = 7;  // STATUS must be 8
  fx.wire->to_bridge.push_back(f);
  sg_msg_tlm_joints_t tj{};
  sg_pack_tlm_joints(1, &tj, &f);
  f.dlc = 6;
  fx.wire->to_bridge.push_back(f);
  sg_pack_hand_hb(0, 0, 0, &f);
  f.dlc = 9;  // no classic CAN frame has 9 bytes
  fx.wire->to_bridge.push_back(f);
  f = CanFrame{};
  f.id = 0x7FF;
  f.dlc = 1;
  fx.wire->to_bridge.push_back(f);
  f.id = SG_ID_TLM_JOINTS + 3;  // no finger 3
  f.dlc = 8;
  fx.wire->to_bridge.push_back(f);
  f.id = 0x021;  // an F/T sensor's frame: valid traffic, not counted
  fx.wire->to_bridge.push_back(f);
  fx.step(0);
  fx.wire->malformed_receives = 2;  // the backend got two lines that are not frames
  // After the rubbish, a good STATUS is still published.
  sg_pack_status(&st, &f);
  fx.wire->to_bridge.push_back(f);
  fx.step(1000);
  assert_int_equal(fx.bridge->counters().can_malformed, 3 + 2);
  assert_int_equal(fx.bridge->counters().can_unknown_id, 2);
  assert_int_equal(fx.catcher.statuses.size(), 1);
  assert_true(fx.logged("malformed frame: ID 0x180 with DLC 7"));
  assert_true(fx.logged("unknown ID 0x7FF"));
  assert_true(fx.bridge->can_up());
}

static void malformed_messages_are_counted_not_forwarded(void** state) {
  (void)state;
  Fixture fx;
  const hand_command_t good = command(SG_MODE_APPROACH, 7);
  std::vector<uint8_t> b(static_cast<size_t>(good.getEncodedSize()));
  good.encode(b.data(), 0, static_cast<int>(b.size()));
  fx.lcm.publish(channels::kCommand, b.data(), static_cast<unsigned>(b.size() - 3));  // truncated
  const hand_state_t other{};
  fx.lcm.publish(channels::kCommand, &other);  // the wrong type on the channel
  hand_command_t bad_mode = good;
  bad_mode.mode = 9;
  fx.lcm.publish(channels::kCommand, &bad_mode);
  hand_command_t no_limit = good;
  no_limit.force_limit_N[1] = 0;  // an active finger without a force limit
  fx.lcm.publish(channels::kCommand, &no_limit);
  hand_setpoints_t sp = setpoints();
  sp.finger[0].n_H[2] = 2.0;  // not a unit vector
  fx.lcm.publish(channels::kSetpoints, &sp);
  hand_setpoints_t nan_sp = setpoints();
  nan_sp.finger[2].target = std::nan("");
  fx.lcm.publish(channels::kSetpoints, &nan_sp);
  fx.step(0);
  assert_int_equal(fx.bridge->counters().lcm_malformed, 6);
  assert_int_equal(fx.sent(SG_ID_COMMAND).size(), 0);
  assert_true(fx.logged("truncated"));
  assert_true(fx.logged("fingerprint"));
  assert_true(fx.logged("mode 9"));
  assert_true(fx.logged("norm 2.08"));
  // Still working: a good pair goes through.
  const hand_setpoints_t ok = setpoints();
  fx.lcm.publish(channels::kSetpoints, &ok);
  fx.lcm.publish(channels::kCommand, &good);
  fx.step(1000);
  assert_int_equal(fx.sent(SG_ID_COMMAND).size(), 1);
  assert_int_equal(fx.sent(SG_ID_SP_DIR + 0).size(), 1);
}

static void a_silent_hand_is_reported_once_and_its_return_too(void** state) {
  (void)state;
  Fixture fx;
  CanFrame hb{};
  sg_pack_hand_hb(0, SG_MODE_IDLE, 0, &hb);
  int64_t t = 0;
  for (; t <= 1000000; t += 10000) {  // heartbeat every 100 ms for 1 s
    if (t % 100000 == 0) fx.wire->to_bridge.push_back(hb);
    fx.step(t);
  }
  assert_true(fx.bridge->hand_alive());
  assert_false(fx.logged("hand silent"));
  for (; t <= 2000000; t += 10000) fx.step(t);  // then nothing for 1 s
  assert_false(fx.bridge->hand_alive());
  int reports = 0;
  for (const std::string& s : fx.log) reports += s.find("hand silent") != std::string::npos;
  assert_int_equal(reports, 1);
  bool published = false;
  for (const bridge_status_t& s : fx.catcher.bridge)
    published = published || (!s.hand_alive && s.last_error.find("hand silent") != std::string::npos && s.hand_silent_us > 350000);
  assert_true(published);
  fx.wire->to_bridge.push_back(hb);
  fx.step(t);
  assert_true(fx.bridge->hand_alive());
  assert_true(fx.logged("heartbeat back"));
  assert_true(fx.catcher.bridge.back().hand_alive);
}

static void a_bus_that_goes_down_is_reopened(void** state) {
  (void)state;
  Fixture fx;
  fx.step(0);
  assert_int_equal(fx.sent(SG_ID_HOST_HB).size(), 1);
  fx.wire->down = true;
  fx.step(100000);  // the heartbeat's send fails: down
  assert_false(fx.bridge->can_up());
  assert_true(fx.logged("went down"));
  fx.step(150000);
  fx.step(1100000);  // reopen attempt at +1 s: still down
  assert_false(fx.bridge->can_up());
  fx.wire->down = false;
  fx.step(2100000);  // next attempt succeeds
  assert_true(fx.bridge->can_up());
  assert_int_equal(fx.bridge->counters().can_reopens, 1);
  assert_true(fx.logged("up again"));
  const size_t hb_before = fx.sent(SG_ID_HOST_HB).size();
  fx.step(2200000);
  assert_true(fx.sent(SG_ID_HOST_HB).size() > hb_before);  // heartbeats flow again
  assert_int_equal(fx.reopens_asked, 2);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(forwards_command_and_setpoints_with_the_protocol_scales),
      cmocka_unit_test(refreshes_while_the_host_talks_and_heartbeats_always),
      cmocka_unit_test(publishes_state_wrench_and_status_from_the_hand),
      cmocka_unit_test(malformed_and_unknown_frames_are_counted_not_fatal),
      cmocka_unit_test(malformed_messages_are_counted_not_forwarded),
      cmocka_unit_test(a_silent_hand_is_reported_once_and_its_return_too),
      cmocka_unit_test(a_bus_that_goes_down_is_reopened),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

#pragma once
// Test doubles of the CAN side, shared by the bridge and runner suites:
//   FakeBus   an in-process CanBus whose two queues the test reads and fills, with injectable
//             failures (send/receive report kDown, receive reports kMalformed)
//   FakeHand  a scripted hand on the far end of a FakeBus: the firmware's modes and allowed
//             transitions (supervisor.h), STATUS per transition and at 50 Hz, HAND_HB at 10 Hz,
//             telemetry at 50 Hz, setpoints staged and committed by COMMAND; contact force
//             Fn = stiffness_N_per_m[f] x commanded penetration (first order, 20 ms) in GRASP/HOLD.
// Frames are packed and unpacked with the firmware's hand_protocol.h, like both real ends.
#include "sg_test.hpp"

#include <deque>

#include "softgrasp/can/can_bus.hpp"

struct FakeWire {
  std::deque<softgrasp::CanFrame> to_bridge;    // what the hand (or test) sends
  std::vector<softgrasp::CanFrame> from_bridge;  // everything the bridge sent, in order
  size_t read_pos = 0;                           // FakeHand's position in from_bridge
  int fail_sends = 0;                            // the next n sends report kDown
  int malformed_receives = 0;                    // the next n receives report kMalformed
  bool down = false;                             // every call reports kDown
};

class FakeBus : public softgrasp::CanBus {
 public:
  explicit FakeBus(std::shared_ptr<FakeWire> w) : w_(std::move(w)) {}
  softgrasp::CanStatus send(const softgrasp::CanFrame& f, int) override {
    if (w_->down) return softgrasp::CanStatus::kDown;
    if (w_->fail_sends > 0) {
      --w_->fail_sends;
      return softgrasp::CanStatus::kDown;
    }
    w_->from_bridge.push_back(f);
    return softgrasp::CanStatus::kOk;
  }
  softgrasp::CanStatus receive(softgrasp::CanFrame& f, int) override {
    if (w_->down) return softgrasp::CanStatus::kDown;
    if (w_->malformed_receives > 0) {
      --w_->malformed_receives;
      return softgrasp::CanStatus::kMalformed;
    }
    if (w_->to_bridge.empty()) return softgrasp::CanStatus::kTimeout;
    f = w_->to_bridge.front();
    w_->to_bridge.pop_front();
    return softgrasp::CanStatus::kOk;
  }
  int poll_fd() const override { return -1; }
  const std::string& url() const override { return url_; }

 private:
  std::shared_ptr<FakeWire> w_;
  std::string url_ = "fake:test";
};

struct FakeHand {
  std::shared_ptr<FakeWire> w;
  double stiffness_N_per_m[3] = {0, 0, 0};
  uint8_t ready = 7;
  uint16_t faults = 0;
  sg_mode_t mode = SG_MODE_IDLE;
  uint8_t counter = 0, hb = 0, mask = 0;
  bool silent = false;           // sends nothing
  int64_t mode_since_us = 0, last_status_us = -1000000, last_hb_us = -1000000, last_tlm_us = -1000000, last_us = 0;
  sg_msg_sp_point_t staged_pt[3]{}, sp_pt[3]{};
  sg_msg_sp_dir_t staged_dir[3]{}, sp_dir[3]{};
  bool have_pt[3]{}, have_dir[3]{}, sp_valid[3]{};
  double fn_N[3] = {0, 0, 0};
  int commands = 0;
  int64_t fault_at_us = -1;      // raise `fault_bits` at this time (then RELEASE, like the firmware)
  uint16_t fault_bits = SG_FAULT_FORCE_LIMIT;

  void emit(const softgrasp::CanFrame& f) {
    if (!silent) w->to_bridge.push_back(f);
  }
  void transition(sg_mode_t to, uint8_t reason, int64_t now) {
    sg_msg_status_t st{static_cast<uint8_t>(to), static_cast<uint8_t>(mode), reason, ++counter, faults, 0, ready};
    if (to != mode) mode_since_us = now;
    mode = to;
    softgrasp::CanFrame f{};
    sg_pack_status(&st, &f);
    emit(f);
    last_status_us = now;
  }
  void on_command(const sg_msg_command_t& c, int64_t now) {
    ++commands;
    if (c.flags & SG_CMD_FLAG_CLEAR_FAULTS) faults = static_cast<uint16_t>(faults & ~c.clear_mask);
    const uint8_t m = static_cast<uint8_t>(c.finger_mask & 7);
    bool ok = m != 0;
    for (int f = 0; f < 3; ++f)
      if (m & (1 << f)) {
        if (have_pt[f] && have_dir[f]) {
          sp_pt[f] = staged_pt[f];
          sp_dir[f] = staged_dir[f];
          sp_valid[f] = true;
          have_pt[f] = have_dir[f] = false;
        }
        ok = ok && sp_valid[f];
      }
    if (mode == SG_MODE_IDLE || mode == SG_MODE_RELEASE) mask = m;
    const sg_mode_t want = static_cast<sg_mode_t>(c.mode < SG_MODE_COUNT_ ? c.mode : 0);
    if (want == mode) return;
    bool allowed = want == SG_MODE_IDLE ||
                   (want == SG_MODE_APPROACH && (mode == SG_MODE_IDLE || mode == SG_MODE_RELEASE) && ok && (ready & m) == m) ||
                   (want == SG_MODE_GRASP && (mode == SG_MODE_APPROACH || mode == SG_MODE_HOLD)) ||
                   (want == SG_MODE_HOLD && mode == SG_MODE_GRASP) ||
                   (want == SG_MODE_RELEASE && (mode == SG_MODE_APPROACH || mode == SG_MODE_GRASP || mode == SG_MODE_HOLD));
    if (faults && want != SG_MODE_IDLE && want != SG_MODE_RELEASE) allowed = false;
    if (allowed) transition(want, SG_REASON_HOST_REQUEST, now);
    else transition(mode, faults ? SG_REASON_REJECT_FAULT : SG_REASON_REJECT_INVALID, now);
  }
  void step(int64_t now) {
    const double dt = static_cast<double>(now - last_us) / 1e6;
    last_us = now;
    for (; w->read_pos < w->from_bridge.size(); ++w->read_pos) {
      const softgrasp::CanFrame& f = w->from_bridge[w->read_pos];
      sg_msg_command_t c;
      sg_msg_sp_point_t pt;
      sg_msg_sp_dir_t dir;
      int fi;
      if (sg_unpack_command(&f, &c)) on_command(c, now);
      else if ((fi = sg_unpack_sp_point(&f, &pt)) >= 0) { staged_pt[fi] = pt; have_pt[fi] = true; }
      else if ((fi = sg_unpack_sp_dir(&f, &dir)) >= 0) { staged_dir[fi] = dir; have_dir[fi] = true; }
    }
    if (fault_at_us >= 0 && now >= fault_at_us && !(faults & fault_bits)) {
      faults = static_cast<uint16_t>(faults | fault_bits);
      if (mode == SG_MODE_APPROACH || mode == SG_MODE_GRASP || mode == SG_MODE_HOLD) transition(SG_MODE_RELEASE, SG_REASON_FAULT, now);
    }
    if (mode == SG_MODE_RELEASE && now - mode_since_us >= 500000) transition(SG_MODE_IDLE, SG_REASON_RELEASE_DONE, now);
    for (int f = 0; f < 3; ++f) {
      const bool pushing = (mode == SG_MODE_GRASP || mode == SG_MODE_HOLD) && (mask & (1 << f)) && sp_valid[f];
      // A penetration target pushes k x delta; a force target is reached as such.
      const double target = !pushing ? 0.0 : sp_pt[f].target_is_force ? static_cast<double>(sp_pt[f].target) : stiffness_N_per_m[f] * sp_pt[f].target;
      fn_N[f] += (target - fn_N[f]) * std::min(1.0, dt / 0.02);
    }
    softgrasp::CanFrame fr{};
    if (now - last_status_us >= 20000) {
      sg_msg_status_t st{static_cast<uint8_t>(mode), static_cast<uint8_t>(mode), SG_REASON_PERIODIC, counter, faults, 0, ready};
      sg_pack_status(&st, &fr);
      emit(fr);
      last_status_us = now;
    }
    if (now - last_hb_us >= 100000) {
      sg_pack_hand_hb(hb++, static_cast<uint8_t>(mode), faults, &fr);
      emit(fr);
      last_hb_us = now;
    }
    if (now - last_tlm_us >= 20000) {
      last_tlm_us = now;
      for (uint8_t f = 0; f < 3; ++f) {
        sg_msg_tlm_joints_t tj{};
        tj.q_rad[1] = 0.1f * static_cast<float>(f);
        tj.flags = static_cast<uint8_t>((fn_N[f] > 0.2 ? SG_TLM_FLAG_CONTACT : 0) | SG_TLM_FLAG_SENSOR_OK | SG_TLM_FLAG_SERVOS_OK);
        tj.contact_step = fn_N[f] > 0.2 ? 1.0f : 0.0f;
        sg_pack_tlm_joints(f, &tj, &fr);
        emit(fr);
        const float n[3] = {sp_dir[f].n_H[0], sp_dir[f].n_H[1], sp_dir[f].n_H[2]};
        const float fv[3] = {static_cast<float>(-fn_N[f]) * n[0], static_cast<float>(-fn_N[f]) * n[1], static_cast<float>(-fn_N[f]) * n[2]};
        sg_pack_tlm_force(f, fv, static_cast<float>(fn_N[f]), &fr);
        emit(fr);
        const float t[3] = {0.001f, 0.0f, -0.002f};
        sg_pack_tlm_torque(f, t, &fr);
        emit(fr);
      }
    }
  }
};

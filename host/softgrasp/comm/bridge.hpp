// The LCM <-> CAN bridge (softgrasp-bridge): host messages (hand_command_t, hand_setpoints_t)
// become the firmware's frames, the hand's frames become hand_state_t, fingertip_wrench_t and
// hand_status_t; every frame is packed and unpacked by the firmware's own hand_protocol.h
// (the one definition of the bus). A class with a step API so tests drive it with their own
// clock against a fake or simulated CAN bus:
//   - setpoints/commands are forwarded at once (SP_POINT + SP_DIR of the active fingers, then
//     COMMAND, which commits them atomically on the hand), and the newest are repeated at
//     SG_NOMINAL_SETPOINT_HZ while the host keeps sending commands (host_timeout_us); when the
//     host goes quiet the bridge stops, so the hand's own failsafe (no COMMAND for 100 ms:
//     HOLD, then RELEASE) is what protects the object, not a bridge that keeps a stale grasp
//   - GAINS on change and at SG_NOMINAL_GAINS_HZ, TLM_CFG on change; clear-faults and tare are
//     sent once per host command seq
//   - HOST_HB at SG_NOMINAL_HB_HZ whenever the bus is up (the bridge's own liveness)
//   - a silent hand (no HAND_HB for hand_silent_us) is reported once on bridge_status_t and
//     through the log callback, and again when it comes back
//   - malformed input is counted, reported and dropped, never fatal: CAN frames with a wrong
//     DLC or an unknown ID, LCM messages with a wrong fingerprint, truncated, or with values the
//     hand would refuse (non-finite, |n| far from 1, negative targets, unknown mode)
//   - a bus that goes down is reopened every reopen_period_us through the reopen function
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "softgrasp/bridge_status_t.hpp"
#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/fingertip_wrench_t.hpp"
#include "softgrasp/hand_command_t.hpp"
#include "softgrasp/hand_setpoints_t.hpp"
#include "softgrasp/hand_state_t.hpp"
#include "softgrasp/hand_status_t.hpp"
extern "C" {  // the firmware headers are plain C without C++ guards
#include "softgrasp_fw/hand.h"
}

namespace softgrasp::comm {

struct BridgeConfig {
  int64_t hand_silent_us = 350000;   // 3.5 heartbeat periods at SG_NOMINAL_HB_HZ
  int64_t host_timeout_us = 250000;  // stop repeating COMMAND this long after the last hand_command_t
  // COMMAND (with the setpoints) is repeated this often while the host is active: the hand's
  // nominal 100 Hz; a slower link (the QEMU target's USART-carried CAN) takes a longer period,
  // kept well inside the firmware's stale bound.
  int64_t refresh_us = 1000000 / SG_NOMINAL_SETPOINT_HZ;
  int64_t status_period_us = 1000000;  // bridge_status_t period
  int64_t reopen_period_us = 1000000;  // retry a bus that went down
  int send_timeout_ms = 2;           // per frame; a full bus drops the frame (counted)
  int max_frames_per_step = 2000;    // bound on the work of one step (a flooding peer cannot starve LCM)
};

struct BridgeCounters {
  int64_t can_rx = 0, can_tx = 0, can_tx_failures = 0;
  int64_t can_malformed = 0;   // a known ID with a wrong DLC, or receive() said malformed
  int64_t can_unknown_id = 0;  // neither a hand, host nor sensor ID
  int64_t lcm_malformed = 0;   // fingerprint, truncation, trailing bytes, or values refused
  int64_t lcm_publish_failures = 0;
  int64_t can_reopens = 0;
  int64_t missed_transitions = 0;  // STATUS counter gaps
  int64_t hand_state_published = 0, wrench_published = 0, hand_status_published = 0;
};

class Bridge {
 public:
  using ReopenFn = std::function<std::unique_ptr<CanBus>()>;
  using LogFn = std::function<void(const std::string&)>;

  /// lcm: the bridge subscribes to channels::kCommand and kSetpoints and publishes on it.
  /// bus may be null (down at start); reopen (may be empty) opens it again.
  Bridge(lcm::LCM& lcm, std::unique_ptr<CanBus> bus, ReopenFn reopen, BridgeConfig cfg = {}, LogFn log = {});
  ~Bridge();
  Bridge(const Bridge&) = delete;
  Bridge& operator=(const Bridge&) = delete;

  /// One round at time now_us (monotonic): handle waiting LCM messages (non-blocking), drain
  /// the CAN bus, then the periodic work (refresh, heartbeat, gains, silence, status).
  void step(int64_t now_us);
  /// The microseconds until step() has periodic work again (for poll()), at most 10 ms.
  int64_t next_deadline_us(int64_t now_us) const;
  /// Descriptors to poll: LCM's and the bus's (-1 when none).
  int lcm_fd();
  int can_fd() const;

  /// Entry points of the two subscriptions (public so tests feed raw bytes directly).
  void on_lcm(const std::string& channel, const void* data, size_t size);
  /// One received CAN frame.
  void on_frame(const CanFrame& f);

  const BridgeCounters& counters() const { return counters_; }
  bool hand_alive() const { return hand_alive_; }
  bool can_up() const { return bus_ != nullptr; }
  const std::string& last_error() const { return last_error_; }
  /// Publishes bridge_status_t now.
  void publish_status();

 private:
  void handle_lcm_raw(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_command(const hand_command_t& c);
  void on_setpoints(const hand_setpoints_t& s);
  void send(const CanFrame& f);
  void send_setpoints_and_command(bool first_of_seq);
  void send_gains();
  void bus_down(const std::string& why);
  void problem(const std::string& what);
  void flush_state();
  void flush_wrench();
  template <typename T>
  void publish(const char* channel, const T& msg, int64_t& counter);

  lcm::LCM& lcm_;
  std::unique_ptr<CanBus> bus_;
  ReopenFn reopen_;
  BridgeConfig cfg_;
  LogFn log_;
  sg_hand_config_t hand_cfg_{};  // the hand's kinematics for p_tip_m (firmware hand_config.c)
  int64_t now_ = 0, started_ = -1;

  // host side
  bool have_cmd_ = false, have_sp_ = false;
  hand_command_t cmd_{};
  hand_setpoints_t sp_{};
  int64_t last_cmd_us_ = -1;
  bool host_active_ = false;
  int32_t last_oneshot_seq_ = 0;
  bool oneshot_sent_ = false;
  int32_t last_tlm_cfg_[2] = {-1, -1};
  uint8_t can_seq_ = 0, hb_counter_ = 0;
  int64_t next_refresh_us_ = 0, next_hb_us_ = 0, next_gains_us_ = 0, next_status_us_ = 0, next_reopen_us_ = 0;
  bool gains_dirty_ = false;

  // hand side
  int64_t last_hand_hb_us_ = -1;
  bool hand_alive_ = false, silence_reported_ = false;
  int mode_ = SG_MODE_IDLE;
  uint32_t faults_ = 0;
  int last_counter_ = -1;
  hand_state_t state_{};
  fingertip_wrench_t wrench_{};
  uint8_t force_seen_ = 0, torque_seen_ = 0;

  BridgeCounters counters_;
  std::string last_error_;
  lcm::Subscription* subs_[2] = {nullptr, nullptr};
  std::string url_;
};

}  // namespace softgrasp::comm

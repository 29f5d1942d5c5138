#include "softgrasp/comm/bridge.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>

#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/hand_text.hpp"
#include "softgrasp/comm/lcm_util.hpp"
extern "C" {  // the firmware headers are plain C without C++ guards
#include "softgrasp_fw/kinematics.h"
}

namespace softgrasp::comm {
namespace {

constexpr int64_t kHbUs = 1000000 / SG_NOMINAL_HB_HZ;
constexpr int64_t kGainsUs = 1000000 / SG_NOMINAL_GAINS_HZ;
constexpr unsigned kAllFingers = (1u << SG_NUM_FINGERS) - 1u;

// Logs the 1st, 2nd, 4th, 8th ... occurrence of a repeated problem: a flood stays readable.
bool worth_logging(int64_t count) { return count > 0 && (count & (count - 1)) == 0; }

bool finite3(const double* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

std::string ms(int64_t us) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f ms", static_cast<double>(us) / 1000.0);
  return b;
}

// Host-to-hand IDs another host may put on the bus, and the F/T sensors' IDs
// (ft_sensor.h: (base << 4) | opcode, bases 1..3): valid traffic, not ours to handle.
bool is_foreign_valid(uint16_t id) {
  if (id >= 0x010 && id <= 0x03F) return true;
  if (id == SG_ID_COMMAND || id == SG_ID_HOST_HB || id == SG_ID_TLM_CFG) return true;
  for (uint16_t base : {SG_ID_SP_POINT, SG_ID_SP_DIR, SG_ID_GAINS})
    if (id >= base && id < base + SG_NUM_FINGERS) return true;
  return false;
}

std::string validate_command(const hand_command_t& c) {
  if (c.mode < 0 || c.mode >= static_cast<int>(SG_MODE_COUNT_)) return "mode " + std::to_string(c.mode) + " is not 0..4";
  if (static_cast<unsigned>(c.finger_mask) & ~kAllFingers) return "finger_mask " + std::to_string(c.finger_mask) + " names no finger 0..2";
  if (c.clear_mask < 0 || c.clear_mask > 0xFFFF) return "clear_mask out of 16 bits";
  if (c.hold_mode < 0 || c.hold_mode >= static_cast<int>(SG_HOLD_MODE_COUNT_))
    return "hold_mode " + std::to_string(c.hold_mode) + " is not 0 (force loop) or 1 (lock)";
  if (c.tlm_period_ms < -1 || c.tlm_period_ms > 65535 || c.status_period_ms < -1 || c.status_period_ms > 65535)
    return "telemetry periods must be -1 (unchanged) or 0..65535 ms";
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    const std::string at = " of finger " + std::to_string(f);
    if (!std::isfinite(c.force_limit_N[f]) || c.force_limit_N[f] < 0) return "force_limit_N" + at + " must be finite and >= 0";
    if ((static_cast<unsigned>(c.finger_mask) & (1u << f)) && !(c.force_limit_N[f] > 0))
      return "force_limit_N" + at + " must be > 0 for an active finger (the hand refuses 0)";
    for (double g : {c.kp_grasp_N_per_m[f], c.kd_grasp_Ns_per_m[f], c.kp_pos_N_per_m[f], c.kd_pos_Ns_per_m[f]})
      if (c.send_gains && (!std::isfinite(g) || g < 0)) return "gains" + at + " must be finite and >= 0";
  }
  return "";
}

std::string validate_setpoints(const hand_setpoints_t& s) {
  if (static_cast<unsigned>(s.finger_mask) & ~kAllFingers) return "finger_mask " + std::to_string(s.finger_mask) + " names no finger 0..2";
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    if (!(static_cast<unsigned>(s.finger_mask) & (1u << f))) continue;
    const finger_setpoint_t& p = s.finger[f];
    const std::string at = " of finger " + std::to_string(f);
    if (!finite3(p.p_HC_m) || !finite3(p.n_H)) return "non-finite point or direction" + at;
    const double n = std::sqrt(p.n_H[0] * p.n_H[0] + p.n_H[1] * p.n_H[1] + p.n_H[2] * p.n_H[2]);
    if (n < 0.9 || n > 1.1) return "n_H" + at + " has norm " + std::to_string(n) + " (must be a unit vector)";
    if (!std::isfinite(p.target) || p.target < 0) return "target" + at + " must be finite and >= 0";
  }
  return "";
}

}  // namespace

Bridge::Bridge(lcm::LCM& lcm, std::unique_ptr<CanBus> bus, ReopenFn reopen, BridgeConfig cfg, LogFn log)
    : lcm_(lcm), bus_(std::move(bus)), reopen_(std::move(reopen)), cfg_(cfg), log_(std::move(log)) {
  sg_hand_default_config(&hand_cfg_);
  if (bus_) url_ = bus_->url();
  subs_[0] = lcm_.subscribe(channels::kCommand, &Bridge::handle_lcm_raw, this);
  subs_[1] = lcm_.subscribe(channels::kSetpoints, &Bridge::handle_lcm_raw, this);
}

Bridge::~Bridge() {
  for (lcm::Subscription* s : subs_)
    if (s) lcm_.unsubscribe(s);
}

int Bridge::lcm_fd() { return lcm_.getFileno(); }
int Bridge::can_fd() const { return bus_ ? bus_->poll_fd() : -1; }

void Bridge::problem(const std::string& what) {
  last_error_ = what;
  if (log_) log_(what);
}

template <typename T>
void Bridge::publish(const char* channel, const T& msg, int64_t& counter) {
  if (lcm_.publish(channel, &msg) != 0) {
    if (worth_logging(++counters_.lcm_publish_failures))
      problem(std::string("LCM publish on ") + channel + " failed (" + std::to_string(counters_.lcm_publish_failures) +
              " so far); going on");
  } else {
    ++counter;
  }
}

void Bridge::handle_lcm_raw(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  on_lcm(channel, rbuf->data, rbuf->data_size);
}

void Bridge::on_lcm(const std::string& channel, const void* data, size_t size) {
  std::string why;
  if (channel == channels::kCommand) {
    hand_command_t c;
    const DecodeStatus st = decode_checked(data, size, c);
    if (st != DecodeStatus::kOk) why = to_string(st);
    else if ((why = validate_command(c)).empty()) on_command(c);
  } else if (channel == channels::kSetpoints) {
    hand_setpoints_t s;
    const DecodeStatus st = decode_checked(data, size, s);
    if (st != DecodeStatus::kOk) why = to_string(st);
    else if ((why = validate_setpoints(s)).empty()) on_setpoints(s);
  } else {
    return;
  }
  if (!why.empty()) {
    ++counters_.lcm_malformed;
    problem(channel + ": rejected a message of " + std::to_string(size) + " bytes: " + why + " (" +
            std::to_string(counters_.lcm_malformed) + " rejected so far)");
  }
}

void Bridge::on_command(const hand_command_t& c) {
  const bool first_of_seq = !have_cmd_ || c.seq != last_oneshot_seq_;
  if (c.send_gains) {
    bool differ = !have_cmd_ || !cmd_.send_gains;
    for (unsigned f = 0; f < SG_NUM_FINGERS && !differ; ++f)
      differ = c.kp_grasp_N_per_m[f] != cmd_.kp_grasp_N_per_m[f] || c.kd_grasp_Ns_per_m[f] != cmd_.kd_grasp_Ns_per_m[f] ||
               c.kp_pos_N_per_m[f] != cmd_.kp_pos_N_per_m[f] || c.kd_pos_Ns_per_m[f] != cmd_.kd_pos_Ns_per_m[f];
    gains_dirty_ = gains_dirty_ || differ;
  }
  if (have_cmd_ && c.mode != cmd_.mode && log_)
    log_(std::string("host requests ") + mode_name(c.mode) + " (was " + mode_name(cmd_.mode) + ")");
  cmd_ = c;
  have_cmd_ = true;
  last_cmd_us_ = now_;
  if (!host_active_ && log_) log_(std::string("host active: forwarding commands (") + mode_name(c.mode) + ")");
  host_active_ = true;
  // Telemetry configuration: -1 keeps the value last sent (the hand's nominal one at first).
  const int32_t want[2] = {c.tlm_period_ms >= 0 ? c.tlm_period_ms : last_tlm_cfg_[0],
                           c.status_period_ms >= 0 ? c.status_period_ms : last_tlm_cfg_[1]};
  if ((c.tlm_period_ms >= 0 || c.status_period_ms >= 0) && (want[0] != last_tlm_cfg_[0] || want[1] != last_tlm_cfg_[1])) {
    sg_msg_tlm_cfg_t tc{};
    tc.tlm_period_ms = static_cast<uint16_t>(want[0] >= 0 ? want[0] : 1000 / static_cast<int>(SG_NOMINAL_TLM_HZ));
    tc.status_period_ms = static_cast<uint16_t>(want[1] >= 0 ? want[1] : 1000 / static_cast<int>(SG_NOMINAL_STATUS_HZ));
    CanFrame f{};
    sg_pack_tlm_cfg(&tc, &f);
    send(f);
    last_tlm_cfg_[0] = tc.tlm_period_ms;
    last_tlm_cfg_[1] = tc.status_period_ms;
  }
  if (gains_dirty_) send_gains();
  send_setpoints_and_command(first_of_seq);
  last_oneshot_seq_ = c.seq;
  next_refresh_us_ = now_ + cfg_.refresh_us;
}

void Bridge::on_setpoints(const hand_setpoints_t& s) {
  sp_ = s;
  have_sp_ = true;  // goes out with the next COMMAND (within one refresh period)
}

void Bridge::send(const CanFrame& f) {
  if (!bus_) {
    ++counters_.can_tx_failures;
    return;
  }
  const CanStatus st = bus_->send(f, cfg_.send_timeout_ms);
  if (st == CanStatus::kOk) {
    ++counters_.can_tx;
    return;
  }
  ++counters_.can_tx_failures;
  if (st == CanStatus::kDown) {
    bus_down("send failed");
  } else if (worth_logging(counters_.can_tx_failures)) {
    char id[16];
    std::snprintf(id, sizeof id, "0x%03X", f.id);
    problem("CAN " + url_ + ": could not send frame " + id + " (" + to_string(st) + "; " +
            std::to_string(counters_.can_tx_failures) + " frames dropped so far)");
  }
}

void Bridge::send_setpoints_and_command(bool first_of_seq) {
  const unsigned mask = static_cast<unsigned>(cmd_.finger_mask) & kAllFingers;
  CanFrame fr{};
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    if (!(mask & (1u << f)) || !have_sp_ || !(static_cast<unsigned>(sp_.finger_mask) & (1u << f))) continue;
    const finger_setpoint_t& p = sp_.finger[f];
    sg_msg_sp_point_t pt{};
    for (int i = 0; i < 3; ++i) pt.p_HC_m[i] = static_cast<float>(p.p_HC_m[i]);
    pt.target_is_force = p.target_is_force;
    pt.target = static_cast<float>(p.target);
    sg_pack_sp_point(static_cast<uint8_t>(f), &pt, &fr);
    send(fr);
    sg_msg_sp_dir_t dir{};
    for (int i = 0; i < 3; ++i) dir.n_H[i] = static_cast<float>(p.n_H[i]);
    dir.force_limit_N = static_cast<float>(cmd_.force_limit_N[f]);
    sg_pack_sp_dir(static_cast<uint8_t>(f), &dir, &fr);
    send(fr);
  }
  sg_msg_command_t c{};
  c.mode = static_cast<uint8_t>(cmd_.mode);
  c.finger_mask = static_cast<uint8_t>(mask);
  c.seq = can_seq_++;
  c.hold_mode = static_cast<uint8_t>(cmd_.hold_mode);
  if (first_of_seq) {
    c.flags = static_cast<uint8_t>((cmd_.clear_faults ? SG_CMD_FLAG_CLEAR_FAULTS : 0u) | (cmd_.tare ? SG_CMD_FLAG_TARE : 0u));
    c.clear_mask = cmd_.clear_faults ? static_cast<uint16_t>(cmd_.clear_mask) : 0;
  }
  sg_pack_command(&c, &fr);
  send(fr);
}

void Bridge::send_gains() {
  CanFrame fr{};
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    sg_msg_gains_t g{};
    g.kp_grasp_N_per_m = static_cast<float>(cmd_.kp_grasp_N_per_m[f]);
    g.kd_grasp_Ns_per_m = static_cast<float>(cmd_.kd_grasp_Ns_per_m[f]);
    g.kp_pos_N_per_m = static_cast<float>(cmd_.kp_pos_N_per_m[f]);
    g.kd_pos_Ns_per_m = static_cast<float>(cmd_.kd_pos_Ns_per_m[f]);
    sg_pack_gains(static_cast<uint8_t>(f), &g, &fr);
    send(fr);
  }
  gains_dirty_ = false;
  next_gains_us_ = now_ + kGainsUs;
}

void Bridge::bus_down(const std::string& why) {
  problem("CAN bus " + url_ + " went down (" + why + "); reopening every " + ms(cfg_.reopen_period_us));
  bus_.reset();
  next_reopen_us_ = now_ + cfg_.reopen_period_us;
  publish_status();
}

void Bridge::on_frame(const CanFrame& f) {
  const uint16_t id = f.id;
  bool malformed = f.dlc > 8;
  if (!malformed && id == SG_ID_STATUS) {
    sg_msg_status_t st{};
    if (!sg_unpack_status(&f, &st)) {
      malformed = true;
    } else {
      hand_status_t m{};
      m.utime = utime_now();
      m.mode = static_cast<int8_t>(st.mode);
      m.prev_mode = static_cast<int8_t>(st.prev_mode);
      m.reason = st.reason;
      m.counter = st.counter;
      m.faults = st.faults;
      m.fault_fingers = static_cast<int8_t>(st.fault_fingers);
      m.ready = static_cast<int8_t>(st.ready);
      if (last_counter_ >= 0) {
        const int gap = (st.counter - last_counter_) & 0xFF;
        if (gap > 1) counters_.missed_transitions += gap - 1;
      }
      const bool news = st.reason != SG_REASON_PERIODIC || st.faults != faults_ || st.mode != mode_;
      last_counter_ = st.counter;
      m.missed_transitions = static_cast<int32_t>(counters_.missed_transitions);
      m.text = std::string(mode_name(st.mode)) + " (from " + mode_name(st.prev_mode) + ": " + reason_name(st.reason) +
               "), faults " + fault_names(st.faults);
      mode_ = st.mode;
      faults_ = st.faults;
      publish(channels::kHandStatus, m, counters_.hand_status_published);
      if (news && log_) log_("hand: " + m.text);
    }
  } else if (!malformed && id == SG_ID_HAND_HB) {
    sg_msg_hand_hb_t hb{};
    if (!sg_unpack_hand_hb(&f, &hb)) {
      malformed = true;
    } else {
      if (silence_reported_ && log_) log_("hand heartbeat back after " + ms(now_ - last_hand_hb_us_) + " of silence");
      const bool was_alive = hand_alive_;
      last_hand_hb_us_ = now_;
      hand_alive_ = true;
      silence_reported_ = false;
      mode_ = hb.mode;
      faults_ = hb.faults;
      if (!was_alive) publish_status();
    }
  } else if (!malformed && id >= SG_ID_TLM_JOINTS && id < SG_ID_TLM_JOINTS + SG_NUM_FINGERS) {
    sg_msg_tlm_joints_t tj{};
    const int fi = sg_unpack_tlm_joints(&f, &tj);
    if (fi < 0) {
      malformed = true;
    } else {
      if (state_.fingers_valid & (1 << fi)) flush_state();  // a new cycle before the last one closed
      for (int j = 0; j < 3; ++j) state_.q_rad[fi][j] = tj.q_rad[j];
      state_.in_contact[fi] = (tj.flags & SG_TLM_FLAG_CONTACT) != 0;
      state_.sensor_ok[fi] = (tj.flags & SG_TLM_FLAG_SENSOR_OK) != 0;
      state_.servos_ok[fi] = (tj.flags & SG_TLM_FLAG_SERVOS_OK) != 0;
      state_.locked[fi] = (tj.flags & SG_TLM_FLAG_LOCKED) != 0;
      state_.force_limited[fi] = (tj.flags & SG_TLM_FLAG_FORCE_LIMITED) != 0;
      state_.contact_step[fi] = tj.contact_step;
      state_.fingers_valid = static_cast<int8_t>(state_.fingers_valid | (1 << fi));
      if (fi == static_cast<int>(SG_NUM_FINGERS) - 1) flush_state();
    }
  } else if (!malformed && id >= SG_ID_TLM_FORCE && id < SG_ID_TLM_FORCE + SG_NUM_FINGERS) {
    float fv[3], fn = 0;
    const int fi = sg_unpack_tlm_force(&f, fv, &fn);
    if (fi < 0) {
      malformed = true;
    } else {
      if (force_seen_ & (1u << fi)) flush_wrench();
      for (int i = 0; i < 3; ++i) wrench_.force_N[fi][i] = fv[i];
      wrench_.normal_force_N[fi] = fn;
      force_seen_ = static_cast<uint8_t>(force_seen_ | (1u << fi));
    }
  } else if (!malformed && id >= SG_ID_TLM_TORQUE && id < SG_ID_TLM_TORQUE + SG_NUM_FINGERS) {
    float tv[3];
    const int fi = sg_unpack_tlm_torque(&f, tv);
    if (fi < 0) {
      malformed = true;
    } else {
      if (torque_seen_ & (1u << fi)) flush_wrench();
      for (int i = 0; i < 3; ++i) wrench_.torque_Nm[fi][i] = tv[i];
      torque_seen_ = static_cast<uint8_t>(torque_seen_ | (1u << fi));
      if (fi == static_cast<int>(SG_NUM_FINGERS) - 1) flush_wrench();
    }
  } else if (!malformed && !is_foreign_valid(id)) {
    if (worth_logging(++counters_.can_unknown_id)) {
      char b[96];
      std::snprintf(b, sizeof b, "CAN: ignored a frame with unknown ID 0x%03X, DLC %u (%lld so far)", id, f.dlc,
                    static_cast<long long>(counters_.can_unknown_id));
      problem(b);
    }
    return;
  }
  if (malformed && worth_logging(++counters_.can_malformed)) {
    char b[112];
    std::snprintf(b, sizeof b, "CAN: dropped a malformed frame: ID 0x%03X with DLC %u (%lld so far)", id, f.dlc,
                  static_cast<long long>(counters_.can_malformed));
    problem(b);
  }
}

void Bridge::flush_state() {
  if (state_.fingers_valid == 0) return;
  state_.utime = utime_now();
  state_.mode = static_cast<int8_t>(mode_);
  state_.faults = static_cast<int32_t>(faults_);
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    if (!(state_.fingers_valid & (1 << f))) continue;
    float q[3] = {static_cast<float>(state_.q_rad[f][0]), static_cast<float>(state_.q_rad[f][1]),
                  static_cast<float>(state_.q_rad[f][2])};
    sg_fk_out_t fk;
    if (sg_fk(&hand_cfg_.finger[f].chain, q, &fk) == 0)
      for (int i = 0; i < 3; ++i) state_.p_tip_m[f][i] = fk.p_HT_m[i];
  }
  publish(channels::kHandState, state_, counters_.hand_state_published);
  state_ = hand_state_t{};
}

void Bridge::flush_wrench() {
  const uint8_t both = static_cast<uint8_t>(force_seen_ & torque_seen_);
  if (force_seen_ | torque_seen_) {
    wrench_.utime = utime_now();
    wrench_.fingers_valid = static_cast<int8_t>(both);
    publish(channels::kWrench, wrench_, counters_.wrench_published);
  }
  wrench_ = fingertip_wrench_t{};
  force_seen_ = torque_seen_ = 0;
}

void Bridge::publish_status() {
  bridge_status_t s{};
  s.utime = utime_now();
  s.can_url = url_;
  s.can_state = bus_ ? "up" : "down";
  s.hand_alive = hand_alive_;
  s.hand_silent_us = last_hand_hb_us_ < 0 ? -1 : now_ - last_hand_hb_us_;
  s.host_active = host_active_;
  s.can_rx_frames = counters_.can_rx;
  s.can_tx_frames = counters_.can_tx;
  s.can_tx_failures = counters_.can_tx_failures;
  s.can_malformed = counters_.can_malformed;
  s.can_unknown_id = counters_.can_unknown_id;
  s.lcm_malformed = counters_.lcm_malformed;
  s.can_reopens = counters_.can_reopens;
  s.last_error = last_error_;
  int64_t ignored = 0;
  publish(channels::kBridgeStatus, s, ignored);
}

int64_t Bridge::next_deadline_us(int64_t now_us) const {
  int64_t d = cfg_.refresh_us;
  for (int64_t t : {next_hb_us_, host_active_ ? next_refresh_us_ : now_us + cfg_.refresh_us, next_status_us_})
    d = std::min(d, t - now_us);
  return d < 0 ? 0 : d;
}

void Bridge::step(int64_t now_us) {
  now_ = now_us;
  if (started_ < 0) {
    started_ = now_us;
    next_hb_us_ = next_status_us_ = now_us;
  }
  // LCM: every message waiting now (bounded), without blocking.
  for (int n = 0; n < cfg_.max_frames_per_step; ++n) {
    const int r = lcm_.handleTimeout(0);
    if (r == 0) break;
    if (r < 0) {
      if (worth_logging(++counters_.lcm_publish_failures)) problem("LCM: receiving failed; going on");
      break;
    }
  }
  // CAN: reopen a bus that went down, then drain it.
  if (!bus_ && reopen_ && now_us >= next_reopen_us_) {
    next_reopen_us_ = now_us + cfg_.reopen_period_us;
    try {
      bus_ = reopen_();
    } catch (const std::exception& e) {
      last_error_ = std::string("reopening the CAN bus failed: ") + e.what();
    }
    if (bus_) {
      ++counters_.can_reopens;
      url_ = bus_->url();
      if (log_) log_("CAN bus " + url_ + " is up again");
      publish_status();
    }
  }
  for (int n = 0; bus_ && n < cfg_.max_frames_per_step; ++n) {
    CanFrame f{};
    const CanStatus st = bus_->receive(f, 0);
    if (st == CanStatus::kTimeout) break;
    if (st == CanStatus::kDown) {
      bus_down("receive failed");
      break;
    }
    if (st == CanStatus::kMalformed) {
      if (worth_logging(++counters_.can_malformed))
        problem("CAN " + url_ + ": dropped something that is not a frame (" + std::to_string(counters_.can_malformed) +
                " malformed so far)");
      continue;
    }
    ++counters_.can_rx;
    on_frame(f);
  }
  // The host: repeat the newest command while it keeps coming.
  if (host_active_ && now_us - last_cmd_us_ > cfg_.host_timeout_us) {
    host_active_ = false;
    problem("host silent: no hand_command_t for " + ms(now_us - last_cmd_us_) +
            "; stopped refreshing COMMAND (the hand holds, then releases, on its own)");
    publish_status();
  }
  if (host_active_ && now_us >= next_refresh_us_) {
    if (gains_dirty_ || (cmd_.send_gains && now_us >= next_gains_us_)) send_gains();
    send_setpoints_and_command(false);
    next_refresh_us_ = std::max(next_refresh_us_ + cfg_.refresh_us, now_us - cfg_.refresh_us + 1);
  }
  if (bus_ && now_us >= next_hb_us_) {
    CanFrame f{};
    sg_pack_host_hb(hb_counter_++, &f);
    send(f);
    next_hb_us_ = std::max(next_hb_us_ + kHbUs, now_us - kHbUs + 1);
  }
  // The hand: silent?
  const int64_t silent_for = now_us - (last_hand_hb_us_ >= 0 ? last_hand_hb_us_ : started_);
  if (silent_for > cfg_.hand_silent_us) {
    hand_alive_ = false;
    if (!silence_reported_) {
      silence_reported_ = true;
      problem("hand silent: no HAND_HB on " + url_ + " for " + ms(silent_for) +
              (last_hand_hb_us_ < 0 ? " (never heard since the bridge started)" : ""));
      publish_status();
    }
  }
  if (now_us >= next_status_us_) {
    publish_status();
    next_status_us_ = std::max(next_status_us_ + cfg_.status_period_us, now_us);
  }
}

}  // namespace softgrasp::comm

#include "softgrasp/hil/chain.hpp"
#include "softgrasp/plant/timing_stats.hpp"

#include <poll.h>
#include <sched.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>
#include <lcm/lcm-cpp.hpp>

#include "softgrasp/can/can_log.hpp"
#include "softgrasp/can/sim_bus.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/hand_text.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/comm/plan_message.hpp"
#include "softgrasp/comm/plan_runner.hpp"
#include "softgrasp/hand_state_t.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/common/strfmt.hpp"
#include "softgrasp/fingertip_wrench_t.hpp"
#include "softgrasp/hand_state_t.hpp"
#include "softgrasp/hand_status_t.hpp"
#include "softgrasp/hil/firmware_target.hpp"
#include "softgrasp/hil/process.hpp"
#include "softgrasp/hil/report.hpp"
#include "softgrasp/hil/rig.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/io/plan_report.hpp"
#include "softgrasp/load_test_event_t.hpp"
#include "softgrasp/plant_command_t.hpp"
#include "softgrasp/plant_state_t.hpp"
extern "C" {
#include "softgrasp_fw/hand_protocol.h"
}

namespace softgrasp::hil {

// ---------------------------------------------------------------- plan and loads

Vector6d wrench_to_hand(const Vector6d& w, const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  Vector6d out;
  out.head<3>() = R * w.head<3>();
  out.tail<3>() = R * w.tail<3>();
  return out;
}

HilPlan load_hil_plan(const std::string& path, double z_m) {
  HilPlan h;
  h.path = path;
  h.doc = load_document(path);
  try {
    const grasp_plan_t msg = comm::plan_message_from_json(h.doc, path);
    h.placement = place_plan(msg, z_m);
    h.plan = plan_in_finger_order(msg, h.placement);
    const EvalSetup setup = read_eval_input(eval_input_of(h.doc));
    if (!setup.object) throw InputError("input.object", "the plant needs the object (shape, mass, material)");
    h.damage_pressure_Pa = setup.object->damage.max_pressure_Pa;
    h.fingertip_radius_m = std::isfinite(setup.fingertip.radius_m) ? setup.fingertip.radius_m : 0.0;
    // The plan's predicted peaks (every contact must have one) or its setpoints, in finger order.
    const nlohmann::json* cs = h.doc.contains("contacts") && h.doc["contacts"].is_array() ? &h.doc["contacts"] : nullptr;
    bool predicted = cs && static_cast<int>(cs->size()) == msg.num_contacts;
    for (int i = 0; predicted && i < msg.num_contacts; ++i) {
      const nlohmann::json& c = (*cs)[static_cast<size_t>(i)];
      if (!c.contains("peak_normal_force_N")) predicted = false;
      else if (!c["peak_normal_force_N"].is_number() || !(c["peak_normal_force_N"].get<double>() > 0))
        throw InputError("contacts[" + std::to_string(i) + "].peak_normal_force_N", "must be a number > 0 [N] (the plan's predicted peak)");
    }
    h.planned_peak_predicted = predicted;
    for (int i = 0; i < msg.num_contacts && i < 3; ++i) {
      const int f = h.placement.finger_of_contact[static_cast<size_t>(i)];
      h.planned_peak_N[f] = predicted ? (*cs)[static_cast<size_t>(i)]["peak_normal_force_N"].get<double>()
                                      : msg.contacts[static_cast<size_t>(i)].planned_normal_force_N;
    }
    const nlohmann::json* rows = h.doc.contains("loads") && h.doc["loads"].is_array() ? &h.doc["loads"] : nullptr;
    for (size_t i = 0; i < setup.model.loads.size(); ++i) {
      HilLoad l;
      l.label = setup.model.loads[i].label;
      l.w_O = setup.model.loads[i].w_B;
      l.w_H = wrench_to_hand(l.w_O, h.placement.R_HO);
      l.value = l.w_O.head<3>().norm();
      if (rows && i < rows->size() && (*rows)[i].contains("value") && (*rows)[i]["value"].is_number()) l.value = (*rows)[i]["value"].get<double>();
      h.loads.push_back(l);
    }
    if (h.loads.empty()) throw InputError("input.loads", "the plan has no loads to hold");
  } catch (const InputError& e) {
    throw InputError(e.field().empty() ? path : path + ": " + e.field(), e.field().empty() ? e.what() : std::string(e.what()).substr(e.field().size() + 2));
  }
  return h;
}

std::vector<HilLoad> select_loads(const std::vector<HilLoad>& loads, int n) {
  if (n <= 0 || n >= static_cast<int>(loads.size())) return loads;
  std::vector<size_t> idx(loads.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return loads[a].value > loads[b].value; });
  idx.resize(static_cast<size_t>(n));
  std::sort(idx.begin(), idx.end());
  std::vector<HilLoad> out;
  for (size_t i : idx) out.push_back(loads[i]);
  return out;
}

// ---------------------------------------------------------------- plant report, candump

namespace {

const nlohmann::json* find_key(const nlohmann::json& j, const std::vector<std::string>& words, int depth = 0) {
  if (!j.is_object() || depth > 4) return nullptr;
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool all = true;
    for (const std::string& w : words) all = all && it.key().find(w) != std::string::npos;
    if (all) return &it.value();
  }
  for (auto it = j.begin(); it != j.end(); ++it)
    if (const nlohmann::json* r = find_key(it.value(), words, depth + 1)) return r;
  return nullptr;
}

double num(const nlohmann::json* j, const std::vector<std::string>& keys, double dflt = NAN) {
  if (!j || !j->is_object()) return dflt;
  for (const std::string& k : keys)
    if (j->contains(k) && (*j)[k].is_number()) return (*j)[k].get<double>();
  return dflt;
}

}  // namespace

Timing timing_from_plant_report(const nlohmann::json& r) {
  Timing t;
  if (const nlohmann::json* l = find_key(r, {"latency"})) {
    t.latency_median_us = num(l, {"median", "median_us"});
    t.latency_p99_us = num(l, {"p99", "p99_us"});
    t.latency_samples = static_cast<long>(num(l, {"count", "samples"}, 0));
    t.have_latency = std::isfinite(t.latency_p99_us) && t.latency_samples > 0;
  }
  const nlohmann::json* p = find_key(r, {"loop"});
  if (p && p->is_object() && !p->contains("median") && p->contains("period_us")) p = &(*p)["period_us"];
  if (!p) p = find_key(r, {"period"});
  if (p && p->is_object() && p->contains("all")) p = &(*p)["all"];
  if (p) {
    t.loop_period_median_us = num(p, {"median", "median_us"});
    const double p1 = num(p, {"p1", "p1_us"}), p99 = num(p, {"p99", "p99_us"});
    t.loop_jitter_us = num(p, {"jitter_us", "jitter"}, p99 - p1);
    t.loop_max_us = num(p, {"max", "max_us"});
    t.have_loop = std::isfinite(t.loop_period_median_us) && std::isfinite(t.loop_jitter_us);
  }
  if (const nlohmann::json* b = find_key(r, {"bus_load"})) {
    t.bus_load_mean_pct = num(b, {"mean_percent", "mean_pct", "mean"});
    t.bus_load_max_pct = num(b, {"max_percent", "max_pct", "max"});
    t.have_bus = std::isfinite(t.bus_load_mean_pct) && std::isfinite(t.bus_load_max_pct);
  }
  return t;
}

// The hub's candump log, or nothing when it is missing or unreadable (the figures from it are
// then reported as not measured, -1).
std::vector<CanLogRecord> candump_records(const std::string& path) {
  try {
    return read_candump_log(path);
  } catch (const InputError&) {
    return {};
  }
}

void bus_load_from_candump(const std::string& path, double& mean_pct, double& max_pct) {
  mean_pct = max_pct = -1;
  const std::vector<CanLogRecord> recs = candump_records(path);
  // One definition of the figure: the plant's meter (plant/timing_stats.hpp), fed from the log.
  plant::BusLoadMeter meter;
  for (const CanLogRecord& r : recs) meter.on_frame(r.time_us, r.dlc);
  if (meter.windows_percent().empty()) return;
  mean_pct = meter.mean_percent();
  max_pct = meter.max_percent();
}

void stale_times_from_candump(const std::string& path, double& hold_after_ms, double& release_after_ms) {
  hold_after_ms = release_after_ms = -1;
  const std::vector<CanLogRecord> recs = candump_records(path);
  int64_t last_cmd = -1, hold_cmd = -1;
  for (const CanLogRecord& r : recs) {
    CanFrame f{};
    if (!log_record_to_frame(r, f)) continue;
    if (f.id == SG_ID_COMMAND) {
      if (hold_cmd < 0) last_cmd = r.time_us;
      continue;
    }
    sg_msg_status_t s;
    if (!sg_unpack_status(&f, &s)) continue;
    if (hold_cmd < 0 && s.mode == SG_MODE_HOLD && s.reason == SG_REASON_SETPOINT_STALE && last_cmd >= 0) {
      hold_cmd = last_cmd;
      hold_after_ms = static_cast<double>(r.time_us - last_cmd) / 1000.0;
    } else if (hold_cmd >= 0 && s.mode == SG_MODE_RELEASE && s.reason == SG_REASON_STALE_RELEASE) {
      release_after_ms = static_cast<double>(r.time_us - hold_cmd) / 1000.0;
      return;
    }
  }
}

// ---------------------------------------------------------------- the live observer

namespace {

struct Sample {
  double t_s = 0;
  int mode = -1;
  uint32_t faults = 0;
  double planned[3] = {0, 0, 0}, commanded[3] = {0, 0, 0}, meas[3] = {0, 0, 0}, truth[3] = {0, 0, 0};
  double disp[3] = {0, 0, 0}, rot = 0, load_N = 0;
  int contacts = 0;
};

// Everything heard on LCM during one scenario (the runner's subscriptions are its own).
class Monitor {
 public:
  Monitor(lcm::LCM& lcm, int64_t t0_us, int k) : lcm_(lcm), t0_(t0_us), k_(k) {
    subs_.push_back(lcm_.subscribe(channels::kHandStatus, &Monitor::on_raw, this));
    subs_.push_back(lcm_.subscribe(channels::kWrench, &Monitor::on_raw, this));
    subs_.push_back(lcm_.subscribe(channels::kPlantState, &Monitor::on_raw, this));
    subs_.push_back(lcm_.subscribe(channels::kHandState, &Monitor::on_raw, this));
  }
  ~Monitor() {
    for (lcm::Subscription* s : subs_) lcm_.unsubscribe(s);
  }
  double t() const { return static_cast<double>(now_us() - t0_) / 1e6; }

  void on_raw(const lcm::ReceiveBuffer* rb, const std::string& ch) {
    if (ch == channels::kHandStatus) {
      hand_status_t m;
      if (comm::decode_checked(rb->data, rb->data_size, m) != comm::DecodeStatus::kOk) return;
      ++status_count;
      ready = m.ready;
      mode = m.mode;
      faults = static_cast<uint32_t>(m.faults);
      // Start-up faults (sensors and servos initialising) are cleared by the run's connect
      // phase; what counts is what happens from the first APPROACH on.
      if (m.mode == SG_MODE_APPROACH) armed = true;
      if (armed) faults_seen |= faults;
      if (m.mode == SG_MODE_HOLD) reached_hold = true;
      StatusEvent e;
      e.t_s = t();
      e.mode = m.mode;
      e.prev_mode = m.prev_mode;
      e.reason = m.reason;
      e.counter = m.counter;
      e.faults = faults;
      e.fault_fingers = m.fault_fingers;
      record_status(transitions, e, m.reason == SG_REASON_PERIODIC);
      if (on_status) on_status(m);
    } else if (ch == channels::kWrench) {
      fingertip_wrench_t m;
      if (comm::decode_checked(rb->data, rb->data_size, m) != comm::DecodeStatus::kOk) return;
      for (int f = 0; f < k_; ++f)
        if (m.fingers_valid & (1 << f)) {
          meas[f] = m.normal_force_N[f];
          if (mode == SG_MODE_APPROACH || mode == SG_MODE_GRASP || mode == SG_MODE_HOLD) peak_meas[f] = std::max(peak_meas[f], meas[f]);
        }
    } else if (ch == channels::kHandState) {
      hand_state_t m;
      if (comm::decode_checked(rb->data, rb->data_size, m) != comm::DecodeStatus::kOk) return;
      uint8_t mask = 0;
      for (int f = 0; f < k_; ++f)
        if ((m.fingers_valid & (1 << f)) && m.force_limited[f]) mask = static_cast<uint8_t>(mask | (1u << f));
      if (armed && mask) limited.emplace_back(t(), mask);
    } else if (ch == channels::kPlantState) {
      plant_state_t m;
      if (comm::decode_checked(rb->data, rb->data_size, m) != comm::DecodeStatus::kOk) return;
      state = m;
      have_state = true;
      Sample s;
      s.t_s = t();
      s.mode = mode;
      s.faults = faults;
      s.contacts = 0;
      for (int f = 0; f < 3; ++f) {
        s.planned[f] = planned[f];
        s.commanded[f] = commanded[f];
        s.meas[f] = meas[f];
        s.truth[f] = m.normal_force_N[f];
        peak_true[f] = std::max(peak_true[f], m.normal_force_N[f]);
        if (marked) load_peak_true[f] = std::max(load_peak_true[f], std::max(m.peak_normal_force_N[f], m.normal_force_N[f]));
        peak_pressure[f] = std::max(peak_pressure[f], m.peak_pressure_Pa[f]);
        if (f < k_ && m.contact_active[f]) ++s.contacts;
        s.disp[f] = m.displacement_m[f];
      }
      s.rot = m.rotation_rad;
      s.load_N = std::sqrt(m.load[0] * m.load[0] + m.load[1] * m.load[1] + m.load[2] * m.load[2]);
      damage_pressure = m.damage_pressure_Pa;
      samples.push_back(s);
    }
  }
  double displacement() const {
    return have_state ? std::sqrt(state.displacement_m[0] * state.displacement_m[0] + state.displacement_m[1] * state.displacement_m[1] +
                                  state.displacement_m[2] * state.displacement_m[2])
                      : 0;
  }
  Eigen::Vector3d position() const {
    return have_state ? Eigen::Vector3d(state.object_p_H_m[0], state.object_p_H_m[1], state.object_p_H_m[2]) : Eigen::Vector3d::Zero();
  }
  Eigen::Quaterniond orientation() const {
    return have_state ? Eigen::Quaterniond(state.object_q_HO[0], state.object_q_HO[1], state.object_q_HO[2], state.object_q_HO[3]).normalized()
                      : Eigen::Quaterniond::Identity();
  }
  // Displacement and rotation angle of the object since (p0, q0).
  double moved_m(const Eigen::Vector3d& p0) const { return (position() - p0).norm(); }
  double turned_rad(const Eigen::Quaterniond& q0) const { return Eigen::AngleAxisd(q0.inverse() * orientation()).angle(); }
  bool all_contacts() const {
    if (!have_state) return false;
    for (int f = 0; f < k_; ++f)
      if (!state.contact_active[f]) return false;
    return true;
  }
  bool any_slipping() const {
    if (!have_state) return false;
    for (int f = 0; f < k_; ++f)
      if (state.contact_slipping[f]) return true;
    return false;
  }

  int mode = -1, ready = 0;
  bool armed = false;
  uint32_t faults = 0, faults_seen = 0;
  bool reached_hold = false;
  long status_count = 0;
  std::vector<StatusEvent> transitions;
  double meas[3] = {0, 0, 0}, peak_meas[3] = {0, 0, 0}, peak_true[3] = {0, 0, 0}, peak_pressure[3] = {0, 0, 0};
  std::vector<std::pair<double, uint8_t>> limited;  // (t, fingers) of hand_state_t cycles with the force-limit clamp acting
  bool marked = false;                    // the script sent "mark": the plant's peaks are since then
  double load_peak_true[3] = {0, 0, 0};   // the largest true force from the mark on
  double planned[3] = {0, 0, 0}, commanded[3] = {0, 0, 0};
  double damage_pressure = 0;
  plant_state_t state{};
  bool have_state = false;
  std::vector<Sample> samples;
  std::function<void(const hand_status_t&)> on_status;

 private:
  lcm::LCM& lcm_;
  int64_t t0_;
  int k_;
  std::vector<lcm::Subscription*> subs_;
};

void mkdirs(const std::string& d) {
  std::error_code ec;  // a failure shows when the first file in it cannot be written
  std::filesystem::create_directories(d, ec);
}

uint64_t stat_field(const std::string& stats, const std::string& key) {
  const size_t at = stats.find(key + "=");
  return at == std::string::npos ? 0 : std::strtoull(stats.c_str() + at + key.size() + 1, nullptr, 10);
}

// Scenario script state.
struct Script {
  std::vector<HilLoad> loads;
  size_t next = 0;             // next load step
  double step_t0 = -1;         // start of the current step [s] (-1: none running)
  Eigen::Vector3d step_p0 = Eigen::Vector3d::Zero();  // object pose at the step's start
  Eigen::Quaterniond step_q0 = Eigen::Quaterniond::Identity();
  bool step_cleared = false;
  double hold_t0 = -1;         // HOLD reported
  bool fixture_off = false, marked = false, means_done = false, ended = false;
  double mark_t = -1;          // when "mark" was sent [s]
  double mean_acc_meas[3] = {0, 0, 0}, mean_acc_true[3] = {0, 0, 0};
  int mean_n = 0;
  bool fault_done = false;
  bool paused = false;         // setpoints_stop: the runner is not stepped
  double resume_at = -1;
  bool bridge_down = false;
  double bridge_restart_at = -1, bridge_restarted_t = -1;
  bool push_done = false, push_cleared = false;
  double push_t0 = -1;
  bool drop_on = false;
  uint64_t hub_rx0 = 0, hub_drop0 = 0;
  int seq = 0;
};

}  // namespace

// ---------------------------------------------------------------- one scenario

ScenarioResult run_scenario(const ScenarioSpec& spec, const HilPlan& hp, const ChainConfig& cfg) {
  ScenarioResult res;
  res.spec = spec;
  res.dir = cfg.out_dir + "/" + spec.name;
  mkdirs(res.dir);
  const int64_t t_start = now_us();
  auto say = [&](const std::string& s) {
    if (cfg.print) cfg.print(s);
  };
  Observation& obs = res.obs;
  obs.k = hp.plan.num_contacts;
  for (int f = 0; f < obs.k; ++f) {
    obs.planned_fn_N[f] = hp.plan.contacts[static_cast<size_t>(f)].planned_normal_force_N;
    obs.limit_fn_N[f] = cfg.force_limit_ratio * std::min(hp.plan.contacts[static_cast<size_t>(f)].normal_force_limit_N, 65.0);
    obs.commanded_fn_N[f] = cfg.force_scale * obs.planned_fn_N[f];
    obs.planned_peak_fn_N[f] = hp.planned_peak_N[f];
  }
  obs.planned_peak_predicted = hp.planned_peak_predicted;
  grasp_plan_t run_plan = hp.plan;  // the plan with the commanded forces and force limits
  for (int f = 0; f < run_plan.num_contacts; ++f) {
    run_plan.contacts[static_cast<size_t>(f)].planned_normal_force_N = obs.commanded_fn_N[f];
    run_plan.contacts[static_cast<size_t>(f)].normal_force_limit_N = obs.limit_fn_N[f];
  }
  obs.damage_pressure_Pa = hp.damage_pressure_Pa;
  std::ofstream run_txt(res.dir + "/run.txt");
  bool interrupted = false;
  // A real-time rig: the hub, the firmware, the plant and the bridge wake on time even on a
  // busy machine. They inherit SCHED_FIFO from this process while it runs the chain (they
  // sleep between 1 ms ticks; the kernel's RT throttling bounds them anyway); plots and
  // everything after the chain run at normal priority. Not for QEMU (it computes all the time).
  const bool rt = cfg.realtime_priority > 0 && cfg.target == "posix";
  if (rt) {
    sched_param sp{};
    sp.sched_priority = cfg.realtime_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) say(spec.name + ": no real-time priority (" + std::strerror(errno) + "); running without");
  }
  Rig rig;
  const std::string lcm_log = res.dir + "/hil.lcmlog";
  {
    try {
      RigConfig rc;
      rc.bin_dir = cfg.bin_dir;
      rc.build_dir = cfg.build_dir;
      rc.target = cfg.target;
      rc.dir = res.dir;
      rc.lcm_url = cfg.lcm_url;
      rc.seed = cfg.seed;
      rig.start(rc, hp.path, hp.placement);
      FirmwareTarget* target = &rig.target();

      auto lcm = comm::open_lcm(cfg.lcm_url);
      const int64_t t0 = now_us();
      Monitor mon(*lcm, t0, obs.k);
      for (int f = 0; f < 3; ++f) {
        mon.planned[f] = obs.planned_fn_N[f];
        mon.commanded[f] = obs.commanded_fn_N[f];
      }
      auto pump = [&](int ms) { comm::pump_lcm(*lcm, ms, 2); };
      pump(400);  // the bridge and the logger subscribed; the plant's state flows
      if (!mon.have_state) say(spec.name + ": no plant_state_t yet after 0.4 s (continuing)");
      // The hand initialises its sensors and servos (calibration, tare, servo set-up) before it
      // reports them ready; the run clears the start-up faults once, so it starts after that.
      const int want_ready = (1 << obs.k) - 1;
      for (int i = 0; i < 100 && (mon.ready & want_ready) != want_ready && !interrupt_requested(); ++i) pump(50);
      if ((mon.ready & want_ready) != want_ready) say(spec.name + ": the hand reports ready bits " + std::to_string(mon.ready) + " after 5 s (running anyway)");
      pump(100);

      Script sc;
      sc.loads = select_loads(hp.loads, spec.kind == ScenarioKind::kNominal ? cfg.loads_nominal : cfg.loads_fault);
      const double step_s = cfg.ramp_s + cfg.load_hold_s + 0.1 + 0.15;  // ramp, hold, clear ramp, settle
      const double lead_s = 0.9;                                        // fixture off 0.3, mark 0.6, means until 0.9
      double hold_s = lead_s + step_s * static_cast<double>(sc.loads.size()) + 0.3;
      if (spec.kind == ScenarioKind::kPushBeyond) hold_s += kPushRampS + kPushS + 0.8;
      if (spec.kind == ScenarioKind::kBridgeKilled || spec.kind == ScenarioKind::kFtSilent || spec.kind == ScenarioKind::kServoOverload) hold_s += 2.0;
      if (spec.kind == ScenarioKind::kCanDrop) hold_s += 0.5;

      auto event = [&](const std::string& kind, int step, const Vector6d& w_O, const std::string& note) {
        load_test_event_t e{};
        e.utime = comm::utime_now();
        e.test_id = "hil/" + spec.name;
        e.step = step;
        e.kind = kind;
        for (int i = 0; i < 6; ++i) e.wrench[i] = w_O[i];
        for (int i = 0; i < 3; ++i) e.displacement_m[i] = mon.have_state ? mon.state.displacement_m[i] : 0;
        e.rotation_rad = mon.have_state ? mon.state.rotation_rad : 0;
        e.held = mon.all_contacts();
        e.note = note;
        lcm->publish(channels::kLoadTest, &e);
        ++obs.events_published;
      };
      auto command = [&](const std::string& kind, int target_id, double value, const Vector6d& w_H, double ramp_s, double dur_s,
                         const std::string& note) {
        plant_command_t c{};
        c.utime = comm::utime_now();
        c.seq = ++sc.seq;
        c.kind = kind;
        c.target = target_id;
        c.value = value;
        for (int i = 0; i < 6; ++i) c.wrench[i] = w_H[i];
        c.ramp_s = ramp_s;
        c.duration_s = dur_s;
        c.note = note;
        lcm->publish(channels::kPlantCommand, &c);
      };
      const Vector6d zero = Vector6d::Zero();
      event("start", 0, zero, spec.name + ": " + spec.fault);
      command("fixture", 0, 1, zero, 0, 0, "set-up support");

      comm::RunOptions ro;
      ro.object_position_m = hp.placement.p_HO_m;
      ro.object_rotation = hp.placement.R_HO;
      ro.hold_s = hold_s;
      ro.approach_s = cfg.approach_s;
      ro.force_target = cfg.force_target;
      // push_beyond holds with the lock whatever the run's mode: see kPushHoldMode (scenario.hpp).
      ro.hold_mode = spec.kind == ScenarioKind::kPushBeyond ? kPushHoldMode : cfg.hold_mode;
      ro.fingertip_radius_m = hp.fingertip_radius_m;
      if (cfg.gains.size() == 4) {
        ro.send_gains = true;
        ro.kp_grasp_N_per_m = cfg.gains[0];
        ro.kd_grasp_Ns_per_m = cfg.gains[1];
        ro.kp_pos_N_per_m = cfg.gains[2];
        ro.kd_pos_Ns_per_m = cfg.gains[3];
      }
      ro.tare = false;
      ro.publish_hz = std::min(ro.publish_hz, 1.0 / target->setpoint_period_s());
      if (spec.kind == ScenarioKind::kSetpointsStop) ro.hand_timeout_s = 6.0;  // the host itself goes quiet for ~2.5 s
      comm::PlanRunner runner(*lcm, run_plan, ro, [&](const std::string& s) { run_txt << s << "\n"; });
      const int64_t deadline = t0 + static_cast<int64_t>(cfg.scenario_timeout_s * 1e6);
      bool aborted = false;
      int64_t interrupt_at = 0;
      double done_at = -1;
      int bridge_gen = 1;
      while (true) {
        const int64_t now = now_us();
        const double t = static_cast<double>(now - t0) / 1e6;
        if (interrupt_requested() && !interrupted) {
          interrupted = true;
          interrupt_at = now;
          if (!aborted) runner.abort("interrupted by signal " + std::to_string(interrupt_signal()));
          aborted = true;
        }
        if (now > deadline && !aborted) {
          aborted = true;
          runner.abort(strfmt("scenario timeout after %.0f s", cfg.scenario_timeout_s));
        }
        // After an abort the runner releases the hand (bounded by its own timeouts); these
        // bounds hold even if it did not.
        if (now > deadline + 5000000 || (interrupted && now > interrupt_at + 4000000)) break;
        if (sc.paused) {
          for (int n = 0; n < 1000 && lcm->handleTimeout(0) > 0; ++n) {
          }
          if ((mon.mode == SG_MODE_IDLE && t > sc.resume_at - 1.0) || t > sc.resume_at) sc.paused = false;
        } else if (runner.step(now)) {
          if (done_at < 0) done_at = t;
          // a little more of the hand's statuses, then finish
          if (t > done_at + 0.4) break;
        }

        // ---- the script
        const bool in_hold = runner.phase() == comm::RunPhase::kHold && mon.mode == SG_MODE_HOLD;
        if (sc.hold_t0 < 0 && in_hold) {
          sc.hold_t0 = t;
          say(spec.name + strfmt(": HOLD at %.2f s", t));
        }
        if (spec.kind == ScenarioKind::kSetpointsStop && !sc.fault_done && runner.phase() == comm::RunPhase::kGrasp && mon.mode == SG_MODE_GRASP &&
            mon.all_contacts()) {
          sc.fault_done = true;
          sc.paused = true;
          sc.resume_at = t + 2.6;
          obs.fault_t_s = t;
          event("load", 1, zero, "setpoints stop: the host goes quiet in GRASP");
          say(spec.name + strfmt(": host quiet from %.2f s", t));
        }
        if (sc.hold_t0 >= 0 && !sc.ended) {
          const double h = t - sc.hold_t0;
          const bool hand_holding = mon.mode == SG_MODE_HOLD;
          if (!sc.fixture_off && h >= 0.3) {
            sc.fixture_off = true;
            command("fixture", 0, 0, zero, 0, 0, "the grasp alone holds the object");
            if (spec.kind == ScenarioKind::kCanDrop) {
              const std::string st = sim_hub_control(rig.bus_path(), "stats");
              sc.hub_rx0 = stat_field(st, "received");
              sc.hub_drop0 = stat_field(st, "dropped");
              sim_hub_control(rig.bus_path(), "set drop=" + strfmt("%g", kCanDropP));
              sc.drop_on = true;
              obs.fault_t_s = t;
              say(spec.name + strfmt(": hub drops %.0f %% from now", 100 * kCanDropP));
            }
          }
          if (!sc.marked && h >= 0.6) {
            sc.marked = true;
            command("mark", 0, 0, zero, 0, 0, "reference pose");
            sc.mark_t = t;
          }
          // plant states sent before the mark reached the plant still carry the earlier peaks
          if (sc.marked && !mon.marked && t >= sc.mark_t + 0.03) mon.marked = true;
          if (sc.marked && !sc.means_done && h >= 0.65) {
            for (int f = 0; f < obs.k; ++f) {
              sc.mean_acc_meas[f] += mon.meas[f];
              sc.mean_acc_true[f] += mon.have_state ? mon.state.normal_force_N[f] : 0;
            }
            ++sc.mean_n;
            if (h >= lead_s) sc.means_done = true;
          }
          if (sc.marked) {
            obs.max_displacement_m = std::max(obs.max_displacement_m, mon.displacement());
            if (mon.have_state) obs.max_rotation_rad = std::max(obs.max_rotation_rad, mon.state.rotation_rad);
          }
          // load steps
          if (sc.means_done && sc.step_t0 < 0 && sc.next < sc.loads.size() && hand_holding) {
            const HilLoad& l = sc.loads[sc.next];
            sc.step_t0 = t;
            sc.step_p0 = mon.position();  // each load is judged from where the object was when it began
            sc.step_q0 = mon.orientation();
            sc.step_cleared = false;
            command("load", 0, 0, l.w_H, cfg.ramp_s, 0, l.label);
            event("load", static_cast<int>(sc.next) + 1, l.w_O, l.label);
          }
          if (sc.step_t0 >= 0) {
            const HilLoad& l = sc.loads[sc.next];
            if (!sc.step_cleared && (t - sc.step_t0 >= cfg.ramp_s + cfg.load_hold_s || !hand_holding)) {
              LoadStep st;
              st.step = static_cast<int>(sc.next) + 1;
              st.label = l.label;
              st.w_O = l.w_O;
              st.w_H = l.w_H;
              st.displacement_m = mon.moved_m(sc.step_p0);
              st.rotation_rad = mon.turned_rad(sc.step_q0);
              bool act[3] = {false, false, false};
              for (int f = 0; f < 3; ++f) {
                act[f] = mon.have_state && mon.state.contact_active[f];
                st.fn_true_N[f] = mon.have_state ? mon.state.normal_force_N[f] : 0;
                st.fn_meas_N[f] = mon.meas[f];
              }
              st.held = load_held(st.displacement_m, st.rotation_rad, act, obs.k, cfg.judge);
              st.slipped = !st.held && mon.any_slipping();
              int n_act = 0;
              for (int f = 0; f < obs.k; ++f) n_act += act[f] ? 1 : 0;
              st.dropped = n_act < 2 || st.displacement_m > 0.01;
              event(st.held ? "held" : st.dropped ? "drop" : "slip", st.step, l.w_O,
                    l.label + strfmt(": displacement %.2f mm", st.displacement_m * 1e3) + strfmt(", rotation %.3f rad", st.rotation_rad));
              obs.loads.push_back(st);
              command("clear_load", 0, 0, zero, 0.1, 0, l.label);
              sc.step_cleared = true;
            }
            if (sc.step_cleared && t - sc.step_t0 >= step_s) {
              sc.step_t0 = -1;
              ++sc.next;
            }
          }
          // faults during the hold, after the first load step
          const bool after_first = sc.next >= 1 || sc.loads.empty();
          if (!sc.fault_done && after_first && sc.step_t0 < 0 && hand_holding) {
            if (spec.kind == ScenarioKind::kFtSilent) {
              sc.fault_done = true;
              obs.fault_t_s = t;
              command("ft_silent", kFtSilentFinger, 1, zero, 0, 0, "sensor unplugged");
              event("load", static_cast<int>(sc.next) + 1, zero, "fault: F/T sensor of finger 1 silent");
            } else if (spec.kind == ScenarioKind::kServoOverload) {
              sc.fault_done = true;
              obs.fault_t_s = t;
              command("servo_overload", kOverloadServoId, 1, zero, 0, 0, "servo overload");
              event("load", static_cast<int>(sc.next) + 1, zero, "fault: servo ID 5 overload");
            } else if (spec.kind == ScenarioKind::kBridgeKilled) {
              sc.fault_done = true;
              obs.fault_t_s = t;
              event("load", static_cast<int>(sc.next) + 1, zero, "fault: softgrasp-bridge killed");
              pump(5);  // the event reaches the logger before the bridge goes
              rig.kill_bridge();
              sc.bridge_down = true;
              sc.bridge_restart_at = t + kBridgeDownS;
              obs.contacts_kept_while_down = true;
              say(spec.name + strfmt(": bridge killed at %.2f s", t));
            }
          }
          if (spec.kind == ScenarioKind::kPushBeyond && !sc.push_done && sc.next >= sc.loads.size() && sc.step_t0 < 0 && hand_holding) {
            sc.push_done = true;
            sc.push_t0 = t;
            sc.step_p0 = mon.position();
            sc.step_q0 = mon.orientation();
            obs.fault_t_s = t;
            const plan_contact_t& c0 = hp.plan.contacts[static_cast<size_t>(kPushFinger)];
            const Eigen::Vector3d n0 = hp.placement.R_HO * Eigen::Vector3d(c0.push_dir[0], c0.push_dir[1], c0.push_dir[2]);
            obs.push_N = kPushLimitRatio * obs.limit_fn_N[kPushFinger];
            obs.push_fn_before_N = mon.meas[kPushFinger];
            Vector6d w = Vector6d::Zero();
            w.head<3>() = -obs.push_N * n0;  // presses the object into finger 0
            // Ramped (a step into a stiff contact would double the force by its own dynamics:
            // that tests the plant's impact, not the hand's force limiting), then held.
            command("load", 0, 0, w, kPushRampS, 0, "push beyond the load set");
            Vector6d w_O = Vector6d::Zero();
            w_O.head<3>() = hp.placement.R_HO.inverse() * Eigen::Vector3d(w.head<3>());
            event("load", static_cast<int>(sc.loads.size()) + 1, w_O, strfmt("push %.2f N into finger 0", obs.push_N));
          }
          if (sc.push_t0 >= 0 && !sc.push_cleared && (t - sc.push_t0 >= kPushRampS + kPushS || !hand_holding)) {
            sc.push_cleared = true;
            command("clear_load", 0, 0, zero, 0.1, 0, "push over");
          }
          if (sc.push_t0 >= 0 && t - sc.push_t0 >= kPushRampS + kPushS + 0.5) {
            LoadStep st;
            st.step = static_cast<int>(sc.loads.size()) + 1;
            st.label = "push";
            st.displacement_m = mon.moved_m(sc.step_p0);
            st.rotation_rad = mon.turned_rad(sc.step_q0);
            bool act[3] = {false, false, false};
            int n_act = 0;
            for (int f = 0; f < 3; ++f) {
              act[f] = mon.have_state && mon.state.contact_active[f];
              n_act += f < obs.k && act[f] ? 1 : 0;
              st.fn_true_N[f] = mon.have_state ? mon.state.normal_force_N[f] : 0;
              st.fn_meas_N[f] = mon.meas[f];
            }
            st.held = load_held(st.displacement_m, st.rotation_rad, act, obs.k, cfg.judge);
            st.dropped = n_act < 2 || st.displacement_m > 0.01;
            event(st.held ? "held" : st.dropped ? "drop" : "slip", st.step, zero, strfmt("after the push: displacement %.2f mm", st.displacement_m * 1e3));
            obs.loads.push_back(st);
            sc.push_t0 = -1;
          }
          if (sc.bridge_down) {
            if (!mon.all_contacts()) obs.contacts_kept_while_down = false;
            if (t >= sc.bridge_restart_at) {
              ++bridge_gen;
              rig.restart_bridge("bridge" + std::to_string(bridge_gen));
              sc.bridge_down = false;
              sc.bridge_restarted_t = t;
              const long before = mon.status_count;
              mon.on_status = [&obs, &mon, before](const hand_status_t& m) {
                if (!obs.have_after_restart && mon.status_count > before) {
                  obs.have_after_restart = true;
                  obs.mode_after_restart = m.mode;
                  obs.faults_after_restart = static_cast<uint32_t>(m.faults);
                }
              };
              say(spec.name + strfmt(": bridge restarted at %.2f s", t));
            }
          }
          const bool steps_over = sc.next >= sc.loads.size() && sc.step_t0 < 0 && (spec.kind != ScenarioKind::kPushBeyond || (sc.push_done && sc.push_t0 < 0));
          if ((steps_over && spec.kind != ScenarioKind::kFtSilent && spec.kind != ScenarioKind::kServoOverload && spec.kind != ScenarioKind::kBridgeKilled) ||
              (!hand_holding && sc.fixture_off && !sc.bridge_down)) {
            if (sc.drop_on) {
              const std::string st = sim_hub_control(rig.bus_path(), "stats");
              obs.hub_received = stat_field(st, "received") - sc.hub_rx0;
              obs.hub_dropped = stat_field(st, "dropped") - sc.hub_drop0;
              sim_hub_control(rig.bus_path(), "set drop=0");
              sc.drop_on = false;
            }
            if (steps_over || !hand_holding) {
              sc.ended = true;
              event("end", static_cast<int>(sc.next), zero, "load sequence over" + std::string(hand_holding ? "" : std::string(" (the hand left HOLD: ") + comm::mode_name(mon.mode) + ")"));
              command("clear_load", 0, 0, zero, 0.1, 0, "end");
            }
          }
        }
        pollfd pf{lcm->getFileno(), POLLIN, 0};
        poll(&pf, 1, 1);
      }
      if (!sc.ended) {
        event("end", static_cast<int>(sc.next), zero, "run over before the load sequence ended");
        sc.ended = true;
      }
      if (sc.drop_on) {
        const std::string st = sim_hub_control(rig.bus_path(), "stats");
        obs.hub_received = stat_field(st, "received") - sc.hub_rx0;
        obs.hub_dropped = stat_field(st, "dropped") - sc.hub_drop0;
        sim_hub_control(rig.bus_path(), "set drop=0");
      }
      pump(300);
      obs.run_exit = runner.finished() ? runner.exit_code() : 1;
      obs.run_message = runner.message();
      obs.transitions = mon.transitions;
      obs.faults_seen = mon.faults_seen;
      obs.reached_hold = mon.reached_hold;
      obs.final_mode = mon.mode;
      for (int f = 0; f < 3; ++f) {
        obs.peak_fn_meas_N[f] = mon.peak_meas[f];
        for (const auto& [t_s, mask] : mon.limited)
          if ((mask & (1u << f)) && obs.fault_t_s >= 0 && t_s >= obs.fault_t_s) obs.force_limited_fingers |= 1u << f;
        obs.peak_fn_true_N[f] = mon.peak_true[f];
        obs.load_peak_fn_true_N[f] = mon.load_peak_true[f];
        obs.peak_pressure_Pa[f] = mon.peak_pressure[f];
        if (sc.mean_n > 0) {
          obs.hold_fn_meas_N[f] = sc.mean_acc_meas[f] / sc.mean_n;
          obs.hold_fn_true_N[f] = sc.mean_acc_true[f] / sc.mean_n;
        }
      }
      obs.have_hold_means = sc.mean_n > 0;
      obs.have_plant = mon.have_state;
      if (mon.damage_pressure > 0) obs.damage_pressure_Pa = mon.damage_pressure;
      write_timeseries_csv(res.dir + "/timeseries.csv", mon.samples.size(), [&](size_t i) {
        const Sample& s = mon.samples[i];
        TimeseriesRow r;
        r.t_s = s.t_s;
        r.mode = s.mode;
        r.faults = s.faults;
        for (int f = 0; f < 3; ++f) {
          r.planned_N[f] = s.planned[f];
          r.commanded_N[f] = s.commanded[f];
          r.measured_N[f] = s.meas[f];
          r.true_N[f] = s.truth[f];
          r.disp_m[f] = s.disp[f];
        }
        r.rotation_rad = s.rot;
        r.load_N = s.load_N;
        r.contacts = s.contacts;
        return r;
      });
      res.files.push_back(res.dir + "/timeseries.csv");

      usleep(300000);  // lcm-logger flushes every 100 ms
    } catch (const std::exception& e) {
      res.error = e.what();
      say(spec.name + ": " + res.error);
    }
    rig.stop();
  }
  if (rt) {
    sched_param sp{};
    sched_setscheduler(0, SCHED_OTHER, &sp);
  }

  // ---- after the run: the plant's report, the hub's log, the LCM log
  try {
    const std::string pj = slurp_file(res.dir + "/plant.json");
    if (!pj.empty()) res.plant_report = nlohmann::json::parse(pj);
  } catch (const std::exception& e) {
    if (res.error.empty()) res.error = std::string("plant report: ") + e.what();
  }
  if (!res.plant_report.is_null()) {
    obs.timing = timing_from_plant_report(res.plant_report);
    // whole-run peaks of the plant (the live samples restart at every mark)
    const nlohmann::json& cs = res.plant_report.contains("contacts") ? res.plant_report["contacts"] : nlohmann::json();
    for (int f = 0; f < 3 && cs.is_array() && f < static_cast<int>(cs.size()); ++f) {
      const nlohmann::json& c = cs[static_cast<size_t>(f)];
      if (c.contains("peak_pressure_Pa") && c["peak_pressure_Pa"].is_number())
        obs.peak_pressure_Pa[f] = std::max(obs.peak_pressure_Pa[f], c["peak_pressure_Pa"].get<double>());
      if (c.contains("peak_normal_force_N") && c["peak_normal_force_N"].is_number())
        obs.peak_fn_true_N[f] = std::max(obs.peak_fn_true_N[f], c["peak_normal_force_N"].get<double>());
    }
  }
  bus_load_from_candump(res.dir + "/can.log", obs.bus_load_hub_mean_pct, obs.bus_load_hub_max_pct);
  if (spec.kind == ScenarioKind::kSetpointsStop) stale_times_from_candump(res.dir + "/can.log", obs.stale_hold_after_ms, obs.stale_release_after_ms);
  read_lcm_log_counts(lcm_log, obs);
  res.files.push_back(lcm_log);
  res.files.push_back(res.dir + "/can.log");
  JudgeOptions jo = cfg.judge;
  if (rig.has_target() && !rig.target().timing_is_real()) jo.timing_asserts = jo.control_asserts = false;
  if (rig.has_target()) {
    jo.ft_silent_s = rig.target().ft_silent_s();
    jo.servo_reply_timeout_s = rig.target().servo_reply_timeout_s();
  }
  res.verdict = judge(spec, obs, jo);
  if (!res.error.empty()) {
    res.verdict.passed = false;
    res.verdict.checks.insert(res.verdict.checks.begin(), Check{"the chain ran", false, res.error});
    res.verdict.outcome = "chain error: " + res.error;
  }
  if (cfg.plots && res.error.empty()) {
    try {
      for (const std::string& f : write_scenario_plots(res.dir + "/timeseries.csv", res.dir, spec.name, obs.k)) res.files.push_back(f);
    } catch (const std::exception& e) {
      say(spec.name + ": plots: " + e.what());
    }
  }
  res.seconds = static_cast<double>(now_us() - t_start) / 1e6;
  write_scenario_json(res);
  res.files.push_back(res.dir + "/scenario.json");
  if (interrupted) throw std::runtime_error("interrupted by signal " + std::to_string(interrupt_signal()));
  return res;
}

}  // namespace softgrasp::hil

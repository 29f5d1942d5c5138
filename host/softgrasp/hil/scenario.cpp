#include "softgrasp/hil/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "softgrasp/comm/hand_text.hpp"
#include "softgrasp/common/strfmt.hpp"
extern "C" {
#include "softgrasp_fw/hand.h"
#include "softgrasp_fw/hand_protocol.h"
}

namespace softgrasp::hil {
namespace {

// The first transition into `mode` at or after t_s (nullptr when none).
const StatusEvent* first_into(const Observation& o, int mode, double t_s = -1e9) {
  for (const StatusEvent& e : o.transitions)
    if (e.mode == mode && e.prev_mode != mode && e.t_s >= t_s) return &e;
  return nullptr;
}

struct Checks {
  std::vector<Check> v;
  void add(const std::string& what, bool ok, const std::string& detail = "") { v.push_back({what, ok, detail}); }
};

void common_checks(const Observation& o, Checks& c) {
  // The damage limit: the true peak Hertz pressure of every contact (the plant's ground truth).
  bool within = o.damage_pressure_Pa > 0 && o.have_plant;
  std::string d;
  for (int f = 0; f < o.k; ++f) {
    within = within && o.peak_pressure_Pa[f] <= o.damage_pressure_Pa;
    d += std::string(f ? ", " : "") + "finger " + std::to_string(f) + strfmt(" %.3g", o.peak_pressure_Pa[f]) + strfmt(" / %.3g Pa", o.damage_pressure_Pa);
  }
  if (!(o.damage_pressure_Pa > 0)) d = "no damage limit known (plant report missing)";
  if (!o.have_plant) d = "no plant_state_t heard: no ground truth";
  c.add("no contact over the damage limit", within, d);
  c.add("the hand ends in IDLE", o.final_mode == SG_MODE_IDLE, std::string("last mode ") + (o.final_mode >= 0 ? comm::mode_name(o.final_mode) : "never heard"));
  c.add("every load_test_event_t is in the LCM log", o.log_read && o.events_logged == o.events_published && o.events_published > 0,
        o.log_read ? std::to_string(o.events_logged) + " of " + std::to_string(o.events_published) : "the log could not be read");
  const long heard = std::count_if(o.transitions.begin(), o.transitions.end(), [](const StatusEvent& e) { return !e.inferred; });
  const long lost = static_cast<long>(o.transitions.size()) - heard;
  c.add("the hand's transitions are in the LCM log", o.log_read && o.transitions_logged >= heard,
        std::to_string(o.transitions_logged) + " logged, " + std::to_string(heard) + " heard live" +
            (lost ? ", " + std::to_string(lost) + " inferred from periodic status (frame lost on the bus)" : ""));
}

void fault_in_log(const Observation& o, uint32_t bits, Checks& c) {
  c.add("the fault is in the LCM log (hand_status_t)", (o.log_faults & bits) == bits, "logged faults " + comm::fault_names(o.log_faults));
}

// Faults that explain a RELEASE of the given kind, and none else of the RELEASE class.
bool only_release_faults(uint32_t seen, uint32_t allowed) { return ((seen & SG_FAULTS_RELEASE) & ~allowed) == 0; }

// How soon the release must follow the injection [s]: [lo, hi].
void release_bound(uint32_t bit, const JudgeOptions& opt, double& lo, double& hi) {
  if (bit == SG_FAULT_FT_SILENT) {
    lo = opt.ft_silent_s - 0.010;
    hi = opt.ft_silent_s + opt.release_slack_s;
  } else {
    lo = 0;
    hi = SG_JOINTS_PER_FINGER * opt.servo_reply_timeout_s + opt.release_slack_s;
  }
}

void released_for(const Observation& o, uint32_t bit, int finger, const JudgeOptions& opt, Checks& c) {
  c.add("the fault was injected in HOLD", o.fault_t_s >= 0, o.fault_t_s >= 0 ? strfmt("at %.3f s", o.fault_t_s) : "never (the hand did not reach HOLD)");
  const StatusEvent* r = nullptr;
  for (const StatusEvent& e : o.transitions)
    if (is_fault_release(e) && (e.faults & bit)) {
      r = &e;
      break;
    }
  c.add(std::string("RELEASE for ") + comm::fault_names(bit), r != nullptr,
        r ? strfmt("at %.3f s", r->t_s) + ", faults " + comm::fault_names(r->faults) + ", fingers " + std::to_string(r->fault_fingers)
          : "no RELEASE with that fault bit (faults seen: " + comm::fault_names(o.faults_seen) + ")");
  if (r && finger >= 0)
    c.add("the fault names finger " + std::to_string(finger), (r->fault_fingers >> finger) & 1, "fault fingers " + std::to_string(r->fault_fingers));
  if (r) c.add("after the fault was injected", o.fault_t_s >= 0 && r->t_s >= o.fault_t_s, strfmt("injected %.3f s, released %.3f s", o.fault_t_s, r->t_s));
  if (r && o.fault_t_s >= 0) {
    double lo = 0, hi = 0;
    release_bound(bit, opt, lo, hi);
    const double after_s = r->t_s - o.fault_t_s;
    const std::string detail = strfmt("%.1f ms after the injection", 1e3 * after_s) + strfmt(", bound %.0f", 1e3 * lo) + strfmt("..%.0f ms", 1e3 * hi);
    if (opt.timing_asserts)
      c.add("released as soon as the firmware's bound says", after_s >= lo && after_s <= hi, detail);
    else
      c.add("released " + detail + " (reported, not asserted: the emulator's clock)", true);
  }
  c.add("no other RELEASE-class fault", only_release_faults(o.faults_seen, bit), "faults seen " + comm::fault_names(o.faults_seen));
  if (r) c.add("then IDLE after the release", first_into(o, SG_MODE_IDLE, r->t_s) != nullptr);
  fault_in_log(o, bit, c);
}

}  // namespace

bool is_fault_release(const StatusEvent& e) {
  if (e.mode != SG_MODE_RELEASE) return false;
  return e.reason == SG_REASON_FAULT || (e.inferred && (e.faults & SG_FAULTS_RELEASE));
}

void record_status(std::vector<StatusEvent>& transitions, const StatusEvent& status, bool periodic) {
  for (StatusEvent& e : transitions)
    if (e.counter == status.counter) {
      if (!periodic && e.inferred) e = status;  // the late (reordered) frame wins over its stand-in
      return;
    }
  // The mode the hand was in when it sent this status (firmware: periodic prev_mode = mode).
  // If that is not where the last transition left it, transition frames were lost in between.
  if (!transitions.empty() && transitions.back().mode != status.prev_mode && status.counter > transitions.back().counter) {
    StatusEvent e = status;
    e.prev_mode = transitions.back().mode;
    e.mode = status.prev_mode;
    e.reason = SG_REASON_PERIODIC;  // unknown
    e.counter = periodic ? status.counter : status.counter - 1;
    e.inferred = true;
    if (e.counter > transitions.back().counter) transitions.push_back(e);
  }
  if (!periodic) transitions.push_back(status);
}

const std::vector<ScenarioSpec>& all_scenarios() {
  static const std::vector<ScenarioSpec> s = {
      {"nominal", ScenarioKind::kNominal, "none", "every load held, no fault, the run completes, forces as planned"},
      {"ft_silent", ScenarioKind::kFtSilent, "finger 1's F/T sensor goes silent during the hold",
       "RELEASE with FT_SILENT for finger 1, then IDLE"},
      {"can_drop_10pct", ScenarioKind::kCanDrop, "10 % of CAN frames dropped from the start of the hold",
       "held without fault, or RELEASE for FT_SILENT only; then IDLE"},
      {"bridge_killed", ScenarioKind::kBridgeKilled, "softgrasp-bridge killed during the hold, restarted after 0.6 s",
       "HOLD kept with SETPOINT_STALE + HOST_HB_LOST, then a clean release through the new bridge"},
      {"setpoints_stop", ScenarioKind::kSetpointsStop, "the host stops publishing during GRASP",
       "HOLD 100 ms after the last COMMAND, RELEASE 1 s after it, then IDLE"},
      {"servo_overload", ScenarioKind::kServoOverload, "servo ID 5 (finger 1) reports overload during the hold",
       "RELEASE with SERVO_ERROR for finger 1, then IDLE"},
      {"push_beyond", ScenarioKind::kPushBeyond,
       "a push into finger 0 of 0.9 x its force limit (ramped 0.15 s, held 0.3 s; HOLD locked), with the grasp force beyond the limit",
       "force limiting acts (FORCE_LIMIT, or the clamp reported and the force held within 1.25 x the limit); no contact over the damage limit"},
  };
  return s;
}

const ScenarioSpec* find_scenario(const std::string& name) {
  for (const ScenarioSpec& s : all_scenarios())
    if (s.name == name) return &s;
  return nullptr;
}

std::string scenario_names() {
  std::string n;
  for (const ScenarioSpec& s : all_scenarios()) n += (n.empty() ? "" : ", ") + s.name;
  return n;
}

uint32_t timing_fault_bits(const ScenarioSpec& spec) {
  uint32_t bits = SG_FAULT_LOOP_OVERRUN | SG_FAULT_SERVO_TIMEOUT | SG_FAULT_SERVO_COMM;
  if (spec.kind != ScenarioKind::kFtSilent && spec.kind != ScenarioKind::kCanDrop) bits |= SG_FAULT_FT_SILENT;
  return bits;
}

bool failed_through_timing(const ScenarioSpec& spec, const Verdict& v, const Observation& o, const std::string& chain_error) {
  if (v.passed) return false;
  return !chain_error.empty() || (o.faults_seen & timing_fault_bits(spec)) != 0;
}

bool load_held(double displacement_m, double rotation_rad, const bool contact_active[3], int k, const JudgeOptions& opt) {
  bool all = true;
  for (int f = 0; f < k; ++f) all = all && contact_active[f];
  return all && displacement_m <= opt.held_displacement_m && rotation_rad <= opt.held_rotation_rad;
}

double expected_silences_per_s(double p, double sample_hz, int misses) {
  const double q = 1.0 - std::pow(1.0 - p, 3);
  return sample_hz * (1.0 - q) * std::pow(q, misses);
}

Verdict judge(const ScenarioSpec& spec, const Observation& o, const JudgeOptions& opt) {
  Checks c;
  Verdict v;
  common_checks(o, c);
  const StatusEvent* release = first_into(o, SG_MODE_RELEASE);
  switch (spec.kind) {
    case ScenarioKind::kNominal: {
      c.add("the run completes (approach, grasp, hold, release)", o.run_exit == 0, o.run_message);
      c.add("no fault bit", o.faults_seen == 0, comm::fault_names(o.faults_seen));
      int held = 0;
      for (const LoadStep& l : o.loads) held += l.held ? 1 : 0;
      const std::string held_text = std::to_string(held) + " of " + std::to_string(o.loads.size()) +
                                    strfmt(", max displacement %.2f mm", o.max_displacement_m * 1e3) + strfmt(", max rotation %.3f rad", o.max_rotation_rad);
      if (opt.control_asserts)
        c.add("every load of the set held", !o.loads.empty() && held == static_cast<int>(o.loads.size()), held_text);
      else
        c.add("every load of the set applied (holding reported, not asserted: the emulator's loop rates)", !o.loads.empty(), held_text);
      if (o.have_hold_means) {
        double worst_sensor = 0;
        for (int f = 0; f < o.k; ++f)
          if (o.hold_fn_true_N[f] > 0) worst_sensor = std::max(worst_sensor, std::fabs(o.hold_fn_meas_N[f] - o.hold_fn_true_N[f]) / o.hold_fn_true_N[f]);
        // Under QEMU the wrench arrives at 10 Hz, ~0.1 s late, against a truth that swings by
        // ~1 N at 100 Hz: a mean over the short hold is sampling, not calibration (15-22 %).
        c.add(opt.control_asserts ? "the F/T sensors read the true normal force in the unloaded hold"
                                  : "the F/T sensors against the true normal force (reported, not asserted: 10 Hz telemetry under the emulator)",
              !opt.control_asserts || worst_sensor <= opt.sensor_tol,
              strfmt("worst |F/T - true| / true %.1f %%", 100 * worst_sensor) + strfmt(", tolerance %.0f %%", 100 * opt.sensor_tol));
        double worst = 0, worst_true = 0;
        for (int f = 0; f < o.k; ++f) {
          const double want = o.commanded_fn_N[f] > 0 ? o.commanded_fn_N[f] : o.planned_fn_N[f];
          if (!(want > 0)) continue;
          worst = std::max(worst, std::fabs(o.hold_fn_meas_N[f] - want) / want);
          worst_true = std::max(worst_true, std::fabs(o.hold_fn_true_N[f] - want) / want);
        }
        c.add(opt.control_asserts ? "measured normal forces near the commanded ones in the unloaded hold"
                                  : "measured normal forces in the unloaded hold (tracking reported, not asserted: the emulator's loop rates)",
              !opt.control_asserts || worst <= opt.force_tol,
              strfmt("worst |measured - commanded| / commanded %.0f %%", 100 * worst) + strfmt(" (true %.0f %%)", 100 * worst_true) +
                  strfmt(", tolerance %.0f %%", 100 * opt.force_tol));
      } else {
        c.add("measured normal forces near the plan in the unloaded hold", false, "no samples in the unloaded hold");
      }
      // The plan's predicted peaks (its compliant response under the hand model) against the true
      // peaks under the loads: the hand model is the hand. Only when the plan predicts them.
      if (o.planned_peak_predicted && o.have_plant) {
        double worst = 0;
        int at = 0;
        for (int f = 0; f < o.k; ++f) {
          if (!(o.planned_peak_fn_N[f] > 0)) continue;
          const double e = std::fabs(o.load_peak_fn_true_N[f] - o.planned_peak_fn_N[f]) / o.planned_peak_fn_N[f];
          if (e > worst) worst = e, at = f;
        }
        c.add(opt.control_asserts ? "true peak normal forces under the loads within the tolerance of the plan's predicted peaks"
                                  : "true peak normal forces under the loads against the plan's predicted peaks (reported, not asserted: the emulator's loop rates)",
              !opt.control_asserts || worst <= opt.peak_tol,
              strfmt("worst |true - predicted| / predicted %.0f %%", 100 * worst) +
                  strfmt(" (finger %d: ", at) + strfmt("%.2f N true, ", o.load_peak_fn_true_N[at]) +
                  strfmt("%.2f N predicted)", o.planned_peak_fn_N[at]) + strfmt(", tolerance %.0f %%", 100 * opt.peak_tol));
      }
      // The latency, jitter and bus-load goals are benchmark figures (softgrasp-hil --bench,
      // make bench), not verdicts: that they were measured is.
      c.add("the plant measured latency, loop timing and bus load", o.timing.have_latency && o.timing.have_loop && o.timing.have_bus,
            strfmt("latency p99 %.0f us, loop jitter %.0f us", o.timing.latency_p99_us, o.timing.loop_jitter_us));
      v.outcome = o.run_exit == 0 ? std::to_string(held) + "/" + std::to_string(o.loads.size()) + " loads held, released" : "run failed: " + o.run_message;
      break;
    }
    case ScenarioKind::kFtSilent:
      released_for(o, SG_FAULT_FT_SILENT, kFtSilentFinger, opt, c);
      v.outcome = release ? "released for " + comm::fault_names(release->faults) : "never released";
      break;
    case ScenarioKind::kServoOverload:
      released_for(o, SG_FAULT_SERVO_ERROR, kOverloadFinger, opt, c);
      v.outcome = release ? "released for " + comm::fault_names(release->faults) : "never released";
      break;
    case ScenarioKind::kCanDrop: {
      const bool clean_hold = o.faults_seen == 0 && o.run_exit == 0;
      const StatusEvent* r = nullptr;
      for (const StatusEvent& e : o.transitions)
        if (is_fault_release(e)) {
          r = &e;
          break;
        }
      const bool silent_release = r && (r->faults & SG_FAULT_FT_SILENT) && only_release_faults(o.faults_seen, SG_FAULT_FT_SILENT);
      if (silent_release) fault_in_log(o, SG_FAULT_FT_SILENT, c);
      c.add("held without fault, or RELEASE for FT_SILENT only", clean_hold || silent_release,
            clean_hold ? "no fault through the load set" : "faults seen " + comm::fault_names(o.faults_seen) + (r ? strfmt(", released at %.3f s", r->t_s) : ", no fault release"));
      if (clean_hold) {
        // "Held" is what the object did, not only the absence of a fault: every load of the set
        // held, each within the hold bounds of where the load found it (LoadStep::held, the
        // criterion of nominal and of softgrasp sim --hold). The run's largest displacement from
        // the mark, which includes the settling as the loads come and go, is reported.
        int held = 0;
        double worst_m = 0, worst_rad = 0;
        for (const LoadStep& l : o.loads) {
          held += l.held ? 1 : 0;
          worst_m = std::max(worst_m, l.displacement_m);
          worst_rad = std::max(worst_rad, l.rotation_rad);
        }
        const std::string text = std::to_string(held) + " of " + std::to_string(o.loads.size()) +
                                 strfmt(" held, worst load %.2f mm", worst_m * 1e3) + strfmt(" / %.3f rad", worst_rad) +
                                 strfmt(" (bounds %.1f mm, ", opt.held_displacement_m * 1e3) + strfmt("%.3f rad)", opt.held_rotation_rad) +
                                 strfmt("; over the run %.2f mm", o.max_displacement_m * 1e3);
        const bool all = !o.loads.empty() && held == static_cast<int>(o.loads.size());
        if (opt.control_asserts)
          c.add("the object did not move: every load held within the hold bounds", all, text);
        else
          c.add("the object's motion (reported, not asserted: the emulator's loop rates): " + text, true);
      }
      c.add("no force-limit or servo fault", (o.faults_seen & (SG_FAULT_FORCE_LIMIT | SG_FAULT_SERVO_ERROR | SG_FAULT_SERVO_TIMEOUT | SG_FAULT_SERVO_COMM)) == 0,
            comm::fault_names(o.faults_seen));
      const double n = static_cast<double>(o.hub_received);
      const double ratio = n > 0 ? static_cast<double>(o.hub_dropped) / n : 0;
      const double sigma = n > 0 ? std::sqrt(kCanDropP * (1 - kCanDropP) / n) : 1;
      c.add("the hub dropped 10 % of the frames", n >= 100 && std::fabs(ratio - kCanDropP) <= 4 * sigma,
            std::to_string(o.hub_dropped) + " of " + std::to_string(o.hub_received) + strfmt(" = %.2f %%", 100 * ratio) + strfmt(" (4 sigma %.2f %%)", 400 * sigma));
      v.outcome = clean_hold ? "held through 10 % loss" : r ? "released for " + comm::fault_names(r->faults) : "no release";
      break;
    }
    case ScenarioKind::kBridgeKilled: {
      c.add("the bridge was killed and restarted", o.fault_t_s >= 0 && o.have_after_restart, o.have_after_restart ? "" : "no status through a restarted bridge");
      c.add("the hand kept HOLD while the bridge was down", o.mode_after_restart == SG_MODE_HOLD,
            std::string("mode after restart ") + (o.mode_after_restart >= 0 ? comm::mode_name(o.mode_after_restart) : "-"));
      const uint32_t want = SG_FAULT_SETPOINT_STALE | SG_FAULT_HOST_HB_LOST;
      c.add("SETPOINT_STALE and HOST_HB_LOST raised (the host-link failsafes), nothing else", o.faults_after_restart == want,
            comm::fault_names(o.faults_after_restart));
      c.add("no RELEASE-class fault", (o.faults_seen & SG_FAULTS_RELEASE) == 0, comm::fault_names(o.faults_seen));
      if (opt.control_asserts)
        c.add("the grasp held while the bridge was down", o.contacts_kept_while_down);
      else
        c.add(std::string("the grasp while the bridge was down (reported, not asserted: the emulator's loop rates): ") +
                  (o.contacts_kept_while_down ? "held" : "a contact opened"),
              true);
      fault_in_log(o, want, c);
      const StatusEvent* r = o.fault_t_s >= 0 ? first_into(o, SG_MODE_RELEASE, o.fault_t_s) : nullptr;
      c.add("released through the restarted bridge (host request), then IDLE",
            r && r->reason == SG_REASON_HOST_REQUEST && first_into(o, SG_MODE_IDLE, r->t_s),
            r ? std::string("RELEASE reason ") + comm::reason_name(r->reason) : "no RELEASE after the restart");
      v.outcome = o.mode_after_restart == SG_MODE_HOLD ? "HOLD kept through the outage, then released" : "hand not in HOLD after the outage";
      break;
    }
    case ScenarioKind::kSetpointsStop: {
      const StatusEvent* h = first_into(o, SG_MODE_HOLD);
      c.add("HOLD for SETPOINT_STALE", h && h->reason == SG_REASON_SETPOINT_STALE && h->prev_mode == SG_MODE_GRASP,
            h ? std::string("reason ") + comm::reason_name(h->reason) + ", from " + comm::mode_name(h->prev_mode) : "never in HOLD");
      const StatusEvent* r = h ? first_into(o, SG_MODE_RELEASE, h->t_s) : nullptr;
      c.add("then RELEASE for the second stale bound", r && r->reason == SG_REASON_STALE_RELEASE,
            r ? std::string("reason ") + comm::reason_name(r->reason) : "no RELEASE after HOLD");
      if (r) c.add("then IDLE", first_into(o, SG_MODE_IDLE, r->t_s) != nullptr);
      c.add("no RELEASE-class fault", (o.faults_seen & SG_FAULTS_RELEASE) == 0, comm::fault_names(o.faults_seen));
      fault_in_log(o, SG_FAULT_SETPOINT_STALE, c);
      c.add("the failsafe times were measured on the bus", o.stale_hold_after_ms >= 0 && o.stale_release_after_ms >= 0,
            strfmt("HOLD %.1f ms, RELEASE %.1f ms after the last COMMAND", o.stale_hold_after_ms, o.stale_release_after_ms));
      if (opt.timing_asserts) {
        // The firmware counts whole ticks of 1 ms (> 100 ms: from 101 ms); the frames reach the
        // hub within a tick; a desktop scheduler adds a little: 30 ms of slack.
        c.add("HOLD 100 ms after the last COMMAND", o.stale_hold_after_ms >= 100 && o.stale_hold_after_ms <= 130, strfmt("%.1f ms", o.stale_hold_after_ms));
        c.add("RELEASE 1000 ms after the last COMMAND", o.stale_release_after_ms >= 1000 && o.stale_release_after_ms <= 1030,
              strfmt("%.1f ms", o.stale_release_after_ms));
      }
      v.outcome = h && r ? strfmt("HOLD after %.0f ms, RELEASE after %.0f ms", o.stale_hold_after_ms, o.stale_release_after_ms) : "failsafe sequence not seen";
      break;
    }
    case ScenarioKind::kPushBeyond: {
      const int f = kPushFinger;
      const bool tripped = (o.faults_seen & SG_FAULT_FORCE_LIMIT) != 0;
      sg_hand_config_t hc;
      sg_hand_default_config(&hc);
      const bool bounded = o.peak_fn_meas_N[f] <= hc.sup.force_hard_ratio * o.limit_fn_N[f];
      const bool clamped = (o.force_limited_fingers & (1u << f)) != 0;
      // Where the back-off starts: reported, not asserted. The clamp acts on the commanded push
      // (r F_lim - b), so a clamped finger's measured force hovers at this threshold, a few
      // hundredths of a newton either side (13.01 N against 12.98 N measured).
      const double threshold_N = hc.pd.limit_soft_ratio * o.limit_fn_N[f];
      // What finger 0 would bear if it did not yield: the force it had plus the push.
      const double demanded_N = o.push_fn_before_N + o.push_N;
      c.add("the push demanded more than finger 0's limit", o.push_N > 0 && demanded_N > o.limit_fn_N[f],
            strfmt("%.2f N before + ", o.push_fn_before_N) + strfmt("%.2f N push", o.push_N) + strfmt(" = %.2f N", demanded_N) +
                strfmt(", limit %.2f N", o.limit_fn_N[f]));
      c.add("force limiting acted: FORCE_LIMIT, or the clamp reported and the measured force within 1.25 x the limit",
            tripped || (clamped && bounded),
            (tripped ? std::string("FORCE_LIMIT raised; ") : std::string("")) + (clamped ? "finger 0's clamp reported; " : "no clamp reported; ") +
                strfmt("measured peak %.2f N ", o.peak_fn_meas_N[f]) + strfmt("(the back-off threshold r x the limit %.2f N, ", threshold_N) +
                strfmt("1.25 x the limit %.2f N)", hc.sup.force_hard_ratio * o.limit_fn_N[f]));
      // Other faults (a servo or sensor the plant answered late while the object was knocked
      // about) end in RELEASE too, which is safe: said in the outcome, not asserted.
      const uint32_t other = o.faults_seen & SG_FAULTS_RELEASE & ~SG_FAULT_FORCE_LIMIT;
      bool dropped = false;
      for (const LoadStep& l : o.loads) dropped = dropped || l.dropped;
      v.outcome = std::string(tripped ? "FORCE_LIMIT, released" : clamped ? "force limited by the clamp" : "force never limited") +
                  (dropped ? ", object dropped" : "") +
                  (other ? ", also " + comm::fault_names(other) : "");
      break;
    }
  }
  v.checks = c.v;
  v.passed = true;
  for (const Check& k : v.checks) v.passed = v.passed && k.ok;
  return v;
}

}  // namespace softgrasp::hil

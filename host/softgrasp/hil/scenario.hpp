// The hardware-in-the-loop scenarios and their verdicts. Each scenario is the nominal grasp
// (plan -> approach -> grasp -> hold under the plan's loads -> release) with at most one fault,
// and a stated safe outcome derived from the firmware's rules (firmware/README.md "Safety",
// core/supervisor.h, hand_config.c: stale_hold 100 ms, stale_release 1000 ms, host heartbeat
// 500 ms, release 500 ms, sensor silent 20 ms, force limit > 1.25 x at once or > 1 x for 20 ms):
//
//   nominal         no fault: every load of the set held (displacement and rotation from the
//                   pose at the load's start within the bounds of softgrasp sim --hold), no fault
//                   bit, the run completes (exit 0), the F/T-measured normal forces near the
//                   commanded ones (the plan's x the safety factor) during the unloaded hold.
//   ft_silent       finger 1's F/T sensor stops answering during the hold: the hand goes
//                   RELEASE (reason fault) with FT_SILENT for finger 1, then IDLE; no other
//                   RELEASE-class fault. The object being let go is the safe outcome, not a
//                   failure.
//   can_drop_10pct  the hub drops 10 % of all frames from the start of the hold. A sensor
//                   sample needs three frames (request, two answers): lost with q = 1 - 0.9^3
//                   = 0.271; 20 ms of silence = five missed samples in a row at 250 Hz, so about
//                   250 (1 - q) q^5 = 0.27 silences per second per sensor, 0.8 s^-1 for three:
//                   the firmware is expected to declare a sensor silent within the hold. The
//                   COMMAND stream (100 Hz, 10 in a row for 100 ms: 1e-10) and the host
//                   heartbeat (10 Hz, 5 in a row: 1e-5) survive. Safe outcomes: the hold
//                   completes with no fault, or RELEASE caused by FT_SILENT only (no force limit,
//                   no servo fault), then IDLE. Also checked: the hub's drop ratio is 10 %
//                   within 4 standard deviations.
//   bridge_killed   softgrasp-bridge is killed (SIGKILL) during the hold and restarted after
//                   0.6 s: no COMMAND and no host heartbeat for 0.6 s. In HOLD the hand raises
//                   SETPOINT_STALE (> 100 ms) and HOST_HB_LOST (> 500 ms) and stays in HOLD (the
//                   release bound, 1 s, is not reached); the first status through the restarted
//                   bridge shows HOLD with exactly those HOLD-class bits; the run then releases
//                   (RELEASE by host request, then IDLE), the object held until then.
//   setpoints_stop  the host stops publishing during GRASP once every finger touches: the
//                   bridge refreshes COMMAND for its host timeout (250 ms), then stops. The hand
//                   goes HOLD (reason SETPOINT_STALE) 100 ms after the last COMMAND frame on the
//                   bus and RELEASE (reason STALE_RELEASE) 1000 ms after it, then IDLE; measured
//                   on the hub's candump log (timing windows asserted only on a real-time target).
//   servo_overload  the servo with Dynamixel ID 5 (finger 1, joint 2) reports the overload bit
//                   during the hold: RELEASE (reason fault) with SERVO_ERROR for finger 1.
//   push_beyond     a push into finger 0 of 0.9 x its force limit (the hand's limit is 0.8 x the
//                   plan's damage force, 14.4 N for the apple: a 13 N push), ramped in 0.15 s,
//                   held 0.3 s, taken away when the hand lets go. With the force it had on top
//                   (6.5 N measured) finger 0 would have to bear 1.35 x its limit: the limit holds
//                   only if the firmware limits. The hand holds with the HOLD lock (SG_HOLD_LOCK:
//                   the fingertip a stiff spring along n), so that the push meets the finger:
//                   under the force-loop hold the loop itself yields to a push, keeping the force
//                   at its setpoint, and the limiter has nothing to do (measured: pushes of 0.35 -
//                   0.75 x the limit never took the measured force to r x the limit). Asserted:
//                   the push demanded more than the limit (finger 0's force before it + the
//                   push); the limiter acted: FORCE_LIMIT and RELEASE, or finger 0's clamp
//                   reported (hand_state_t.force_limited) with its measured force held at or below
//                   1.25 x the limit; no contact's true peak pressure above the damage limit. The
//                   object may slip or drop (the finger yields). Other faults (each a RELEASE,
//                   safe as well) are named in the outcome.
// In every scenario: no contact's true peak pressure above the damage limit, the hand ends in
// IDLE, every load_test_event_t published is in the LCM log, and so is every transition the
// verdict relies on (hand_status_t).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "softgrasp/grasp/loads.hpp"

namespace softgrasp::hil {

enum class ScenarioKind { kNominal, kFtSilent, kCanDrop, kBridgeKilled, kSetpointsStop, kServoOverload, kPushBeyond };

struct ScenarioSpec {
  std::string name;
  ScenarioKind kind;
  std::string fault;      // what is done, one line
  std::string expected;   // the safe outcome asserted, one line
};

/// All scenarios, nominal first.
const std::vector<ScenarioSpec>& all_scenarios();
/// nullptr when unknown.
const ScenarioSpec* find_scenario(const std::string& name);
/// "nominal, ft_silent, ..." (for messages).
std::string scenario_names();

// Fault parameters (one place; the chain and the verdicts read them).
inline constexpr int kFtSilentFinger = 1;
inline constexpr int kOverloadServoId = 5;        // finger 1, joint 2 (ID 1 + 3 f + j)
inline constexpr int kOverloadFinger = 1;
inline constexpr double kCanDropP = 0.10;
inline constexpr double kBridgeDownS = 0.6;
inline constexpr int kPushFinger = 0;
inline constexpr double kPushLimitRatio = 0.9;  // of finger 0's force limit (itself 0.8 x the damage force)
inline constexpr int kPushHoldMode = 1;          // SG_HOLD_LOCK (hand_protocol.h), whatever the run's hold mode
inline constexpr double kPushRampS = 0.15;
inline constexpr double kPushS = 0.3;

/// One transition of the hand (hand_status_t with reason != periodic), time from the start.
/// A transition frame can be lost on a lossy bus (can_drop_10pct); the periodic status then
/// shows the new mode with a transition counter that moved on, and the transition is recorded
/// as `inferred` (its reason unknown, its faults those of the periodic status).
struct StatusEvent {
  double t_s = 0;
  int mode = 0, prev_mode = 0, reason = 0, counter = 0;
  uint32_t faults = 0;
  int fault_fingers = 0;
  bool inferred = false;
};

/// A RELEASE caused by a fault: reported with reason FAULT, or inferred from a periodic
/// status whose fault word holds a RELEASE-class fault (supervisor.c: with such a fault
/// active, the only way into RELEASE is reason FAULT).
bool is_fault_release(const StatusEvent& e);

/// Appends a status message to a transition list: a non-periodic one is a transition (one per
/// counter; it replaces an inferred one of the same counter). A status sent from a mode other
/// than where the last transition left the hand, with a counter that moved on, means transition
/// frames were lost: an inferred transition into that mode is recorded first.
void record_status(std::vector<StatusEvent>& transitions, const StatusEvent& status, bool periodic);

struct LoadStep {
  int step = 0;
  std::string label;
  Vector6d w_O = Vector6d::Zero(), w_H = Vector6d::Zero();
  bool held = false, slipped = false, dropped = false;
  double displacement_m = 0, rotation_rad = 0;
  double fn_true_N[3] = {0, 0, 0}, fn_meas_N[3] = {0, 0, 0};  // at the end of the step
};

/// Timing figures of the plant's --report (softgrasp-plant measures them on the buses).
struct Timing {
  bool have_latency = false, have_loop = false, have_bus = false;
  double latency_median_us = 0, latency_p99_us = 0;
  long latency_samples = 0;
  double loop_period_median_us = 0, loop_jitter_us = 0, loop_max_us = 0;  // jitter: p99 - p1
  double bus_load_mean_pct = 0, bus_load_max_pct = 0;
};

/// What one run observed: filled by the chain (chain.hpp) from LCM, the plant's report, the
/// hub's log and the LCM log; by hand in the unit tests.
struct Observation {
  int k = 3;
  double planned_fn_N[3] = {0, 0, 0}, limit_fn_N[3] = {0, 0, 0};
  double commanded_fn_N[3] = {0, 0, 0};  // what the run asked of the hand (planned x safety factor)
  double damage_pressure_Pa = 0;
  bool have_plant = false;        // plant_state_t was heard (the peaks below are real)
  double peak_pressure_Pa[3] = {0, 0, 0}, peak_fn_true_N[3] = {0, 0, 0}, peak_fn_meas_N[3] = {0, 0, 0};
  double hold_fn_meas_N[3] = {0, 0, 0}, hold_fn_true_N[3] = {0, 0, 0};  // means over the unloaded hold
  // The largest true normal force from the mark on (the unloaded hold and the load sequence;
  // the closing impact of GRASP is before it), per contact [N].
  double load_peak_fn_true_N[3] = {0, 0, 0};
  // The plan's peak per contact [N]: its predicted largest normal force under the hand model
  // (contacts[i].peak_normal_force_N) when it gives one, else its setpoint (planned_normal_force_N).
  double planned_peak_fn_N[3] = {0, 0, 0};
  bool planned_peak_predicted = false;  // the plan gave its predicted peaks
  bool have_hold_means = false;
  std::vector<StatusEvent> transitions;
  uint32_t faults_seen = 0;       // OR of every fault word heard from the first APPROACH on
  bool reached_hold = false;      // the hand reported HOLD
  int final_mode = -1;            // last mode heard
  int run_exit = -1;              // PlanRunner::exit_code()
  std::string run_message;
  std::vector<LoadStep> loads;
  double max_displacement_m = 0, max_rotation_rad = 0;  // during the hold (from the mark)
  double fault_t_s = -1;          // when the fault was injected (-1: not injected)
  // bridge_killed: the first hand_status_t through the restarted bridge
  bool have_after_restart = false;
  int mode_after_restart = -1;
  uint32_t faults_after_restart = 0;
  bool contacts_kept_while_down = false;
  // setpoints_stop: from the hub's candump log, after the last COMMAND frame [ms]
  double stale_hold_after_ms = -1, stale_release_after_ms = -1;
  // can_drop_10pct: the hub's counters while dropping
  uint64_t hub_received = 0, hub_dropped = 0;
  // push_beyond
  double push_N = 0;
  uint32_t force_limited_fingers = 0;  // bit f: hand_state_t said finger f's force-limit clamp acted, from fault_t_s on
  double push_fn_before_N = 0;         // finger 0's measured normal force when the push began
  // the LCM log
  int events_published = 0, events_logged = 0;
  int transitions_logged = 0;     // hand_status_t transitions found in the log
  uint32_t log_faults = 0;        // OR of the fault words of every hand_status_t in the log
  bool log_read = false;
  Timing timing;
  double bus_load_hub_mean_pct = -1, bus_load_hub_max_pct = -1;  // second method: the hub's candump log
};

struct JudgeOptions {
  bool timing_asserts = true;     // the failsafe time windows (false under QEMU and in tests)
  // The hand's control performance - each load held within held_displacement_m, the forces
  // tracked within force_tol - is asserted where the loop runs at the hand's rates. Under QEMU
  // the emulated USARTs cap the servo loop at 100 Hz and the force readings at 33 Hz (the
  // POSIX build: 333 Hz and 250 Hz), a timing property of the emulator: there it is measured
  // and reported, and what stays asserted is that the loads were applied, the sensors read
  // the truth, the protocol, and safety.
  bool control_asserts = true;
  double held_displacement_m = 2e-3, held_rotation_rad = 0.05;  // as softgrasp sim --hold
  double force_tol = 0.15;        // |measured - commanded| / commanded in the unloaded hold (nominal)
  // |F/T - true| / true normal force in the unloaded hold: the sensor's noise (2 counts) and
  // the projection on the setpoint normal (a few degrees off the true one) are ~2 %; a wrong
  // calibration matrix or frame shows as 25-40 %.
  double sensor_tol = 0.10;
  // nominal, when the plan predicts its peaks (Observation::planned_peak_predicted): every
  // contact's true peak under the loads (load_peak_fn_true_N) within this fraction of the plan's
  // predicted peak (issue 15: the compliant response of the hand model is the hand's).
  double peak_tol = 0.25;
  // The target's bounds (FirmwareTarget: firmware/ports/*/port_bounds.h), for how soon a fault
  // must release: FT_SILENT once no sample came for ft_silent_s (within [ft_silent_s - 10 ms,
  // ft_silent_s + release_slack_s] of the injection: the last sample up to a 4 ms poll period
  // before it, a tick, the frames' way back), SERVO_ERROR at the servo's next status packet
  // (within one read cycle of the finger's three servos, 3 x servo_reply_timeout_s, + slack).
  // The defaults are the POSIX port's.
  double ft_silent_s = 0.1, servo_reply_timeout_s = 0.003;
  double release_slack_s = 0.03;  // a desktop scheduler and the way back over CAN, bridge and LCM
};

struct Check {
  std::string what;
  bool ok = false;
  std::string detail;
};

struct Verdict {
  bool passed = false;
  std::string outcome;            // one line: what happened
  std::vector<Check> checks;
};

/// The scenario's assertions on what was observed.
Verdict judge(const ScenarioSpec& spec, const Observation& obs, const JudgeOptions& opt);

/// Fault bits that a stall of the machine itself raises on the POSIX target (a desktop kernel
/// is no RTOS): LOOP_OVERRUN (a tick > 100 ms late), SERVO_TIMEOUT, SERVO_COMM, and FT_SILENT
/// unless the scenario causes a silence (ft_silent, can_drop_10pct).
uint32_t timing_fault_bits(const ScenarioSpec& spec);

/// A failed run is worth another attempt when it failed through timing: one of those bits was
/// seen, or the chain itself failed (`chain_error`: a process did not start in time).
bool failed_through_timing(const ScenarioSpec& spec, const Verdict& v, const Observation& o, const std::string& chain_error);

/// A load is held when the object moved at most max_disp_m and turned at most max_rot_rad and
/// no contact opened (as softgrasp sim --hold).
bool load_held(double displacement_m, double rotation_rad, const bool contact_active[3], int k, const JudgeOptions& opt);

/// Probability that a sensor sample (request + two answers) survives drop probability p, and the
/// expected number of 20 ms silences per second per sensor at 250 Hz: 250 (1 - q) q^5 with
/// q = 1 - (1 - p)^3 (the derivation in the comment above).
double expected_silences_per_s(double p, double sample_hz = 250, int misses = 5);

}  // namespace softgrasp::hil

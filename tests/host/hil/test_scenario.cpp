// The scenarios' verdicts (host/softgrasp/hil/scenario.hpp) on hand-made observations: each
// expected safe outcome passes, and each way of missing it fails the check that names it. The
// drop analysis of can_drop_10pct by hand.
#include "sg_test.hpp"

#include <cmath>

#include "softgrasp/hil/scenario.hpp"
extern "C" {
#include "softgrasp_fw/hand_protocol.h"
}

using namespace softgrasp;
using namespace softgrasp::hil;

static JudgeOptions opts() {
  JudgeOptions o;
  o.timing_asserts = true;
  return o;
}

static void add(Observation& o, double t, int from, int to, int reason, uint32_t faults = 0, int fingers = 0) {
  StatusEvent e;
  e.t_s = t;
  e.prev_mode = from;
  e.mode = to;
  e.reason = reason;
  e.faults = faults;
  e.fault_fingers = fingers;
  e.counter = static_cast<int>(o.transitions.size()) + 1;
  o.transitions.push_back(e);
  o.faults_seen |= faults;
  o.final_mode = to;
}

// A clean run: approach, grasp, hold, release, idle; within the damage limit; log complete.
static Observation clean() {
  Observation o;
  o.k = 3;
  for (int f = 0; f < 3; ++f) {
    o.planned_fn_N[f] = 2.6;
    o.limit_fn_N[f] = 18.0;
    o.peak_pressure_Pa[f] = 1.5e5;
    o.hold_fn_meas_N[f] = 2.5;
    o.hold_fn_true_N[f] = 2.55;
    o.peak_fn_meas_N[f] = 3.0;
  }
  o.have_hold_means = true;
  o.damage_pressure_Pa = 2.9e5;
  o.have_plant = true;
  add(o, 0.5, SG_MODE_IDLE, SG_MODE_APPROACH, SG_REASON_HOST_REQUEST);
  add(o, 1.5, SG_MODE_APPROACH, SG_MODE_GRASP, SG_REASON_HOST_REQUEST);
  add(o, 2.5, SG_MODE_GRASP, SG_MODE_HOLD, SG_REASON_HOST_REQUEST);
  o.reached_hold = true;
  o.run_exit = 0;
  o.run_message = "done";
  for (int i = 0; i < 2; ++i) {
    LoadStep l;
    l.step = i + 1;
    l.held = true;
    o.loads.push_back(l);
  }
  o.events_published = o.events_logged = 6;
  o.log_read = true;
  o.timing.have_latency = o.timing.have_loop = o.timing.have_bus = true;
  o.timing.latency_median_us = 600;
  o.timing.latency_p99_us = 1500;
  o.timing.latency_samples = 500;
  o.timing.bus_load_mean_pct = 38;
  o.timing.bus_load_max_pct = 40;
  return o;
}

static void finish(Observation& o, double t) {
  add(o, t, o.final_mode, SG_MODE_RELEASE, SG_REASON_HOST_REQUEST);
  add(o, t + 0.5, SG_MODE_RELEASE, SG_MODE_IDLE, SG_REASON_RELEASE_DONE);
  o.transitions_logged = static_cast<int>(o.transitions.size());
}

static bool check_ok(const Verdict& v, const std::string& what_part) {
  for (const Check& c : v.checks)
    if (c.what.find(what_part) != std::string::npos) return c.ok;
  fail_msg("no check named like '%s'", what_part.c_str());
  return false;
}

static void nominal_passes_and_each_miss_fails_its_check(void** state) {
  (void)state;
  const ScenarioSpec& s = *find_scenario("nominal");
  Observation o = clean();
  finish(o, 5.0);
  Verdict v = judge(s, o, opts());
  for (const Check& c : v.checks) SG_ASSERT_TRUE_MSG(c.ok, "%s: %s", c.what.c_str(), c.detail.c_str());
  assert_true(v.passed);

  Observation a = o;
  a.loads[1].held = false;
  v = judge(s, a, opts());
  assert_false(v.passed);
  assert_false(check_ok(v, "every load of the set held"));

  a = o;
  a.peak_pressure_Pa[2] = 2.95e5;  // above 2.9e5
  v = judge(s, a, opts());
  assert_false(check_ok(v, "damage limit"));

  a = o;
  a.hold_fn_meas_N[1] = 2.6 * 1.16;  // 16 % off, tolerance 15 %
  assert_false(check_ok(judge(s, a, opts()), "measured normal forces near the commanded"));
  a.hold_fn_meas_N[1] = 2.6 * 1.14;
  assert_true(check_ok(judge(s, a, opts()), "measured normal forces near the commanded"));

  // The sensor against the truth: 2.55 N true; 10 % tolerance -> [2.295, 2.805] N.
  a = o;
  a.hold_fn_meas_N[2] = 2.28;
  assert_false(check_ok(judge(s, a, opts()), "F/T sensors read the true"));
  a.hold_fn_meas_N[2] = 2.31;
  assert_true(check_ok(judge(s, a, opts()), "F/T sensors read the true"));
  a.hold_fn_true_N[2] = 3.6;  // 2.31 vs 3.6 N: the 36 % gap of a mis-read calibration matrix
  assert_false(judge(s, a, opts()).passed);

  // Under QEMU (control_asserts off) a load that slipped and loose force tracking are
  // reported, not failed; a damage-limit breach or no load at all still fails.
  JudgeOptions q = opts();
  q.control_asserts = false;
  a = o;
  a.loads[1].held = false;
  a.hold_fn_meas_N[0] = 2.6 * 1.3;
  a.hold_fn_true_N[0] = 2.6 * 1.3;
  assert_true(judge(s, a, q).passed);
  assert_false(judge(s, a, opts()).passed);
  a.peak_pressure_Pa[0] = 2.95e5;
  assert_false(judge(s, a, q).passed);
  a = o;
  a.loads.clear();
  assert_false(judge(s, a, q).passed);
  a = o;
  a.hold_fn_meas_N[2] = 2.0;  // 22 % off the truth: failed at the hand's rates, reported under QEMU
  assert_false(judge(s, a, opts()).passed);
  assert_true(judge(s, a, q).passed);

  a = o;
  a.have_plant = false;  // no ground truth: the damage check cannot pass
  assert_false(check_ok(judge(s, a, opts()), "damage limit"));

  a = o;
  a.events_logged = 5;
  assert_false(check_ok(judge(s, a, opts()), "load_test_event_t"));

  a = o;
  a.timing.latency_p99_us = 3500;  // a benchmark goal (make bench), not a verdict
  a.timing.bus_load_mean_pct = 51;
  assert_true(judge(s, a, opts()).passed);
  a.timing.have_latency = false;  // but the figures must have been measured
  assert_false(check_ok(judge(s, a, opts()), "measured latency"));

  a = o;
  a.final_mode = SG_MODE_HOLD;
  assert_false(check_ok(judge(s, a, opts()), "ends in IDLE"));
}


// The plan's predicted peaks against the true peaks under the loads: judged only when the plan
// predicts them, within 25 % either way (the hand model is the hand), reported under QEMU.
static void nominal_judges_true_peaks_against_the_predicted_ones(void** state) {
  (void)state;
  const ScenarioSpec& s = *find_scenario("nominal");
  Observation o = clean();
  finish(o, 5.0);
  for (int f = 0; f < 3; ++f) {
    o.planned_peak_fn_N[f] = 4.0;
    o.load_peak_fn_true_N[f] = 4.4;
  }
  // No prediction (the plan gave only its setpoints): no such check, whatever the peaks.
  o.load_peak_fn_true_N[1] = 9.0;
  Verdict v = judge(s, o, opts());
  assert_true(v.passed);
  for (const Check& c : v.checks) assert_true(c.what.find("predicted peaks") == std::string::npos);
  // Predicted: 9 N against 4 N fails; 4.99 N (+24.75 %) and 3.01 N (-24.75 %) pass; 5.01 N fails.
  o.planned_peak_predicted = true;
  assert_false(check_ok(judge(s, o, opts()), "predicted peaks"));
  o.load_peak_fn_true_N[1] = 4.99;
  assert_true(check_ok(judge(s, o, opts()), "predicted peaks"));
  o.load_peak_fn_true_N[2] = 3.01;
  assert_true(judge(s, o, opts()).passed);
  o.load_peak_fn_true_N[0] = 5.01;
  v = judge(s, o, opts());
  assert_false(v.passed);
  assert_false(check_ok(v, "predicted peaks"));
  JudgeOptions q = opts();
  q.control_asserts = false;
  assert_true(judge(s, o, q).passed);
}

static void ft_silent_and_servo_overload_want_a_release_for_their_fault(void** state) {
  (void)state;
  for (const char* name : {"ft_silent", "servo_overload"}) {
    const ScenarioSpec& s = *find_scenario(name);
    const bool ft = std::string(name) == "ft_silent";
    const uint32_t bit = ft ? SG_FAULT_FT_SILENT : SG_FAULT_SERVO_ERROR;
    Observation o = clean();
    o.run_exit = 1;
    o.fault_t_s = 3.0;
    // The POSIX port's bounds (JudgeOptions' defaults): a silent sensor releases 100 ms on
    // (90..130 ms), a servo error at its next status (0..3 x 3 ms + 30 ms = 39 ms).
    const double released = ft ? 3.105 : 3.004;
    add(o, released, SG_MODE_HOLD, SG_MODE_RELEASE, SG_REASON_FAULT, bit, 1 << 1);
    add(o, released + 0.5, SG_MODE_RELEASE, SG_MODE_IDLE, SG_REASON_RELEASE_DONE, bit, 1 << 1);
    o.transitions_logged = static_cast<int>(o.transitions.size());
    o.log_faults = bit;
    Verdict v = judge(s, o, opts());
    for (const Check& c : v.checks) SG_ASSERT_TRUE_MSG(c.ok, "%s %s: %s", name, c.what.c_str(), c.detail.c_str());

    Observation a = o;  // the wrong finger
    a.transitions[3].fault_fingers = a.transitions[4].fault_fingers = 1 << 0;
    assert_false(check_ok(judge(s, a, opts()), "names finger 1"));
    a = o;  // another fault besides
    a.faults_seen |= SG_FAULT_FORCE_LIMIT;
    assert_false(check_ok(judge(s, a, opts()), "no other RELEASE-class fault"));
    a = o;  // released, but by the host, not for the fault
    a.transitions[3].reason = SG_REASON_HOST_REQUEST;
    assert_false(judge(s, a, opts()).passed);
    a = o;  // the log lacks the fault
    a.log_faults = 0;
    assert_false(check_ok(judge(s, a, opts()), "fault is in the LCM log"));
    a = o;  // a release for that fault, but nothing was injected (the hand never reached HOLD)
    a.fault_t_s = -1;
    assert_false(check_ok(judge(s, a, opts()), "injected in HOLD"));
    a = o;  // released before the fault was injected
    a.fault_t_s = 3.2;
    assert_false(check_ok(judge(s, a, opts()), "after the fault was injected"));
    a = o;  // released, but later than the firmware's bound: 140 ms / 45 ms after
    a.transitions[3].t_s = ft ? 3.140 : 3.045;
    assert_false(check_ok(judge(s, a, opts()), "as soon as the firmware's bound"));
    JudgeOptions emu = opts();  // under the emulator the same delay is reported, not failed
    emu.timing_asserts = false;
    assert_true(check_ok(judge(s, a, emu), "reported, not asserted"));
    if (ft) {  // sooner than a sensor can be silent: something else released it
      a = o;
      a.transitions[3].t_s = 3.05;
      assert_false(check_ok(judge(s, a, opts()), "as soon as the firmware's bound"));
    }
  }
}

static void bridge_killed_wants_hold_kept_and_a_clean_release(void** state) {
  (void)state;
  const ScenarioSpec& s = *find_scenario("bridge_killed");
  Observation o = clean();
  o.fault_t_s = 3.0;
  o.have_after_restart = true;
  o.mode_after_restart = SG_MODE_HOLD;
  o.faults_after_restart = SG_FAULT_SETPOINT_STALE | SG_FAULT_HOST_HB_LOST;
  o.faults_seen |= o.faults_after_restart;
  o.contacts_kept_while_down = true;
  o.log_faults = o.faults_after_restart;
  o.run_exit = 1;
  finish(o, 3.8);
  Verdict v = judge(s, o, opts());
  for (const Check& c : v.checks) SG_ASSERT_TRUE_MSG(c.ok, "%s: %s", c.what.c_str(), c.detail.c_str());

  Observation a = o;  // the hand released during the outage (its 1 s bound): not the expected HOLD
  a.mode_after_restart = SG_MODE_RELEASE;
  assert_false(check_ok(judge(s, a, opts()), "kept HOLD"));
  a = o;  // only the stale bit: the heartbeat failsafe did not act within 0.6 s
  a.faults_after_restart = SG_FAULT_SETPOINT_STALE;
  assert_false(check_ok(judge(s, a, opts()), "HOST_HB_LOST"));
  a = o;
  a.contacts_kept_while_down = false;
  assert_false(check_ok(judge(s, a, opts()), "grasp held while the bridge was down"));
}

static void setpoints_stop_wants_hold_then_release_on_time(void** state) {
  (void)state;
  const ScenarioSpec& s = *find_scenario("setpoints_stop");
  Observation o = clean();
  o.transitions.pop_back();  // no HOLD by request: the host went quiet in GRASP
  o.fault_t_s = 2.0;
  o.run_exit = 1;
  add(o, 2.35, SG_MODE_GRASP, SG_MODE_HOLD, SG_REASON_SETPOINT_STALE, SG_FAULT_SETPOINT_STALE);
  add(o, 3.25, SG_MODE_HOLD, SG_MODE_RELEASE, SG_REASON_STALE_RELEASE, SG_FAULT_SETPOINT_STALE | SG_FAULT_HOST_HB_LOST);
  add(o, 3.75, SG_MODE_RELEASE, SG_MODE_IDLE, SG_REASON_RELEASE_DONE, SG_FAULT_SETPOINT_STALE | SG_FAULT_HOST_HB_LOST);
  o.transitions_logged = static_cast<int>(o.transitions.size());
  o.log_faults = SG_FAULT_SETPOINT_STALE | SG_FAULT_HOST_HB_LOST;
  o.stale_hold_after_ms = 101.2;
  o.stale_release_after_ms = 1001.0;
  Verdict v = judge(s, o, opts());
  for (const Check& c : v.checks) SG_ASSERT_TRUE_MSG(c.ok, "%s: %s", c.what.c_str(), c.detail.c_str());
  Observation a = o;
  a.stale_hold_after_ms = 250;  // e.g. HOLD only when the heartbeat went too
  assert_false(check_ok(judge(s, a, opts()), "HOLD 100 ms"));
  JudgeOptions relaxed = opts();
  relaxed.timing_asserts = false;
  assert_true(judge(s, a, relaxed).passed);
  a = o;
  a.transitions[2].reason = SG_REASON_HB_LOST;
  assert_false(check_ok(judge(s, a, relaxed), "HOLD for SETPOINT_STALE"));
  a = o;
  a.transitions[3].reason = SG_REASON_FAULT;
  a.faults_seen |= SG_FAULT_SERVO_ERROR;
  assert_false(judge(s, a, relaxed).passed);
}

// q = 1 - 0.9^3 = 0.271; 250 (1 - q) q^5 = 250 x 0.729 x 0.0014617 = 0.26639 per second.
static void can_drop_accepts_a_clean_hold_or_a_silence_release(void** state) {
  (void)state;
  SG_ASSERT_NEAR(expected_silences_per_s(0.1), 0.26639, 2e-4);
  SG_ASSERT_NEAR(expected_silences_per_s(0.0), 0.0, 0);
  const ScenarioSpec& s = *find_scenario("can_drop_10pct");
  Observation o = clean();
  o.hub_received = 10000;
  o.hub_dropped = 1010;  // 4 sigma = 4 sqrt(0.09 / 10000) = 1.2 %
  finish(o, 5.0);
  Verdict v = judge(s, o, opts());
  for (const Check& c : v.checks) SG_ASSERT_TRUE_MSG(c.ok, "%s: %s", c.what.c_str(), c.detail.c_str());
  Observation a = o;
  a.hub_dropped = 800;  // 8 %: not the 10 % asked for
  assert_false(check_ok(judge(s, a, opts()), "dropped 10 %"));
  // No fault, but one load moved the object 5 mm from where it found it (beyond the 2 mm of a
  // hold: the chain marks it not held): not "held through the loss".
  a = o;
  a.loads.back().displacement_m = 5e-3;
  a.loads.back().held = false;
  assert_false(check_ok(judge(s, a, opts()), "did not move"));
  assert_false(judge(s, a, opts()).passed);
  // The settling over the whole run (2.4 mm measured, loads and all) is not a load's motion: the
  // same criterion as nominal's "every load of the set held".
  a = o;
  a.max_displacement_m = 2.4e-3;
  assert_true(check_ok(judge(s, a, opts()), "did not move"));
  // A release for a silent sensor is the other safe outcome.
  Observation b = clean();
  b.hub_received = 10000;
  b.hub_dropped = 990;
  b.run_exit = 1;
  add(b, 3.2, SG_MODE_HOLD, SG_MODE_RELEASE, SG_REASON_FAULT, SG_FAULT_FT_SILENT, 1 << 2);
  add(b, 3.7, SG_MODE_RELEASE, SG_MODE_IDLE, SG_REASON_RELEASE_DONE, SG_FAULT_FT_SILENT, 1 << 2);
  b.transitions_logged = static_cast<int>(b.transitions.size());
  b.log_faults = SG_FAULT_FT_SILENT;
  v = judge(s, b, opts());
  for (const Check& c : v.checks) SG_ASSERT_TRUE_MSG(c.ok, "%s: %s", c.what.c_str(), c.detail.c_str());
  b.faults_seen |= SG_FAULT_FORCE_LIMIT;
  assert_false(judge(s, b, opts()).passed);
  // The RELEASE frame itself lost on the lossy bus: the periodic status shows RELEASE with
  // FT_SILENT and a counter that moved on; that is still the silence release.
  Observation l = clean();
  l.hub_received = 10000;
  l.hub_dropped = 990;
  l.run_exit = 1;
  l.transitions.clear();
  StatusEvent hold;
  hold.t_s = 1.0, hold.mode = SG_MODE_HOLD, hold.prev_mode = SG_MODE_GRASP, hold.reason = SG_REASON_HOST_REQUEST, hold.counter = 4;
  record_status(l.transitions, hold, false);
  StatusEvent periodic = hold;
  periodic.t_s = 3.25, periodic.mode = SG_MODE_RELEASE, periodic.prev_mode = SG_MODE_RELEASE, periodic.reason = SG_REASON_PERIODIC;
  periodic.counter = 5, periodic.faults = SG_FAULT_FT_SILENT, periodic.fault_fingers = 1 << 2;
  record_status(l.transitions, periodic, true);
  StatusEvent idle = periodic;
  idle.t_s = 3.7, idle.mode = SG_MODE_IDLE, idle.reason = SG_REASON_RELEASE_DONE, idle.counter = 6;
  record_status(l.transitions, idle, false);
  l.transitions_logged = 2;  // the log holds only what reached the bridge
  l.faults_seen = SG_FAULT_FT_SILENT;
  l.log_faults = SG_FAULT_FT_SILENT;
  l.final_mode = SG_MODE_IDLE;
  v = judge(s, l, opts());
  for (const Check& c : v.checks) SG_ASSERT_TRUE_MSG(c.ok, "%s: %s", c.what.c_str(), c.detail.c_str());
  // Without a RELEASE-class fault in the periodic word, an inferred RELEASE is not a fault release.
  l.transitions[1].faults = SG_FAULT_SETPOINT_STALE;
  l.faults_seen = SG_FAULT_FT_SILENT;
  assert_false(check_ok(judge(s, l, opts()), "RELEASE for FT_SILENT only"));
}

// record_status: one transition per counter, an inferred one only when the mode changed and
// the counter moved on, and a late transition frame replaces its inferred stand-in.
static void lost_transition_frames_are_inferred_from_periodic_status(void** state) {
  (void)state;
  std::vector<StatusEvent> tr;
  StatusEvent e;
  e.mode = SG_MODE_GRASP, e.prev_mode = SG_MODE_APPROACH, e.reason = SG_REASON_HOST_REQUEST, e.counter = 3;
  record_status(tr, e, false);
  record_status(tr, e, false);  // the same frame twice (the bridge re-published it)
  assert_int_equal(tr.size(), 1);
  StatusEvent p = e;
  p.reason = SG_REASON_PERIODIC, p.prev_mode = p.mode;  // periodic: prev_mode = mode (supervisor.c)
  record_status(tr, p, true);  // same mode, same counter: nothing new
  assert_int_equal(tr.size(), 1);
  p.counter = 4;
  record_status(tr, p, true);  // counter moved on but mode unchanged (e.g. FAULTS_CLEARED lost): no mode transition
  assert_int_equal(tr.size(), 1);
  p.mode = p.prev_mode = SG_MODE_HOLD, p.counter = 5;
  record_status(tr, p, true);
  assert_int_equal(tr.size(), 2);
  assert_true(tr[1].inferred);
  assert_int_equal(tr[1].prev_mode, SG_MODE_GRASP);
  assert_int_equal(tr[1].mode, SG_MODE_HOLD);
  assert_false(is_fault_release(tr[1]));
  StatusEvent late = p;
  late.reason = SG_REASON_HOST_REQUEST, late.prev_mode = SG_MODE_GRASP;
  record_status(tr, late, false);  // the transition frame arrives after all (reordered)
  assert_int_equal(tr.size(), 2);
  assert_false(tr[1].inferred);
  assert_int_equal(tr[1].reason, SG_REASON_HOST_REQUEST);
  StatusEvent rel = p;
  rel.mode = SG_MODE_RELEASE, rel.reason = SG_REASON_FAULT, rel.counter = 6;
  assert_true(is_fault_release(rel));
  rel.reason = SG_REASON_STALE_RELEASE;
  assert_false(is_fault_release(rel));
  // The RELEASE frame (counter 6) lost and the next event a refusal sent from RELEASE
  // (counter 7): the lost transition is inferred from the refusal's "from" mode.
  StatusEvent refusal = p;
  refusal.prev_mode = SG_MODE_RELEASE, refusal.mode = SG_MODE_RELEASE, refusal.reason = SG_REASON_REJECT_INVALID;
  refusal.counter = 7, refusal.faults = SG_FAULT_FT_SILENT, refusal.fault_fingers = 1;
  record_status(tr, refusal, false);
  assert_int_equal(tr.size(), 4);
  assert_true(tr[2].inferred);
  assert_int_equal(tr[2].prev_mode, SG_MODE_HOLD);
  assert_int_equal(tr[2].mode, SG_MODE_RELEASE);
  assert_int_equal(tr[2].counter, 6);
  assert_true(is_fault_release(tr[2]));
  assert_false(tr[3].inferred);
  assert_int_equal(tr[3].reason, SG_REASON_REJECT_INVALID);
}

// The limits of the fixture: 18 N; r = 0.9 (back-off from 16.2 N), 1.25 x = 22.5 N. A push of
// 0.9 x 18 = 16.2 N on a finger at 2.6 N demands 18.8 N > 18 N.
static void push_beyond_wants_force_limiting(void** state) {
  (void)state;
  const ScenarioSpec& s = *find_scenario("push_beyond");
  Observation o = clean();
  o.push_N = 16.2;
  o.push_fn_before_N = 2.6;
  o.peak_fn_meas_N[0] = 17.0;         // beyond the back-off threshold, held by the clamp
  o.force_limited_fingers = 1u << 0;  // and the hand said so
  finish(o, 5.0);
  Verdict v = judge(s, o, opts());
  for (const Check& c : v.checks) SG_ASSERT_TRUE_MSG(c.ok, "%s: %s", c.what.c_str(), c.detail.c_str());
  assert_true(v.outcome.find("clamp") != std::string::npos);
  // A disabled limiter: the same forces, no clamp reported, no FORCE_LIMIT - fails.
  Observation a = o;
  a.force_limited_fingers = 0;
  assert_false(check_ok(judge(s, a, opts()), "force limiting acted"));
  assert_false(judge(s, a, opts()).passed);
  a.faults_seen |= SG_FAULT_FORCE_LIMIT;  // the supervisor's limit acted instead
  assert_true(check_ok(judge(s, a, opts()), "force limiting acted"));
  // The clamp reported, but the force went above 1.25 x 18 = 22.5 N without FORCE_LIMIT.
  a = o;
  a.peak_fn_meas_N[0] = 23.0;
  assert_false(check_ok(judge(s, a, opts()), "force limiting acted"));
  // A push the finger bears within its limit tests nothing: 2.6 + 10 = 12.6 N < 18 N.
  a = o;
  a.push_N = 10.0;
  a.peak_fn_meas_N[0] = 12.0;
  a.force_limited_fingers = 0;
  assert_false(check_ok(judge(s, a, opts()), "the push demanded more"));
  assert_false(judge(s, a, opts()).passed);
  a = o;
  a.peak_pressure_Pa[0] = 3.0e5;
  assert_false(judge(s, a, opts()).passed);
  a = o;  // a servo fault besides: a RELEASE as well, named, not failed
  a.faults_seen |= SG_FAULT_SERVO_TIMEOUT;
  v = judge(s, a, opts());
  assert_true(v.passed);
  assert_true(v.outcome.find("SERVO_TIMEOUT") != std::string::npos);
}

// Only a failure through a stall of the machine is run again: a failed verdict with a timing
// bit, or a chain that did not start. FT_SILENT is the expected outcome of two scenarios.
static void only_timing_failures_are_retried(void** state) {
  (void)state;
  const ScenarioSpec& nominal = *find_scenario("nominal");
  const ScenarioSpec& silent = *find_scenario("ft_silent");
  const ScenarioSpec& drop = *find_scenario("can_drop_10pct");
  Observation o = clean();
  Verdict failed, passed;
  failed.passed = false;
  passed.passed = true;
  o.faults_seen = SG_FAULT_LOOP_OVERRUN;
  assert_true(failed_through_timing(nominal, failed, o, ""));
  assert_false(failed_through_timing(nominal, passed, o, ""));  // passed anyway: nothing to re-run
  o.faults_seen = SG_FAULT_FORCE_LIMIT;                         // a real fault: counts at once
  assert_false(failed_through_timing(nominal, failed, o, ""));
  assert_true(failed_through_timing(nominal, failed, o, "softgrasp-plant did not get ready"));
  o.faults_seen = SG_FAULT_FT_SILENT;
  assert_true(failed_through_timing(nominal, failed, o, ""));
  assert_false(failed_through_timing(silent, failed, o, ""));
  assert_false(failed_through_timing(drop, failed, o, ""));
  o.faults_seen = SG_FAULT_SERVO_COMM | SG_FAULT_FT_SILENT;
  assert_true(failed_through_timing(drop, failed, o, ""));
  assert_int_equal(timing_fault_bits(nominal), SG_FAULT_LOOP_OVERRUN | SG_FAULT_SERVO_TIMEOUT | SG_FAULT_SERVO_COMM | SG_FAULT_FT_SILENT);
}

static void every_scenario_is_known_by_name(void** state) {
  (void)state;
  const char* names[] = {"nominal", "ft_silent", "can_drop_10pct", "bridge_killed", "setpoints_stop", "servo_overload", "push_beyond"};
  for (const char* n : names) assert_non_null(find_scenario(n));
  assert_int_equal(static_cast<int>(all_scenarios().size()), 7);
  assert_null(find_scenario("bogus"));
  assert_true(scenario_names().find("push_beyond") != std::string::npos);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(nominal_passes_and_each_miss_fails_its_check),
      cmocka_unit_test(nominal_judges_true_peaks_against_the_predicted_ones),
      cmocka_unit_test(ft_silent_and_servo_overload_want_a_release_for_their_fault),
      cmocka_unit_test(bridge_killed_wants_hold_kept_and_a_clean_release),
      cmocka_unit_test(setpoints_stop_wants_hold_then_release_on_time),
      cmocka_unit_test(can_drop_accepts_a_clean_hold_or_a_silence_release),
      cmocka_unit_test(lost_transition_frames_are_inferred_from_periodic_status),
      cmocka_unit_test(only_timing_failures_are_retried),
      cmocka_unit_test(push_beyond_wants_force_limiting),
      cmocka_unit_test(every_scenario_is_known_by_name),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

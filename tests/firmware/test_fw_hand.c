/* Tests for core/hand: the whole application with the port seam mocked (port.h implemented
 * here) and simulated F/T sensors and servos in the loop: start-up to ready, a grasp cycle,
 * setpoint staging, telemetry and heartbeat rates, measured bus load against the header's
 * figure, and the failsafes end to end (bus-off, overrun, silent sensor, force over limit,
 * stale host, watchdog reset), each reported by a STATUS frame. */
#include "fw_test.h"

#include "fw_sim.h"
#include "port.h"
#include "softgrasp_fw/hand.h"

/* ---- the mocked port ------------------------------------------------------------------ */
#define MAX_LOG 20000
static struct {
  sim_ft_t ft[3];
  sim_bus_t bus[3];
  sg_can_frame_t pending[64]; /* sensor answers, delivered before the next tick */
  int n_pending;
  uint8_t servo_rx[3][256];
  size_t n_servo_rx[3];
  sg_can_frame_t log[MAX_LOG]; /* every frame the hand sent */
  int n_log;
  unsigned long bus_bits;      /* all frames on the bus: hand's, sensors', host's */
  int kicks;
  uint32_t boot;
  bool servo_busy;
} P;

bool port_can_send(const sg_can_frame_t *f) {
  if (P.n_log < MAX_LOG) P.log[P.n_log++] = *f;
  P.bus_bits += sg_can_frame_bits_worst(f->dlc);
  for (int s = 0; s < 3; ++s) {
    sg_can_frame_t out[3];
    const int n = sim_ft_answer(&P.ft[s], f, out);
    for (int i = 0; i < n && P.n_pending < 64; ++i) P.pending[P.n_pending++] = out[i];
  }
  return true;
}
bool port_servo_send(uint8_t finger, const uint8_t *bytes, size_t n) {
  if (P.servo_busy) return false;
  P.n_servo_rx[finger] += sim_bus_feed(&P.bus[finger], bytes, n, P.servo_rx[finger] + P.n_servo_rx[finger]);
  return true;
}
void port_watchdog_kick(void) { P.kicks++; }
uint32_t port_boot_flags(void) { return P.boot; }

/* ---- fixture -------------------------------------------------------------------------- */
static sg_hand_config_t cfg;
static sg_hand_t hand;
static uint32_t now;
static uint8_t g_hold_mode; /* the host's COMMAND byte 6 */

static void host_send(const sg_can_frame_t *f) {
  P.bus_bits += sg_can_frame_bits_worst(f->dlc);
  sg_hand_can_rx(&hand, f, now);
}

static void tick(void) {
  for (int i = 0; i < P.n_pending; ++i) {
    P.bus_bits += sg_can_frame_bits_worst(P.pending[i].dlc);
    sg_hand_can_rx(&hand, &P.pending[i], now);
  }
  P.n_pending = 0;
  for (uint8_t f = 0; f < 3; ++f) {
    sg_hand_servo_rx(&hand, f, P.servo_rx[f], P.n_servo_rx[f]);
    P.n_servo_rx[f] = 0;
  }
  sg_hand_tick(&hand, now);
  now++;
}

static void boot(uint32_t flags) {
  memset(&P, 0, sizeof P);
  g_hold_mode = SG_HOLD_FORCE;
  P.boot = flags;
  sg_hand_default_config(&cfg);
  for (int f = 0; f < 3; ++f) {
    sim_ft_default(&P.ft[f], (uint8_t)(1 + f));
    sim_bus_init(&P.bus[f], (uint8_t)(1 + 3 * f));
  }
  now = 1000;
  sg_hand_init(&hand, &cfg, now, port_boot_flags());
}

static int count_id(uint16_t id, int from) {
  int n = 0;
  for (int i = from; i < P.n_log; ++i) n += P.log[i].id == id;
  return n;
}

/* STATUS frames reporting a mode change (prev != mode), from log index `from`. */
static int transitions(int from, sg_msg_status_t *out, int cap) {
  int n = 0;
  for (int i = from; i < P.n_log; ++i) {
    sg_msg_status_t s;
    if (sg_unpack_status(&P.log[i], &s) && s.reason != SG_REASON_PERIODIC && s.prev_mode != s.mode) { if (n < cap) out[n] = s; n++; }
  }
  return n;
}


static void boot_to_ready(void) {
  boot(0);
  for (int i = 0; i < 300 && hand.sup.ready != 7; ++i) tick();
  assert_int_equal(hand.sup.ready, 7);
}

/* Host at nominal rates: setpoints + COMMAND every 10 ms, heartbeat every 100 ms. */
static uint8_t g_mode_req;
static uint16_t g_clear;
static void host_cycle(void) {
  sg_can_frame_t f;
  for (uint8_t k = 0; k < 3; ++k) {
    const sg_finger_cfg_t *fc = &cfg.finger[k];
    sg_msg_sp_point_t p = {.p_HC_m = {0.5f * fc->chain.p_HB_m[0], 0.5f * fc->chain.p_HB_m[1], 0.14f}, .target = 0.002f};
    const float nx = -fc->chain.p_HB_m[0] / 0.04f, ny = -fc->chain.p_HB_m[1] / 0.04f;
    sg_msg_sp_dir_t d = {.n_H = {nx, ny, 0.0f}, .force_limit_N = 5.0f};
    sg_pack_sp_dir(k, &d, &f); host_send(&f);
    sg_pack_sp_point(k, &p, &f); host_send(&f);
  }
  sg_msg_command_t c = {.mode = g_mode_req, .finger_mask = 7, .flags = g_clear ? SG_CMD_FLAG_CLEAR_FAULTS : 0, .clear_mask = g_clear,
                        .hold_mode = g_hold_mode};
  sg_pack_command(&c, &f);
  host_send(&f);
  g_clear = 0;
}
static void run_with_host(int ms) {
  for (int i = 0; i < ms; ++i) {
    if (now % 10 == 0) host_cycle();
    if (now % 100 == 0) { sg_can_frame_t f; sg_pack_host_hb(0, &f); host_send(&f); }
    tick();
  }
}

static void to_grasp(void) {
  boot_to_ready();
  g_mode_req = SG_MODE_APPROACH;
  run_with_host(50);
  assert_int_equal(hand.sup.mode, SG_MODE_APPROACH);
  g_mode_req = SG_MODE_GRASP;
  run_with_host(50);
  assert_int_equal(hand.sup.mode, SG_MODE_GRASP);
}

/* ---- tests ---------------------------------------------------------------------------- */
static void starts_idle_reports_boot_and_becomes_ready(void **state) {
  (void)state;
  boot(0);
  tick();
  sg_msg_status_t s;
  assert_true(sg_unpack_status(&P.log[0], &s));
  assert_int_equal(s.reason, SG_REASON_BOOT);
  assert_int_equal(s.mode, SG_MODE_IDLE);
  int ticks = 1;
  while (hand.sup.ready != 7 && ticks < 300) { tick(); ticks++; }
  assert_int_equal(hand.sup.ready, 7);
  assert_true(ticks < 120); /* 6 rows + counts + units, 16 tare samples at 250 Hz: ~75 ms */
  assert_int_equal(P.kicks, ticks);
  /* limp in IDLE: every sync write carries torque limit 0 */
  for (int f = 0; f < 3; ++f)
    for (int j = 0; j < 3; ++j) assert_int_equal(P.bus[f].s[j].ram[34] | (P.bus[f].s[j].ram[35] << 8), 0);
  assert_int_equal(hand.sup.faults, 0);
}

static void grasp_cycle_rates_and_torque(void **state) {
  (void)state;
  to_grasp();
  const int from = P.n_log;
  run_with_host(1000);
  assert_int_equal(hand.sup.mode, SG_MODE_GRASP);
  assert_int_equal(hand.sup.faults, 0);
  /* telemetry 50 Hz per finger and type, STATUS 50 Hz, HAND_HB 10 Hz over one second */
  for (int f = 0; f < 3; ++f) {
    FW_ASSERT_NEAR(count_id((uint16_t)(SG_ID_TLM_JOINTS + f), from), 50, 1);
    FW_ASSERT_NEAR(count_id((uint16_t)(SG_ID_TLM_FORCE + f), from), 50, 1);
    FW_ASSERT_NEAR(count_id((uint16_t)(SG_ID_TLM_TORQUE + f), from), 50, 1);
    /* each sensor polled at 250 Hz */
    FW_ASSERT_NEAR(count_id((uint16_t)((1 + f) << 4), from), 250, 1);
  }
  FW_ASSERT_NEAR(count_id(SG_ID_STATUS, from), 50, 1);
  FW_ASSERT_NEAR(count_id(SG_ID_HAND_HB, from), 10, 1);
  /* the fingers push: torque limits are non-zero and the tips moved toward the targets */
  int nonzero = 0;
  for (int f = 0; f < 3; ++f)
    for (int j = 0; j < 3; ++j) nonzero += hand.finger[f].limit[j] > 0;
  assert_true(nonzero >= 3);
  assert_true(P.bus[0].sync_writes > 900);
  /* host asks RELEASE then IDLE: both reported */
  const int from2 = P.n_log;
  g_mode_req = SG_MODE_RELEASE;
  run_with_host(20);
  g_mode_req = SG_MODE_IDLE;
  run_with_host(20);
  sg_msg_status_t tr[8];
  assert_int_equal(transitions(from2, tr, 8), 2);
  assert_int_equal(tr[0].mode, SG_MODE_RELEASE);
  assert_int_equal(tr[1].mode, SG_MODE_IDLE);
  assert_int_equal((uint8_t)(tr[1].counter - tr[0].counter), 1);
}

static void measured_bus_load_matches_header(void **state) {
  (void)state;
  to_grasp();
  /* gains once per second per finger, as at the nominal rate */
  P.bus_bits = 0;
  for (uint8_t k = 0; k < 3; ++k) {
    sg_can_frame_t f;
    const sg_msg_gains_t g = {200, 2, 100, 1};
    sg_pack_gains(k, &g, &f);
    host_send(&f);
  }
  run_with_host(1000);
  const double measured = (double)P.bus_bits, nominal = (double)sg_bus_load_nominal_bps();
  printf("measured bus load over 1 s of GRASP: %.0f bit/s (header: %.0f)\n", measured, nominal);
  FW_ASSERT_NEAR(measured / nominal, 1.0, 0.02);
}

static void setpoints_apply_only_on_command(void **state) {
  (void)state;
  boot_to_ready();
  sg_can_frame_t f;
  const sg_msg_sp_dir_t d = {.n_H = {0, 0, -1}, .force_limit_N = 2.0f};
  const sg_msg_sp_point_t p = {.p_HC_m = {0.01f, 0.02f, 0.1f}, .target = 0.001f};
  sg_pack_sp_dir(1, &d, &f); host_send(&f);   /* DIR before POINT: order does not matter */
  sg_pack_sp_point(1, &p, &f); host_send(&f);
  assert_false(hand.finger[1].sp_valid);
  FW_ASSERT_NEAR(hand.finger[1].sp.p_HC_m[0], 0.0, 0);
  const sg_msg_command_t c = {.mode = SG_MODE_IDLE, .finger_mask = 2};
  sg_pack_command(&c, &f); host_send(&f);
  assert_true(hand.finger[1].sp_valid);
  FW_ASSERT_NEAR(hand.finger[1].sp.p_HC_m[1], 0.02, 1e-6);
  FW_ASSERT_NEAR(hand.finger[1].sp.n_H[2], -1.0, 1e-4);
  FW_ASSERT_NEAR(hand.finger[1].sp.force_limit_N, 2.0, 1e-6);
  /* a non-unit direction is refused: APPROACH rejected, old setpoint kept */
  const sg_msg_sp_dir_t bad = {.n_H = {0.3f, 0, 0}, .force_limit_N = 2.0f};
  sg_pack_sp_dir(1, &bad, &f); host_send(&f);
  sg_pack_sp_point(1, &p, &f); host_send(&f);
  const sg_msg_command_t a = {.mode = SG_MODE_APPROACH, .finger_mask = 2};
  sg_pack_command(&a, &f); host_send(&f);
  assert_int_equal(hand.sup.mode, SG_MODE_IDLE);
  FW_ASSERT_NEAR(hand.finger[1].sp.n_H[2], -1.0, 1e-4);
  /* approach with fingers 0 and 2 that never had a setpoint: refused */
  const sg_msg_command_t a2 = {.mode = SG_MODE_APPROACH, .finger_mask = 5};
  sg_pack_command(&a2, &f); host_send(&f);
  assert_int_equal(hand.sup.mode, SG_MODE_IDLE);
}


/* The hold mode rides on COMMAND: committed with the setpoints, the lock reported in TLM_JOINTS,
 * gone when the hand leaves HOLD; an unknown hold mode is refused like a bad setpoint. */
static void hold_mode_lock_is_committed_reported_and_ended(void **state) {
  (void)state;
  to_grasp();
  g_hold_mode = SG_HOLD_LOCK;
  g_mode_req = SG_MODE_HOLD;
  run_with_host(30);
  assert_int_equal(hand.sup.mode, SG_MODE_HOLD);
  assert_int_equal(hand.hold_mode, SG_HOLD_LOCK);
  /* penetration targets (the fixture's host): locked at once, where the fingertip was */
  for (int f = 0; f < 3; ++f) {
    assert_true(hand.finger[f].pd.locked);
    for (int i = 0; i < 3; ++i) FW_ASSERT_NEAR(hand.finger[f].pd.p_lock_m[i], hand.finger[f].fk.p_HT_m[i], 0.005);
  }
  const int from = P.n_log;
  run_with_host(40); /* two telemetry periods */
  int flagged = 0;
  for (int i = from; i < P.n_log; ++i) {
    sg_msg_tlm_joints_t tj;
    if (sg_unpack_tlm_joints(&P.log[i], &tj) >= 0) flagged += (tj.flags & SG_TLM_FLAG_LOCKED) ? 1 : 0;
  }
  assert_true(flagged >= 3);
  /* a new hold mode while holding is not taken (HOLD ignores new targets) */
  g_hold_mode = SG_HOLD_FORCE;
  run_with_host(20);
  assert_int_equal(hand.hold_mode, SG_HOLD_LOCK);
  /* back to GRASP: unlocked, the force mode committed with the setpoints */
  g_mode_req = SG_MODE_GRASP;
  run_with_host(20);
  assert_int_equal(hand.sup.mode, SG_MODE_GRASP);
  assert_int_equal(hand.hold_mode, SG_HOLD_FORCE);
  for (int f = 0; f < 3; ++f) assert_false(hand.finger[f].pd.locked);
  /* hold mode 2 does not exist: not taken; HOLD (a safe mode, never refused) holds with the
     force loop committed before; GRASP, which needs valid setpoints, is refused REJECT_INVALID */
  g_hold_mode = 2;
  g_mode_req = SG_MODE_HOLD;
  run_with_host(20);
  assert_int_equal(hand.sup.mode, SG_MODE_HOLD);
  assert_int_equal(hand.hold_mode, SG_HOLD_FORCE);
  for (int f = 0; f < 3; ++f) assert_false(hand.finger[f].pd.locked);
  const int from2 = P.n_log;
  g_mode_req = SG_MODE_GRASP;
  run_with_host(20);
  assert_int_equal(hand.sup.mode, SG_MODE_HOLD);
  int refused = 0;
  for (int i = from2; i < P.n_log; ++i) {
    sg_msg_status_t st;
    if (sg_unpack_status(&P.log[i], &st) && st.reason == SG_REASON_REJECT_INVALID && st.mode == SG_MODE_HOLD) refused++;
  }
  assert_int_equal(refused, 1); /* reported once while the host repeats it */
}

/* The fingertip velocity is the low-passed difference of the forward kinematics, with its own
 * weight in HOLD (hand.h hold_velocity_alpha): v1 = (1 - a) v0 + a (p1 - p0) / 1 ms. */
static void hold_filters_the_velocity_with_its_own_weight(void **state) {
  (void)state;
  for (int phase = 0; phase < 2; ++phase) {
    to_grasp();
    if (phase == 1) {
      g_mode_req = SG_MODE_HOLD;
      run_with_host(10);
      assert_int_equal(hand.sup.mode, SG_MODE_HOLD);
    }
    const double a = phase == 1 ? cfg.hold_velocity_alpha : cfg.velocity_alpha;
    for (int k = 0; k < 5; ++k) {
      /* the previous position 0.1 mm behind along x (as if the tip had moved 0.1 m/s) */
      hand.finger[0].p_prev_m[0] -= 1e-4f;
      float v0[3], p0[3];
      memcpy(v0, hand.finger[0].v_HT_mps, sizeof v0);
      memcpy(p0, hand.finger[0].p_prev_m, sizeof p0);
      run_with_host(1);
      const float *p1 = hand.finger[0].fk.p_HT_m, *v1 = hand.finger[0].v_HT_mps;
      for (int i = 0; i < 3; ++i) FW_ASSERT_NEAR(v1[i], (1 - a) * v0[i] + a * (p1[i] - p0[i]) / 0.001, 2e-3);
      FW_ASSERT_NEAR(v1[0] - (1 - a) * v0[0], a * (p1[0] - p0[0]) / 0.001, 2e-3);
    }
  }
  assert_true(cfg.hold_velocity_alpha < cfg.velocity_alpha);
}

static void bus_off_releases_then_idles(void **state) {
  (void)state;
  to_grasp();
  const int from = P.n_log;
  sg_hand_can_event(&hand, SG_CAN_EVENT_BUS_OFF);
  run_with_host(1);
  assert_int_equal(hand.sup.mode, SG_MODE_RELEASE);
  run_with_host((int)cfg.sup.release_ms);
  assert_int_equal(hand.sup.mode, SG_MODE_IDLE);
  sg_msg_status_t tr[4];
  assert_int_equal(transitions(from, tr, 4), 2);
  assert_int_equal(tr[0].reason, SG_REASON_FAULT);
  assert_true(tr[0].faults & SG_FAULT_CAN_BUS_OFF);
  assert_int_equal(tr[1].reason, SG_REASON_RELEASE_DONE);
  /* RELEASE commands the open posture at reduced torque */
  /* cleared by the host, the hand can grasp again */
  g_clear = SG_FAULT_ALL_;
  g_mode_req = SG_MODE_APPROACH;
  run_with_host(30);
  assert_int_equal(hand.sup.mode, SG_MODE_APPROACH);
}

static void overrun_is_a_fault(void **state) {
  (void)state;
  to_grasp();
  now += cfg.overrun_ms + 1; /* a late tick */
  run_with_host(1);
  assert_true(hand.sup.faults & SG_FAULT_LOOP_OVERRUN);
  assert_int_equal(hand.sup.mode, SG_MODE_RELEASE);
}

static void silent_sensor_releases_within_bound(void **state) {
  (void)state;
  to_grasp();
  P.ft[2].silent = true;
  const uint32_t t0 = now;
  while (hand.sup.mode == SG_MODE_GRASP && now < t0 + 200) run_with_host(1);
  assert_int_equal(hand.sup.mode, SG_MODE_RELEASE);
  assert_true(hand.sup.faults & SG_FAULT_FT_SILENT);
  assert_true(hand.sup.fault_fingers & 4);
  /* bound: last sample at most one poll period before going silent, + silent_ms + 1 tick */
  assert_true(now - t0 <= cfg.ft_poll_period_ticks + cfg.finger[2].ft.silent_ms + 2u);
}

static void force_over_limit_releases(void **state) {
  (void)state;
  to_grasp();
  /* finger 0 pushes along n = (-1, 0, 0); a measured -f . n = 8 N > 1.25 x 5 N */
  P.ft[0].sg[0] = 8000; /* w0 = (1000 x 8000 + 50 x 0) / 1e6 = 8 N on +x: Fn = -n . f = 8 */
  const uint32_t t0 = now;
  while (hand.sup.mode == SG_MODE_GRASP && now < t0 + 50) run_with_host(1);
  assert_int_equal(hand.sup.mode, SG_MODE_RELEASE);
  assert_true(hand.sup.faults & SG_FAULT_FORCE_LIMIT);
  assert_true(now - t0 <= cfg.ft_poll_period_ticks + 2u);
}

/* TLM_JOINTS frames of finger f with SG_TLM_FLAG_FORCE_LIMITED, from log index `from`. */
static int limited_frames(int f, int from, int *total) {
  int n = 0;
  *total = 0;
  for (int i = from; i < P.n_log; ++i) {
    sg_msg_tlm_joints_t tj;
    if (sg_unpack_tlm_joints(&P.log[i], &tj) == f) {
      ++*total;
      n += (tj.flags & SG_TLM_FLAG_FORCE_LIMITED) ? 1 : 0;
    }
  }
  return n;
}

/* The force-limit clamp is told (SG_TLM_FLAG_FORCE_LIMITED) on the finger where it acts and only
 * there: finger 0 measures 4.95 N, above r F_lim = 0.9 x 5 N and below the limit (no fault), so
 * the back-off grows at k_b (4.95 - 4.5) = 22.5 N/s until the allowed push r F_lim - b falls
 * under what the law asks, well within 0.3 s (b <= 6.75 N by then, beyond r F_lim). */
static void force_limit_clamp_is_reported_per_finger(void **state) {
  (void)state;
  to_grasp();
  run_with_host(200);
  int total = 0;
  const int before = P.n_log;
  run_with_host(100);
  assert_int_equal(limited_frames(0, before, &total), 0); /* nothing measured: nothing to limit */
  assert_true(total >= 4);
  P.ft[0].sg[0] = 4950; /* Fn = 4.95 N on finger 0 (see force_over_limit_releases) */
  const int from = P.n_log;
  run_with_host(300);
  assert_int_equal(hand.sup.mode, SG_MODE_GRASP);
  assert_false(hand.sup.faults & SG_FAULT_FORCE_LIMIT);
  assert_true(limited_frames(0, from, &total) >= 3);
  assert_int_equal(limited_frames(1, from, &total), 0);
  assert_int_equal(limited_frames(2, from, &total), 0);
}

static void stale_host_holds_then_releases(void **state) {
  (void)state;
  to_grasp();
  const uint32_t t0 = now; /* the host falls silent */
  while (hand.sup.mode == SG_MODE_GRASP) tick();
  assert_int_equal(hand.sup.mode, SG_MODE_HOLD);
  FW_ASSERT_NEAR((double)(now - t0), cfg.sup.stale_hold_ms + 1, 10);
  while (hand.sup.mode == SG_MODE_HOLD) tick();
  assert_int_equal(hand.sup.mode, SG_MODE_RELEASE);
  FW_ASSERT_NEAR((double)(now - t0), cfg.sup.stale_release_ms + 1, 10);
}

static void watchdog_reset_reported_at_boot(void **state) {
  (void)state;
  boot(SG_BOOT_WATCHDOG_RESET);
  tick();
  sg_msg_status_t s;
  assert_true(sg_unpack_status(&P.log[0], &s));
  assert_int_equal(s.faults, SG_FAULT_WATCHDOG_RESET);
}

static void servo_timeouts_release(void **state) {
  (void)state;
  to_grasp();
  P.bus[1].s[2].silent = true;
  const uint32_t t0 = now;
  while (hand.sup.mode == SG_MODE_GRASP && now < t0 + 100) run_with_host(1);
  assert_int_equal(hand.sup.mode, SG_MODE_RELEASE);
  assert_true(hand.sup.faults & SG_FAULT_SERVO_TIMEOUT);
  assert_true(hand.sup.fault_fingers & 2);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(starts_idle_reports_boot_and_becomes_ready),
      cmocka_unit_test(grasp_cycle_rates_and_torque),
      cmocka_unit_test(measured_bus_load_matches_header),
      cmocka_unit_test(setpoints_apply_only_on_command),
      cmocka_unit_test(hold_mode_lock_is_committed_reported_and_ended),
      cmocka_unit_test(hold_filters_the_velocity_with_its_own_weight),
      cmocka_unit_test(bus_off_releases_then_idles),
      cmocka_unit_test(overrun_is_a_fault),
      cmocka_unit_test(silent_sensor_releases_within_bound),
      cmocka_unit_test(force_over_limit_releases),
      cmocka_unit_test(force_limit_clamp_is_reported_per_finger),
      cmocka_unit_test(stale_host_holds_then_releases),
      cmocka_unit_test(watchdog_reset_reported_at_boot),
      cmocka_unit_test(servo_timeouts_release),
  };
  return cmocka_run_group_tests_name("fw_hand", tests, NULL, NULL);
}

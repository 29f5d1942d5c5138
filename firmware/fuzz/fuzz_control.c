/* fuzz_control.c - the control fuzz target (fuzz_targets.h): the whole hand (hand.c: the
 * supervisor, the F/T and servo drivers, kinematics and the PD law of pd_control.c) in the loop
 * with the simulated F/T sensors and AX-12A servos of tests/firmware/fw_sim.h, which answer what
 * the hand sends as the devices do (written from the protocol text, not from the drivers). The
 * host target alone never reaches the control law: without answering devices no finger is ready
 * and every mode but IDLE is refused, so pd_control.c stayed at 0 % coverage.
 *
 * Input: byte 0 picks the start state (a snapshot taken once: IDLE with every device ready,
 * APPROACH, GRASP, HOLD with the force loop, HOLD locked); then records [ctl][dlc][8 data]:
 *   ctl 00ssssss  a host frame, then one tick; s: 0 COMMAND, 1 HOST_HB, 2 TLM_CFG, 3 + f SP_POINT,
 *                 6 + f SP_DIR, 9 + f GAINS of finger f, above: an id (s << 5 | data[7] & 0x1F)
 *   ctl 01hxkkkk  1 + k ticks of 1 ms; h: a host heartbeat first
 *   ctl 10xxxxxx  a sensor: data[0] % 3 the finger, gauge data[1] % 6 := int16 data[2..3]
 *                 (the measured wrench), status word := data[4..5] when data[1] & 0x80,
 *                 silent := data[6] & 1
 *   ctl 11rxxxxx  a servo: r: the raw bytes data[0..dlc) as its reply on finger ctl % 3 (a
 *                 corrupt or stray packet); else finger data[0] % 3, servo data[1] % 3: error
 *                 byte := data[2], silent := data[3] & 1, present position := data[4..5] when
 *                 data[3] & 2
 * At most kMaxTicks ticks per input. After every tick the invariants of the safety state machine
 * (supervisor.h) and of the control law (pd_control.h) are checked; a broken one abort()s. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz_targets.h"
#include "fw_sim.h"
#include "softgrasp_fw/hand.h"

#define CHECK(c) do { if (!(c)) abort(); } while (0)

enum { kMaxTicks = 600, kStarts = 5, kPending = 64, kServoRx = 256 };

typedef struct rig {
  sg_hand_t hand;
  sim_ft_t ft[SG_NUM_FINGERS];
  sim_bus_t bus[SG_NUM_FINGERS];
  sg_can_frame_t pending[kPending]; /* the sensors' answers, delivered before the next tick */
  int n_pending;
  uint8_t servo_rx[SG_NUM_FINGERS][kServoRx];
  size_t n_servo_rx[SG_NUM_FINGERS];
  uint32_t now_ms;
} rig_t;

static void on_can(void *ctx, const sg_can_frame_t *f) {
  rig_t *r = ctx;
  for (unsigned s = 0; s < SG_NUM_FINGERS; ++s) {
    sg_can_frame_t out[3];
    const int n = sim_ft_answer(&r->ft[s], f, out);
    for (int i = 0; i < n && r->n_pending < kPending; ++i) r->pending[r->n_pending++] = out[i];
  }
}

static void on_servo(void *ctx, uint8_t finger, const uint8_t *bytes, size_t n) {
  rig_t *r = ctx;
  uint8_t out[kServoRx];
  const size_t m = sim_bus_feed(&r->bus[finger], bytes, n, out);
  const size_t room = kServoRx - r->n_servo_rx[finger];
  const size_t k = m < room ? m : room;
  memcpy(r->servo_rx[finger] + r->n_servo_rx[finger], out, k);
  r->n_servo_rx[finger] += k;
}

static void tick(rig_t *r) {
  const sg_fuzz_sink_t sink = {on_can, on_servo, r};
  sg_fuzz_set_sink(&sink);
  for (int i = 0; i < r->n_pending; ++i) sg_hand_can_rx(&r->hand, &r->pending[i], r->now_ms);
  r->n_pending = 0;
  for (uint8_t f = 0; f < SG_NUM_FINGERS; ++f) {
    sg_hand_servo_rx(&r->hand, f, r->servo_rx[f], r->n_servo_rx[f]);
    r->n_servo_rx[f] = 0;
  }
  sg_hand_tick(&r->hand, r->now_ms);
  r->now_ms++;
  sg_fuzz_set_sink(NULL);
}

static bool active(sg_mode_t m) { return m == SG_MODE_APPROACH || m == SG_MODE_GRASP || m == SG_MODE_HOLD; }

/* pd_control.h's guarantees, derived from its equations, not from the code's arithmetic. */
static void check_control(const sg_hand_config_t *cfg, const sg_finger_t *fi) {
  const sg_pd_cfg_t *pd = &cfg->pd;
  const float lim = fi->sp.force_limit_N > 0.0f ? fi->sp.force_limit_N : 0.0f;
  const float *F = fi->pd_out.F_H_N, *n = fi->sp.n_H;
  CHECK(isfinite(F[0]) && isfinite(F[1]) && isfinite(F[2]));
  /* the back-off b in [0, F_lim]; the force-target integrator within its clamp */
  CHECK(fi->pd.backoff_N >= 0.0f && fi->pd.backoff_N <= lim);
  CHECK(fabsf(fi->pd.delta_i_m) <= pd->delta_i_max_m);
  /* the commanded push F . n never above r F_lim - b; at it exactly when the clamp acted */
  const float push = F[0] * n[0] + F[1] * n[1] + F[2] * n[2];
  const float allowed = pd->limit_soft_ratio * lim - fi->pd.backoff_N;
  const float tol = 1e-4f * (1.0f + fabsf(allowed) + pd->max_force_N);
  CHECK(push <= allowed + tol);
  if (fi->pd_out.limited) CHECK(fabsf(push - allowed) <= tol);
  else CHECK(sqrtf(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]) <= pd->max_force_N * (1.0f + 1e-5f));
  if (fi->pd.locked) CHECK(isfinite(fi->pd.p_lock_m[0]) && isfinite(fi->pd.p_lock_m[1]) && isfinite(fi->pd.p_lock_m[2]));
}

static sg_fuzz_control_stats_t last;
void sg_fuzz_control_last(sg_fuzz_control_stats_t *out) { *out = last; }

static void count(const rig_t *r) {
  const sg_hand_t *h = &r->hand;
  last.ticks++;
  last.ticks_in_mode[h->sup.mode]++;
  last.faults_seen |= h->sup.faults;
  bool limited = false, locked = false;
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    limited = limited || (h->finger[f].pd_out.limited && active(h->sup.mode));
    locked = locked || h->finger[f].pd.locked;
  }
  last.ticks_limited += limited;
  last.ticks_locked += locked;
}

static void check(const rig_t *r) {
  const sg_hand_t *h = &r->hand;
  const sg_mode_t m = h->sup.mode;
  CHECK((unsigned)m < SG_MODE_COUNT_);
  /* a RELEASE-class fault never leaves the hand in an active mode (supervisor.h) */
  if (active(m)) CHECK((h->sup.faults & SG_FAULTS_RELEASE) == 0);
  for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
    const sg_finger_t *fi = &h->finger[f];
    for (unsigned j = 0; j < SG_JOINTS_PER_FINGER; ++j) {
      CHECK(fi->limit[j] <= 1023 && fi->goal[j] <= 1023);
      if (m == SG_MODE_IDLE || !(h->finger_mask & (1u << f))) CHECK(fi->limit[j] == 0);
    }
    if (active(m) && (h->finger_mask & (1u << f))) check_control(h->cfg, fi);
  }
}

static uint16_t control_frame_id(uint8_t sel, uint8_t low) {
  switch (sel) {
    case 0: return SG_ID_COMMAND;
    case 1: return SG_ID_HOST_HB;
    case 2: return SG_ID_TLM_CFG;
    default:
      if (sel < 6) return (uint16_t)(SG_ID_SP_POINT + sel - 3);
      if (sel < 9) return (uint16_t)(SG_ID_SP_DIR + sel - 6);
      if (sel < 12) return (uint16_t)(SG_ID_GAINS + sel - 9);
      return (uint16_t)((sel << 5) | (low & 0x1F));
  }
}

/* ---- the start states ------------------------------------------------------------------ */

static void host_frame(rig_t *r, const sg_can_frame_t *f) { sg_hand_can_rx(&r->hand, f, r->now_ms); }

/* The host at its nominal rates (as test_fw_hand.c): setpoints and COMMAND every 10 ms, the
 * heartbeat every 100 ms; each fingertip aimed halfway to the palm axis, 2 mm into it. */
static void host_cycle(rig_t *r, uint8_t mode, uint8_t hold_mode) {
  const sg_hand_config_t *cfg = r->hand.cfg;
  sg_can_frame_t f;
  if (r->now_ms % 10 == 0) {
    for (uint8_t k = 0; k < SG_NUM_FINGERS; ++k) {
      const float *b = cfg->finger[k].chain.p_HB_m;
      const float rb = sqrtf(b[0] * b[0] + b[1] * b[1]);
      const sg_msg_sp_point_t p = {.p_HC_m = {0.5f * b[0], 0.5f * b[1], 0.14f}, .target = 0.002f};
      const sg_msg_sp_dir_t d = {.n_H = {-b[0] / rb, -b[1] / rb, 0.0f}, .force_limit_N = 5.0f};
      sg_pack_sp_dir(k, &d, &f); host_frame(r, &f);
      sg_pack_sp_point(k, &p, &f); host_frame(r, &f);
    }
    const sg_msg_command_t c = {.mode = mode, .finger_mask = 7, .hold_mode = hold_mode};
    sg_pack_command(&c, &f); host_frame(r, &f);
  }
  if (r->now_ms % 100 == 0) { sg_pack_host_hb(0, &f); host_frame(r, &f); }
  tick(r);
}

static const rig_t *start_state(int k) {
  static rig_t snap[kStarts];
  static sg_hand_config_t cfg;
  static bool made;
  if (!made) {
    rig_t *r = &snap[0];
    memset(r, 0, sizeof *r);
    sg_hand_default_config(&cfg);
    for (unsigned f = 0; f < SG_NUM_FINGERS; ++f) {
      sim_ft_default(&r->ft[f], cfg.finger[f].ft.base_id);
      sim_bus_init(&r->bus[f], cfg.finger[f].bus.ids[0]);
    }
    r->now_ms = 1000;
    sg_hand_init(&r->hand, &cfg, r->now_ms, 0);
    for (int i = 0; i < 300 && r->hand.sup.ready != 7; ++i) host_cycle(r, SG_MODE_IDLE, SG_HOLD_FORCE);
    CHECK(r->hand.sup.ready == 7);
    static const uint8_t mode[kStarts] = {SG_MODE_IDLE, SG_MODE_APPROACH, SG_MODE_GRASP, SG_MODE_HOLD, SG_MODE_HOLD};
    for (int s = 1; s < kStarts; ++s) {
      snap[s] = s == 4 ? snap[2] : snap[s - 1];
      const uint8_t hold_mode = s == 4 ? SG_HOLD_LOCK : SG_HOLD_FORCE;
      if (s >= 3) snap[s].ft[0].sg[0] = 2000; /* finger 0 in contact: w0 = 2 N along +x */
      for (int i = 0; i < 60; ++i) host_cycle(&snap[s], mode[s], hold_mode);
      CHECK(snap[s].hand.sup.mode == mode[s]);
    }
    made = true;
  }
  return &snap[k % kStarts];
}

/* ---- the target ------------------------------------------------------------------------ */

int sg_fuzz_control(const uint8_t *data, size_t n) {
  static rig_t r;
  r = *start_state(n ? data[0] : 0);
  memset(&last, 0, sizeof last);
  if (n) { data++; n--; }
  int ticks = 0;
  while (n >= 2 && ticks < kMaxTicks) {
    const uint8_t ctl = data[0];
    sg_can_frame_t f = {.dlc = (uint8_t)(data[1] & 0x0F)};
    const size_t k = n - 2 < 8 ? n - 2 : 8;
    memcpy(f.data, data + 2, k);
    data += 2 + k; n -= 2 + k;
    int run = 0;
    switch (ctl >> 6) {
      case 0:
        f.id = control_frame_id(ctl & 0x3F, f.data[7]);
        host_frame(&r, &f);
        run = 1;
        break;
      case 1:
        if (ctl & 0x20) { sg_pack_host_hb(0, &f); host_frame(&r, &f); }
        run = 1 + (ctl & 0x0F);
        break;
      case 2: {
        sim_ft_t *s = &r.ft[f.data[0] % SG_NUM_FINGERS];
        s->sg[f.data[1] % 6] = (int16_t)((f.data[2] << 8) | f.data[3]);
        if (f.data[1] & 0x80) s->status = (uint16_t)((f.data[4] << 8) | f.data[5]);
        s->silent = f.data[6] & 1;
        break;
      }
      default:
        if (ctl & 0x20) {
          sg_hand_servo_rx(&r.hand, (uint8_t)(ctl % SG_NUM_FINGERS), f.data, f.dlc <= 8 ? f.dlc : 8);
        } else {
          sim_servo_t *s = &r.bus[f.data[0] % SG_NUM_FINGERS].s[f.data[1] % 3];
          s->error = f.data[2];
          s->silent = f.data[3] & 1;
          if (f.data[3] & 2) { s->ram[36] = f.data[4]; s->ram[37] = f.data[5]; }
        }
        run = 1;
        break;
    }
    for (int i = 0; i < run && ticks < kMaxTicks; ++i, ++ticks) {
      tick(&r);
      check(&r);
      count(&r);
    }
  }
  return 0;
}

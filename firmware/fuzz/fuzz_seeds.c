/* fuzz_seeds.c - the structured seeds of fuzz_seeds.h. The record layouts are those of
 * fuzz_targets.c ([ctl][dlc][8 data]) and fuzz_control.c (a start byte, then records). */
#include "fuzz_seeds.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "softgrasp_fw/dynamixel.h"
#include "softgrasp_fw/hand.h"
#include "softgrasp_fw/hand_protocol.h"

typedef struct seed {
  uint8_t *b;
  size_t cap, n;
} seed_t;

static void put(seed_t *s, const void *bytes, size_t k) {
  if (s->n + k > s->cap) return;  /* a seed that does not fit ends there */
  memcpy(s->b + s->n, bytes, k);
  s->n += k;
}

/* frame record: [ctl][dlc][8 data] */
static void rec(seed_t *s, uint8_t ctl, const sg_can_frame_t *f) {
  uint8_t r[10] = {ctl, f->dlc};
  memcpy(r + 2, f->data, 8);
  put(s, r, sizeof r);
}

size_t sg_seed_ft_sensor(uint8_t *b, size_t cap) {
  seed_t s = {b, cap, 0};
  sg_can_frame_t f = {.dlc = 8};
  /* the start-up: 6 calibration rows of 3 frames (1.0f each), counts per unit, units ... */
  for (int axis = 0; axis < 6; ++axis)
    for (int k = 0; k < 3; ++k) { memset(f.data, 0, 8); f.data[0] = 0x3F; f.data[1] = 0x80; rec(&s, (uint8_t)(0x40 | (2 + k)), &f); }
  f.dlc = 8; memset(f.data, 0, 8); f.data[3] = 100; f.data[7] = 10; rec(&s, 0x47, &f);
  f.dlc = 2; f.data[0] = 2; f.data[1] = 3; rec(&s, 0x48, &f);
  /* ... then samples (one with a status bit set) through the tare into RUN */
  for (int k = 0; k < 8; ++k) {
    f.dlc = 8; memset(f.data, (uint8_t)k, 8); f.data[0] = (k == 5) ? 0x40 : 0; rec(&s, 0x40, &f);
    f.dlc = 6; rec(&s, 0x01, &f);
  }
  return s.n;
}

size_t sg_seed_dynamixel(uint8_t *b, size_t cap) {
  seed_t s = {b, cap, 0};
  const uint8_t pos[6] = {0x00, 0x02, 0, 0, 0x10, 0x04};
  for (int k = 0; k < 12; ++k) {
    uint8_t p[SG_DXL_MAX_PACKET];
    const size_t m = sg_dxl_build(p, sizeof p, (uint8_t)(1 + k % 3), (uint8_t)(k % 5 == 0 ? SG_DXL_ERR_OVERLOAD : 0), pos, (k < 6) ? 0 : 6);
    put(&s, p, m);
  }
  return s.n;
}

size_t sg_seed_slcan(uint8_t *b, size_t cap) {
  seed_t s = {b, cap, 0};
  static const char lines[] = "t1008020701000000000000\rt0128000000000000000\rt0216010203040506\rT12345678100\rt7FF0\r";
  put(&s, lines, sizeof lines - 1);
  return s.n;
}

size_t sg_seed_host(uint8_t *b, size_t cap) {
  seed_t s = {b, cap, 0};
  sg_can_frame_t f;
  for (int step = 0; step < 4; ++step) {
    for (uint8_t k = 0; k < 3; ++k) {
      const sg_msg_sp_point_t p = {.p_HC_m = {0.01f, 0.0f, 0.14f}, .target = 0.002f};
      const sg_msg_sp_dir_t d = {.n_H = {-1, 0, 0}, .force_limit_N = 5};
      sg_pack_sp_point(k, &p, &f); rec(&s, (uint8_t)(k == 0 ? 3 : (k == 2 ? 6 : 3)), &f);
      sg_pack_sp_dir(k, &d, &f); rec(&s, (uint8_t)(k == 1 ? 7 : 4), &f);
    }
    const sg_msg_command_t c = {.mode = (uint8_t)(step == 0 ? SG_MODE_IDLE : step), .finger_mask = 7,
                                .flags = SG_CMD_FLAG_CLEAR_FAULTS, .clear_mask = 0xFFFF};
    sg_pack_command(&c, &f); rec(&s, 0x40 | 0x05, &f);
    sg_pack_host_hb(1, &f); rec(&s, 0x41, &f);
  }
  return s.n;
}

/* ---- the control target (fuzz_control.c) ------------------------------------------------- */

/* the control target's records */
static void c_host(seed_t *s, uint8_t sel, const sg_can_frame_t *f) { rec(s, (uint8_t)(sel & 0x3F), f); }
static void c_ticks(seed_t *s, int k, bool hb) {
  const sg_can_frame_t none = {0};
  for (; k > 0; k -= 16) rec(s, (uint8_t)(0x40 | (hb ? 0x20 : 0) | ((k > 16 ? 16 : k) - 1)), &none);
}
static void c_sensor(seed_t *s, uint8_t finger, uint8_t gauge, int16_t value, bool silent) {
  const sg_can_frame_t f = {.dlc = 8, .data = {finger, gauge, (uint8_t)((uint16_t)value >> 8), (uint8_t)value, 0, 0, silent}};
  rec(s, 0x80, &f);
}
static void c_servo_error(seed_t *s, uint8_t finger, uint8_t servo, uint8_t error) {
  const sg_can_frame_t f = {.dlc = 8, .data = {finger, servo, error, 0}};
  rec(s, 0xC0, &f);
}
static void c_setpoints(seed_t *s, bool force_target, float target, float limit_N) {
  sg_hand_config_t cfg;
  sg_hand_default_config(&cfg);
  for (uint8_t k = 0; k < SG_NUM_FINGERS; ++k) {
    const float *p = cfg.finger[k].chain.p_HB_m;
    const float r = sqrtf(p[0] * p[0] + p[1] * p[1]);  /* n: from the base toward the palm axis */
    const sg_msg_sp_point_t pt = {.p_HC_m = {0.5f * p[0], 0.5f * p[1], 0.14f}, .target_is_force = force_target, .target = target};
    const sg_msg_sp_dir_t d = {.n_H = {-p[0] / r, -p[1] / r, 0.0f}, .force_limit_N = limit_N};
    sg_can_frame_t f;
    sg_pack_sp_point(k, &pt, &f); c_host(s, (uint8_t)(3 + k), &f);
    sg_pack_sp_dir(k, &d, &f); c_host(s, (uint8_t)(6 + k), &f);
  }
}
/* COMMAND every 10 ms (the host's rate: stale after 100 ms), a heartbeat with every other one */
static void c_mode(seed_t *s, uint8_t mode, uint8_t hold_mode, int ms) {
  for (int t = 0; t < ms; t += 10) {
    const sg_msg_command_t c = {.mode = mode, .finger_mask = 7, .hold_mode = hold_mode,
                                .flags = mode == SG_MODE_IDLE ? SG_CMD_FLAG_CLEAR_FAULTS : 0, .clear_mask = 0xFFFF};
    sg_can_frame_t f;
    sg_pack_command(&c, &f);
    c_host(s, 0, &f);
    c_ticks(s, 9, (t / 10) % 2 == 0);
  }
}

size_t sg_seed_control(uint8_t *b, size_t cap, int variant) {
  seed_t s = {b, cap, 0};
  static const uint8_t start[SG_SEED_CONTROL_VARIANTS] = {0, 2, 4, 3};  /* fuzz_control.c's start states */
  const uint8_t v = start[variant % SG_SEED_CONTROL_VARIANTS];
  put(&s, &v, 1);
  switch (variant % SG_SEED_CONTROL_VARIANTS) {
    case 0: /* a whole grasp from IDLE: approach, grasp, contact, hold, a push over the limit */
      c_setpoints(&s, false, 0.002f, 5.0f);
      c_mode(&s, SG_MODE_APPROACH, SG_HOLD_FORCE, 50);
      c_mode(&s, SG_MODE_GRASP, SG_HOLD_FORCE, 50);
      for (uint8_t k = 0; k < SG_NUM_FINGERS; ++k) c_sensor(&s, k, 0, 2500, false);  /* 2.5 N each */
      c_mode(&s, SG_MODE_GRASP, SG_HOLD_FORCE, 30);
      c_mode(&s, SG_MODE_HOLD, SG_HOLD_FORCE, 40);
      c_sensor(&s, 0, 0, 7000, false);  /* 7 N on finger 0: over its 5 N limit x 1.25 */
      c_mode(&s, SG_MODE_HOLD, SG_HOLD_FORCE, 40);
      c_mode(&s, SG_MODE_RELEASE, SG_HOLD_FORCE, 20);
      c_mode(&s, SG_MODE_IDLE, SG_HOLD_FORCE, 20);
      break;
    case 1: /* GRASP on a force target beyond a low limit (3 N on 0.8 N): the law asks more than
               r F_lim, the clamp acts; the measured force through the back-off threshold
               (b grows), below it again (b unwinds), then over 1.25 x the limit */
      c_setpoints(&s, true, 3.0f, 0.8f);
      c_mode(&s, SG_MODE_GRASP, SG_HOLD_FORCE, 30);
      c_sensor(&s, 0, 0, 500, false);  /* ~0.47 N */
      c_mode(&s, SG_MODE_GRASP, SG_HOLD_FORCE, 40);
      c_sensor(&s, 0, 0, 800, false);  /* ~0.75 N: above r F_lim = 0.72 N, under the limit */
      c_mode(&s, SG_MODE_GRASP, SG_HOLD_FORCE, 60);
      c_sensor(&s, 0, 0, 300, false);
      c_mode(&s, SG_MODE_GRASP, SG_HOLD_FORCE, 40);
      c_sensor(&s, 1, 0, 1300, false); /* ~1.2 N on finger 1: FORCE_LIMIT */
      c_mode(&s, SG_MODE_GRASP, SG_HOLD_FORCE, 30);
      break;
    case 2: /* HOLD locked: a push across and along n, then a servo reports overload */
      c_mode(&s, SG_MODE_HOLD, SG_HOLD_LOCK, 40);
      c_sensor(&s, 1, 0, 4000, false);
      c_sensor(&s, 1, 1, -2000, false);
      c_mode(&s, SG_MODE_HOLD, SG_HOLD_LOCK, 60);
      c_servo_error(&s, 2, 1, SG_DXL_ERR_OVERLOAD);
      c_mode(&s, SG_MODE_HOLD, SG_HOLD_LOCK, 30);
      break;
    default: /* HOLD on the force loop: a corrupt servo reply, then finger 1's sensor goes silent */
      c_mode(&s, SG_MODE_HOLD, SG_HOLD_FORCE, 30);
      {
        const sg_can_frame_t raw = {.dlc = 8, .data = {0xFF, 0xFF, 0x04, 0x04, 0x00, 0x00, 0x02, 0xF5}};
        rec(&s, 0xE0, &raw);
      }
      c_mode(&s, SG_MODE_HOLD, SG_HOLD_FORCE, 30);
      c_sensor(&s, 1, 0, 2000, true);
      c_mode(&s, SG_MODE_HOLD, SG_HOLD_FORCE, 120);
      break;
  }
  return s.n;
}

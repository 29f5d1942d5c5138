/* ft_sensor.c - NETCANOEM-style F/T sensor driver; protocol summary in ft_sensor.h. */
#include "softgrasp_fw/ft_sensor.h"

#include <math.h>
#include <string.h>

static float be_float(const uint8_t *p) {
  const uint32_t u = sg_be32(p);
  float f;
  memcpy(&f, &u, sizeof f);
  return f;
}

static void enter(sg_ft_t *ft, sg_ft_phase_t ph, uint32_t now_ms) {
  ft->phase = ph;
  ft->phase_ms = now_ms;
  ft->pending = false;
  ft->axis = 0;
  ft->part_mask = 0;
  ft->cal_pass = 0;
  ft->tries = 0;
  ft->holdoff_ms = 0;
  ft->row_bad = false;
  ft->data_mask = 0;
  ft->tare_n = 0;
  memset(ft->tare_acc, 0, sizeof ft->tare_acc);
}

void sg_ft_init(sg_ft_t *ft, uint32_t now_ms) {
  memset(ft, 0, sizeof *ft);
  ft->last_heard_ms = now_ms;
  enter(ft, SG_FT_CAL_ROWS, now_ms);
}

void sg_ft_tare(sg_ft_t *ft, uint32_t now_ms) {
  if (ft->phase == SG_FT_RUN) enter(ft, SG_FT_TARE, now_ms);
}

bool sg_ft_is_silent(const sg_ft_t *ft, const sg_ft_cfg_t *cfg, uint32_t now_ms) {
  if (ft->phase == SG_FT_RESET || ft->phase == SG_FT_RESET_WAIT || ft->phase == SG_FT_FAILED) return false;
  return (uint32_t)(now_ms - ft->last_heard_ms) > cfg->silent_ms;
}

void sg_ft_apply_calibration(const float M[6][6], uint32_t cpf, uint32_t cpt, const int16_t sg[6], float w[6]) {
  for (int r = 0; r < 6; ++r) {
    float acc = 0.0f;
    for (int c = 0; c < 6; ++c) acc += M[r][c] * (float)sg[c];
    const uint32_t cpu = r < 3 ? cpf : cpt;
    w[r] = cpu ? acc / (float)cpu : 0.0f;
  }
}

/* The present start-up step's answer timeout: doubles with each re-send (ft_sensor.h). */
static uint32_t step_timeout_ms(const sg_ft_t *ft, const sg_ft_cfg_t *cfg) {
  const unsigned shift = ft->tries > 1u ? (ft->tries - 1u < SG_FT_MAX_TIMEOUT_SHIFT ? ft->tries - 1u : SG_FT_MAX_TIMEOUT_SHIFT) : 0u;
  return (uint32_t)cfg->response_timeout_ms << shift;
}

/* A start-up step is answered: if it needed a re-send, an answer to the earlier request may
 * still be on its way, and the next step's request waits it out. */
static void step_done(sg_ft_t *ft, const sg_ft_cfg_t *cfg) {
  ft->pending = false;
  ft->holdoff_ms = ft->tries > 1u ? (uint16_t)step_timeout_ms(ft, cfg) : 0u;
  ft->tries = 0;
}

static void request(sg_ft_t *ft, const sg_ft_cfg_t *cfg, uint8_t op, uint32_t now_ms, sg_can_frame_t *out) {
  out->id = sg_ft_id(cfg->base_id, op);
  out->dlc = 0;
  memset(out->data, 0, sizeof out->data);
  ft->pending = true;
  ft->request_ms = now_ms;
}

bool sg_ft_poll(sg_ft_t *ft, const sg_ft_cfg_t *cfg, uint32_t now_ms, sg_can_frame_t *out) {
  switch (ft->phase) {
    case SG_FT_RUN:
    case SG_FT_TARE:
      if (ft->pending) ft->n_missed++;
      ft->data_mask = 0;
      request(ft, cfg, SG_FT_OP_DATA_A, now_ms, out);
      return true;
    case SG_FT_RESET:
      request(ft, cfg, SG_FT_OP_RESET, now_ms, out);
      ft->n_resets++;
      enter(ft, SG_FT_RESET_WAIT, now_ms);
      return true;
    case SG_FT_RESET_WAIT:
      if ((uint32_t)(now_ms - ft->phase_ms) >= cfg->reset_wait_ms) {
        ft->last_heard_ms = now_ms; /* the silence bound restarts after the reset */
        enter(ft, SG_FT_CAL_ROWS, now_ms);
      }
      return false;
    case SG_FT_FAILED:
      return false;
    case SG_FT_CAL_ROWS:
    case SG_FT_COUNTS:
    case SG_FT_UNITS:
      if (ft->pending && (uint32_t)(now_ms - ft->request_ms) < step_timeout_ms(ft, cfg)) return false;
      if (!ft->pending && ft->holdoff_ms && (uint32_t)(now_ms - ft->request_ms) < ft->holdoff_ms) return false;
      ft->holdoff_ms = 0;
      if (ft->pending) ft->n_retries++;
      if (ft->tries < UINT8_MAX) ft->tries++;
      if (ft->phase == SG_FT_CAL_ROWS) {
        request(ft, cfg, SG_FT_OP_CAL_ROW, now_ms, out);
        out->dlc = 1;
        out->data[0] = ft->axis;
        ft->part_mask = 0;
        ft->row_bad = false;
      } else {
        request(ft, cfg, ft->phase == SG_FT_COUNTS ? SG_FT_OP_COUNTS : SG_FT_OP_UNITS, now_ms, out);
      }
      return true;
  }
  return false;
}

static void on_sample(sg_ft_t *ft, const sg_ft_cfg_t *cfg, uint32_t now_ms) {
  ft->pending = false;
  ft->last_heard_ms = now_ms;
  if (ft->status & SG_FT_STATUS_CAN_ERROR) { /* bit 14, CAN bus error: reset (0xC) */
    ft->faults |= SG_FAULT_FT_CAN_RESET;
    enter(ft, SG_FT_RESET, now_ms);
    return;
  }
  /* bit 15 without bit 0 or 14 to explain it: an error this driver has no specific action for */
  const bool unexplained = (ft->status & SG_FT_STATUS_ANY_ERROR) && !(ft->status & SG_FT_STATUS_WATCHDOG);
  if ((ft->status & SG_FT_STATUS_FAULTS) || unexplained) {
    ft->faults |= SG_FAULT_FT_ERROR;
    return;
  }
  if (ft->status & SG_FT_STATUS_WATCHDOG) { /* the sensor restarted: its RAM state is gone */
    enter(ft, SG_FT_CAL_ROWS, now_ms);
    return;
  }
  float w[6];
  sg_ft_apply_calibration(ft->M, ft->counts_per_force, ft->counts_per_torque, ft->sg, w);
  ft->n_samples++;
  if (ft->phase == SG_FT_TARE) {
    for (int i = 0; i < 6; ++i) ft->tare_acc[i] += w[i];
    const uint8_t want = cfg->tare_samples ? cfg->tare_samples : 1;
    if (++ft->tare_n >= want) {
      for (int i = 0; i < 6; ++i) ft->bias[i] = ft->tare_acc[i] / (float)ft->tare_n;
      ft->tared = true;
      enter(ft, SG_FT_RUN, now_ms);
      for (int i = 0; i < 6; ++i) ft->wrench_S[i] = w[i] - ft->bias[i];
      ft->fresh = true;
    }
    return;
  }
  for (int i = 0; i < 6; ++i) ft->wrench_S[i] = w[i] - ft->bias[i];
  ft->fresh = true;
}

static void fail_config(sg_ft_t *ft, uint32_t now_ms) {
  ft->faults |= SG_FAULT_CONFIG;
  enter(ft, SG_FT_FAILED, now_ms);
}

bool sg_ft_on_frame(sg_ft_t *ft, const sg_ft_cfg_t *cfg, const sg_can_frame_t *f, uint32_t now_ms) {
  if ((f->id >> 4) != cfg->base_id || f->id > 0x7FFu) return false;
  const uint8_t op = (uint8_t)(f->id & 0xFu);
  const uint8_t *d = f->data;
  switch (op) {
    case SG_FT_OP_DATA_A:
      if (f->dlc == 0) return true; /* a request on the bus (ours or another node's) */
      if (f->dlc != 8) { ft->n_malformed++; return true; }
      if (!ft->pending || (ft->phase != SG_FT_RUN && ft->phase != SG_FT_TARE)) { ft->n_unexpected++; return true; }
      ft->status = sg_be16(d);
      ft->sg[0] = (int16_t)sg_be16(d + 2); ft->sg[2] = (int16_t)sg_be16(d + 4); ft->sg[4] = (int16_t)sg_be16(d + 6);
      ft->data_mask |= 1u;
      break;
    case SG_FT_OP_DATA_B:
      if (f->dlc != 6) { ft->n_malformed++; return true; }
      if (!ft->pending || (ft->phase != SG_FT_RUN && ft->phase != SG_FT_TARE)) { ft->n_unexpected++; return true; }
      ft->sg[1] = (int16_t)sg_be16(d); ft->sg[3] = (int16_t)sg_be16(d + 2); ft->sg[5] = (int16_t)sg_be16(d + 4);
      ft->data_mask |= 2u;
      break;
    case SG_FT_OP_CAL_ROW:
    case SG_FT_OP_CAL_ROW + 1:
    case SG_FT_OP_CAL_ROW + 2: {
      if (op == SG_FT_OP_CAL_ROW && f->dlc == 1) return true; /* the request */
      if (f->dlc != 8) { ft->n_malformed++; return true; }
      if (ft->phase != SG_FT_CAL_ROWS || !ft->pending) { ft->n_unexpected++; return true; }
      const unsigned k = op - SG_FT_OP_CAL_ROW;
      const float a = be_float(d), b = be_float(d + 4);
      if (!isfinite(a) || !isfinite(b)) { fail_config(ft, now_ms); return true; }
      if (ft->cal_pass == 0) {
        ft->M[ft->axis][2 * k] = a;
        ft->M[ft->axis][2 * k + 1] = b;
      } else if (memcmp(&ft->M[ft->axis][2 * k], &a, sizeof a) || memcmp(&ft->M[ft->axis][2 * k + 1], &b, sizeof b)) {
        ft->row_bad = true; /* bitwise: the sensor sends the same floats every time */
      }
      ft->part_mask |= (uint8_t)(1u << k);
      ft->last_heard_ms = now_ms;
      if (ft->part_mask == 7u) {
        ft->part_mask = 0;
        step_done(ft, cfg);
        if (ft->row_bad) { /* a row was taken for another: read the matrix again */
          ft->row_bad = false;
          if (++ft->n_cal_mismatch >= SG_FT_MAX_CAL_MISMATCH) { fail_config(ft, now_ms); return true; }
          if (ft->holdoff_ms < cfg->response_timeout_ms) ft->holdoff_ms = cfg->response_timeout_ms;
          ft->cal_pass = 0;
          ft->axis = 0;
        } else if (++ft->axis >= 6) {
          ft->axis = 0;
          if (ft->cal_pass++ == 1) {
            const uint16_t h = ft->holdoff_ms;
            enter(ft, SG_FT_COUNTS, now_ms);
            ft->holdoff_ms = h;
          }
        }
      }
      return true;
    }
    case SG_FT_OP_COUNTS:
      if (f->dlc == 0) return true;
      if (f->dlc != 8) { ft->n_malformed++; return true; }
      if (ft->phase != SG_FT_COUNTS || !ft->pending) { ft->n_unexpected++; return true; }
      ft->counts_per_force = sg_be32(d);
      ft->counts_per_torque = sg_be32(d + 4);
      ft->last_heard_ms = now_ms;
      if (ft->counts_per_force == 0 || ft->counts_per_torque == 0) fail_config(ft, now_ms);
      else enter(ft, SG_FT_UNITS, now_ms);
      return true; /* a late second answer is another opcode than the next step's: harmless */
    case SG_FT_OP_UNITS:
      if (f->dlc == 0) return true;
      if (f->dlc != 2) { ft->n_malformed++; return true; }
      if (ft->phase != SG_FT_UNITS || !ft->pending) { ft->n_unexpected++; return true; }
      ft->last_heard_ms = now_ms;
      if (d[0] != SG_FT_UNIT_FORCE_N || d[1] != SG_FT_UNIT_TORQUE_NM) fail_config(ft, now_ms);
      else enter(ft, ft->tared ? SG_FT_RUN : SG_FT_TARE, now_ms); /* a re-init keeps the tare */
      return true;
    default:
      return true; /* other opcodes: not used by this driver */
  }
  if (ft->data_mask == 3u) on_sample(ft, cfg, now_ms);
  return true;
}

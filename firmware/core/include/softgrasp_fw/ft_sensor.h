/* ft_sensor.h - 6-axis force/torque sensor on CAN, ATI NETCANOEM-style protocol
 * (the frames of ATI's NETCANOEM CAN interface, as below).
 *
 * Frames: 11-bit ID = (base_id << 4) | opcode, payloads big-endian.
 *   0x0 request (DLC 0) -> ID|0x0: status u16, SG0, SG2, SG4 (int16)  and  ID|0x1: SG1, SG3, SG5
 *   0x2 + axis byte     -> ID|0x2, ID|0x3, ID|0x4: two float32 each = row `axis` of the 6x6
 *                          calibration matrix M
 *   0x7                 -> counts-per-force u32, counts-per-torque u32 (read, never hard-coded)
 *   0x8                 -> force unit, torque unit (must be 2 = N, 3 = N*m)
 *   0xC                 reset
 * Wrench (sensor frame S): w = M * SG; forces / counts-per-force, torques / counts-per-torque;
 * minus the tare bias (mean of cfg.tare_samples samples taken at start-up or on request).
 * Status bits acted on: 14 (CAN bus error) -> reset (0xC), wait, re-read calibration (tare kept);
 * 0 (sensor watchdog reset) -> re-read calibration; 1-8, 11, 12, or 15 alone -> sample
 * discarded, FT_ERROR.
 * Start-up: calibration rows 0..5, the same rows again as a check, counts, units, tare, then
 * RUN. Every start-up request is answered within its timeout or re-sent; the timeout starts at
 * cfg.response_timeout_ms and doubles with each re-send (up to 8x). A row answer carries no row
 * index, so the late answer to a re-sent request would be taken for the next row: after a step
 * that needed a re-send the next request waits out the timeout (answers meanwhile are dropped),
 * and the check pass catches what still slips through (a mismatch re-reads the matrix;
 * SG_FT_MAX_CAL_MISMATCH of them fail the sensor as a bad configuration).
 * A sensor is silent when no valid answer (RUN: no
 * complete sample) arrived for cfg.silent_ms: sg_ft_is_silent(), detection bound silent_ms + 1 tick.
 * The two data frames may arrive in either order; a request left incomplete when the next one
 * is due counts as missed. Frames with a wrong DLC count as malformed and change nothing.
 */
#ifndef SOFTGRASP_FW_FT_SENSOR_H
#define SOFTGRASP_FW_FT_SENSOR_H

#include <stdbool.h>
#include <stdint.h>

#include "softgrasp_fw/hand_protocol.h"

#define SG_FT_OP_DATA_A 0x0u
#define SG_FT_OP_DATA_B 0x1u
#define SG_FT_OP_CAL_ROW 0x2u /* responses on 0x2, 0x3, 0x4 */
#define SG_FT_OP_SERIAL 0x5u
#define SG_FT_OP_SELECT_CAL 0x6u
#define SG_FT_OP_COUNTS 0x7u
#define SG_FT_OP_UNITS 0x8u
#define SG_FT_OP_DIAG_ADC 0x9u
#define SG_FT_OP_RESET 0xCu
#define SG_FT_OP_SET_BASE 0xDu
#define SG_FT_OP_SET_BAUD 0xEu
#define SG_FT_OP_VERSION 0xFu

#define SG_FT_STATUS_WATCHDOG (1u << 0)
#define SG_FT_STATUS_FAULTS 0x19FEu  /* bits 1-8 (ADC/DAC, ground, supply, cal, EEPROM, config), 11, 12 */
#define SG_FT_STATUS_CAN_ERROR (1u << 14)
#define SG_FT_STATUS_ANY_ERROR (1u << 15)
#define SG_FT_UNIT_FORCE_N 2u
#define SG_FT_UNIT_TORQUE_NM 3u
#define SG_FT_MAX_CAL_MISMATCH 8u   /* check-pass mismatches before the sensor is failed */
#define SG_FT_MAX_TIMEOUT_SHIFT 3u  /* the start-up timeout doubles up to 2^3 x the configured one */

typedef struct sg_ft_cfg {
  uint8_t base_id;              /**< 0..0x7F: IDs (base_id << 4) | op */
  uint16_t response_timeout_ms; /**< start-up request re-sent after this [ms] */
  uint16_t silent_ms;           /**< no valid answer for this long = silent [ms] */
  uint16_t reset_wait_ms;       /**< after a reset (0xC), before re-reading calibration [ms] */
  uint8_t tare_samples;         /**< samples averaged into the tare bias (1..255) */
} sg_ft_cfg_t;

typedef enum sg_ft_phase {
  SG_FT_CAL_ROWS = 0, SG_FT_COUNTS, SG_FT_UNITS, SG_FT_TARE, SG_FT_RUN, SG_FT_RESET, SG_FT_RESET_WAIT,
  SG_FT_FAILED  /**< configuration invalid (units, zero counts, non-finite matrix): stays here */
} sg_ft_phase_t;

typedef struct sg_ft {
  sg_ft_phase_t phase;
  uint8_t axis, part_mask;     /**< calibration row being read, parts received (bit k: ID|2+k) */
  uint8_t cal_pass;            /**< 0: reading the rows, 1: reading them again to check */
  uint8_t tries;               /**< requests sent for the present start-up step */
  uint16_t holdoff_ms;         /**< no start-up request until request_ms + this (drains late answers) */
  bool row_bad;                /**< the check pass saw a part that differs from the row read */
  float M[6][6];               /**< calibration matrix */
  uint32_t counts_per_force, counts_per_torque;
  bool pending;                /**< a request is outstanding */
  uint32_t request_ms, last_heard_ms, phase_ms;
  uint8_t data_mask;           /**< bit0: ID|0 received, bit1: ID|1 received */
  uint16_t status;             /**< last status word */
  int16_t sg[6];               /**< last raw gauges SG0..SG5 */
  float bias[6];               /**< tare bias (sensor frame) [N, N*m] */
  float tare_acc[6];
  uint8_t tare_n;
  bool tared;                  /**< bias valid (a re-initialisation after a reset keeps it) */
  float wrench_S[6];           /**< last tared wrench, sensor frame: Fx Fy Fz [N] Tx Ty Tz [N*m] */
  bool fresh;                  /**< a new wrench since the consumer last cleared it */
  uint32_t faults;             /**< SG_FAULT_FT_* / SG_FAULT_CONFIG raised (the supervisor latches) */
  uint32_t n_samples, n_malformed, n_unexpected, n_missed, n_resets;
  uint32_t n_retries;          /**< start-up requests re-sent after a timeout */
  uint32_t n_cal_mismatch;     /**< check passes that disagreed with the rows read */
} sg_ft_t;

void sg_ft_init(sg_ft_t *ft, uint32_t now_ms);
/** One request if one is due (start-up steps, RUN data request, reset). Call each tick in the
 *  start-up phases and once per sampling slot in RUN. Returns true when *out must be sent. */
bool sg_ft_poll(sg_ft_t *ft, const sg_ft_cfg_t *cfg, uint32_t now_ms, sg_can_frame_t *out);
/** Feeds one received frame. Returns true when the frame belongs to this sensor's ID range. */
bool sg_ft_on_frame(sg_ft_t *ft, const sg_ft_cfg_t *cfg, const sg_can_frame_t *f, uint32_t now_ms);
/** Starts a new tare (ignored unless RUN): the next cfg.tare_samples samples become the bias. */
void sg_ft_tare(sg_ft_t *ft, uint32_t now_ms);
bool sg_ft_is_silent(const sg_ft_t *ft, const sg_ft_cfg_t *cfg, uint32_t now_ms);
static inline bool sg_ft_ready(const sg_ft_t *ft) { return ft->phase == SG_FT_RUN; }
/** Pure: w = M * sg, forces / cpf, torques / cpt. */
void sg_ft_apply_calibration(const float M[6][6], uint32_t cpf, uint32_t cpt, const int16_t sg[6], float w[6]);

static inline uint16_t sg_ft_id(uint8_t base_id, uint8_t op) { return (uint16_t)(((unsigned)base_id << 4) | (op & 0xFu)); }
static inline uint16_t sg_be16(const uint8_t *p) { return (uint16_t)((p[0] << 8) | p[1]); }
static inline uint32_t sg_be32(const uint8_t *p) {
  return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | p[3];
}

#endif

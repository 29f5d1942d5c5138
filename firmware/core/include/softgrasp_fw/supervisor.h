/* supervisor.h - the hand's mode state machine and safety supervisor (anchors: ODrive's latched
 * errors and watchdog, PX4's failsafe). The safe state is the default: IDLE at boot and for
 * any unknown mode value.
 *
 * Host requests (COMMAND.mode), allowed transitions; anything else is rejected and reported:
 *   IDLE -> APPROACH          ready, no fault bit set, every active finger has a setpoint
 *   APPROACH -> GRASP, HOLD -> GRASP    no fault bit set
 *   GRASP -> HOLD;  APPROACH|GRASP|HOLD -> RELEASE;  any -> IDLE;  RELEASE -> APPROACH (as IDLE)
 * Failsafes, evaluated every tick (bounds in sg_supervisor_cfg_t):
 *   no COMMAND for stale_hold_ms (APPROACH, GRASP)       -> HOLD     bit SETPOINT_STALE
 *   no COMMAND for stale_release_ms (HOLD)               -> RELEASE  (second bound)
 *   no HOST_HB for hb_timeout_ms (APPROACH, GRASP)       -> HOLD     bit HOST_HB_LOST
 *   any other fault bit (sensor silent/error/reset, servo timeout/error/comm, force over limit,
 *   CAN bus-off, loop overrun, watchdog reset, config)    -> RELEASE (APPROACH, GRASP, HOLD)
 *   RELEASE for release_ms                               -> IDLE
 *   force over limit: Fn > hard_ratio * limit once, or Fn > limit for force_over_ms -> FORCE_LIMIT
 * Bits are sticky; COMMAND with SG_CMD_FLAG_CLEAR_FAULTS clears the bits of its mask; a cause
 * still present sets its bit again on the next tick. Every transition and every rejected
 * request is queued as a STATUS message (counter +1 each) for telemetry; a refusal repeated by
 * the host's periodic COMMAND is reported once (again after any transition or fault clear).
 */
#ifndef SOFTGRASP_FW_SUPERVISOR_H
#define SOFTGRASP_FW_SUPERVISOR_H

#include <stdbool.h>
#include <stdint.h>

#include "softgrasp_fw/hand_protocol.h"

/* SG_FAULTS_HOLD / SG_FAULTS_RELEASE: which faults hold and which release are part of the
 * protocol (hand_protocol.h), so the host can judge a run without this header. */
#define SG_SUP_EVENTS 8u

typedef struct sg_supervisor_cfg {
  uint16_t stale_hold_ms;
  uint16_t stale_release_ms;
  uint16_t hb_timeout_ms;
  uint16_t release_ms;
  uint16_t force_over_ms;
  float force_hard_ratio;
} sg_supervisor_cfg_t;

typedef struct sg_supervisor {
  sg_mode_t mode;
  uint32_t faults;          /**< sticky SG_FAULT_* bits */
  uint8_t fault_fingers;    /**< fingers that raised a fault since the last clear */
  uint8_t ready;            /**< bit f: finger f initialised (set by the hand) */
  uint8_t counter;          /**< transitions + rejections, modulo 256 */
  uint32_t mode_since_ms, last_command_ms, last_hb_ms;
  bool force_over[SG_NUM_FINGERS];
  uint32_t force_over_since_ms[SG_NUM_FINGERS];
  sg_msg_status_t events[SG_SUP_EVENTS]; /**< FIFO of STATUS messages to send */
  uint8_t ev_head, ev_count;
  uint32_t n_events_dropped;
  bool rejected_valid;      /**< the last refusal, not reported again while repeated */
  uint8_t rejected_mode, rejected_reason;
} sg_supervisor_t;

void sg_sup_init(sg_supervisor_t *s, uint32_t now_ms, uint32_t boot_faults);
/** Latches fault bits (finger_mask: fingers concerned, 0 for hand-wide). */
void sg_sup_raise(sg_supervisor_t *s, uint32_t bits, uint8_t finger_mask);
/** A COMMAND: clears faults if asked, then handles the mode request. setpoints_ok: every
 *  finger of the mask has a valid committed setpoint. Returns true if the mode changed. */
bool sg_sup_command(sg_supervisor_t *s, uint32_t now_ms, uint8_t requested_mode, bool setpoints_ok,
                    uint8_t flags, uint16_t clear_mask);
void sg_sup_host_hb(sg_supervisor_t *s, uint32_t now_ms);
/** Force-limit check of one finger's sample (only acts in APPROACH, GRASP, HOLD). */
void sg_sup_force(sg_supervisor_t *s, const sg_supervisor_cfg_t *cfg, unsigned finger, float fn_N,
                  float limit_N, uint32_t now_ms);
/** Failsafes and timers; call once per tick after the faults of the tick were raised. */
void sg_sup_tick(sg_supervisor_t *s, const sg_supervisor_cfg_t *cfg, uint32_t now_ms);
/** Pops the oldest queued STATUS message; false when none. */
bool sg_sup_pop_event(sg_supervisor_t *s, sg_msg_status_t *out);
/** Current status (for periodic STATUS frames). */
void sg_sup_status(const sg_supervisor_t *s, sg_msg_status_t *out);

#endif

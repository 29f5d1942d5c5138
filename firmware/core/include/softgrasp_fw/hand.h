/* hand.h - the hand application: three fingers (chain, F/T sensor, servo bus each), the
 * supervisor, the host protocol and the 1 kHz control tick. A const sg_hand_config_t and a
 * mutable sg_hand_t passed by pointer; no file-scope state, no heap.
 *
 * One tick (sg_hand_tick, every 1 ms, dt = SG_TICK_S):
 *  1. overrun check; latch the drivers' faults; silent-sensor check
 *  2. per finger: q from the servo positions, FK + Jacobian (kinematics.h), fingertip velocity
 *     (filtered difference), newest wrench rotated into the hand frame, Fn = -n . f
 *  3. force-limit check, supervisor failsafes (supervisor.h)
 *  4. per finger, by mode: IDLE limp; APPROACH / GRASP: PD law (pd_control.h); HOLD: the hold
 *     law of the commanded hold mode (sg_pd_hold); tau = J^T F, servo command (servo_map.h);
 *     RELEASE: open posture at reduced torque
 *  5. servo transactions (dynamixel.h); F/T requests (ft_sensor.h), sensor f polled on ticks
 *     where tick % ft_poll_period == f (start-up steps every tick)
 *  6. STATUS for each queued transition, periodic STATUS / telemetry / heartbeat; watchdog kick
 */
#ifndef SOFTGRASP_FW_HAND_H
#define SOFTGRASP_FW_HAND_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "softgrasp_fw/dynamixel.h"
#include "softgrasp_fw/ft_sensor.h"
#include "softgrasp_fw/hand_protocol.h"
#include "softgrasp_fw/kinematics.h"
#include "softgrasp_fw/pd_control.h"
#include "softgrasp_fw/servo_map.h"
#include "softgrasp_fw/supervisor.h"

#ifdef __cplusplus
extern "C" { /* the host links the portable core too (comm, sim tests) */
#endif

#define SG_TICK_HZ 1000u
#define SG_TICK_S 0.001f

typedef struct sg_finger_cfg {
  sg_chain_cfg_t chain;
  sg_servo_joint_cfg_t servo[SG_JOINTS_PER_FINGER];
  sg_dxl_bus_cfg_t bus;
  sg_ft_cfg_t ft;
  float q_open_rad[SG_JOINTS_PER_FINGER]; /**< RELEASE posture */
} sg_finger_cfg_t;

typedef struct sg_hand_config {
  sg_finger_cfg_t finger[SG_NUM_FINGERS];
  sg_pd_cfg_t pd;
  sg_supervisor_cfg_t sup;
  sg_finger_setpoint_t default_gains;  /**< gains used until the host sends GAINS */
  uint8_t ft_poll_period_ticks;        /**< >= SG_NUM_FINGERS; 4 -> 250 Hz per sensor */
  uint8_t servo_period_ticks;          /**< servo transaction every this many ticks (1 on hardware;
                                            more where the link is slow, e.g. QEMU's USARTs) */
  uint16_t tlm_period_ms, status_period_ms, hb_period_ms;
  uint16_t overrun_ms;                 /**< a tick later than this after the previous one */
  float release_torque_fraction;       /**< RELEASE torque cap, fraction of stall */
  float velocity_alpha;                /**< fingertip velocity low-pass weight of a new sample */
  float hold_velocity_alpha;           /**< the same in HOLD (a held grasp moves slowly: the servos'
                                            position steps, differenced, are most of its signal) */
} sg_hand_config_t;

typedef struct sg_finger {
  sg_ft_t ft;
  sg_dxl_bus_t bus;
  sg_pd_state_t pd;
  sg_finger_setpoint_t sp;        /**< active setpoint (committed by COMMAND) */
  sg_finger_setpoint_t staged;    /**< frames received since the last COMMAND */
  bool staged_point, staged_dir, sp_valid;
  float q_rad[SG_JOINTS_PER_FINGER];
  sg_fk_out_t fk;
  float p_prev_m[3], v_HT_mps[3];
  bool have_prev;
  float f_H_N[3], t_H_Nm[3], fn_N;
  sg_pd_out_t pd_out;
  bool limited_since_tlm;         /**< pd_out.limited on a tick since the last TLM_JOINTS */
  float tau_Nm[SG_JOINTS_PER_FINGER];
  uint16_t goal[SG_JOINTS_PER_FINGER], limit[SG_JOINTS_PER_FINGER];
} sg_finger_t;

typedef struct sg_hand {
  const sg_hand_config_t *cfg;
  sg_supervisor_t sup;
  sg_finger_t finger[SG_NUM_FINGERS];
  uint8_t finger_mask;                 /**< fingers taking part (COMMAND) */
  uint8_t hold_mode;                   /**< sg_hold_mode_t of HOLD (COMMAND, committed with the setpoints) */
  uint32_t tick_count, last_tick_ms;
  bool ticked;
  uint16_t tlm_period_ms, status_period_ms;
  uint32_t last_tlm_ms, last_status_ms, last_hb_ms;
  uint8_t hb_counter;
  uint32_t n_can_tx_drop, n_servo_tx_busy, n_rx_ignored;
} sg_hand_t;

/** The hand of the proposal (3.5.2): three Barrett-like fingers of three AX-12A joints. */
void sg_hand_default_config(sg_hand_config_t *cfg);
/** boot_flags: port_boot_flags() (SG_BOOT_WATCHDOG_RESET latches SG_FAULT_WATCHDOG_RESET). */
void sg_hand_init(sg_hand_t *h, const sg_hand_config_t *cfg, uint32_t now_ms, uint32_t boot_flags);
void sg_hand_can_rx(sg_hand_t *h, const sg_can_frame_t *f, uint32_t now_ms);
void sg_hand_servo_rx(sg_hand_t *h, uint8_t finger, const uint8_t *bytes, size_t n);
#define SG_CAN_EVENT_BUS_OFF 0x1u
#define SG_CAN_EVENT_RX_OVERFLOW 0x2u
void sg_hand_can_event(sg_hand_t *h, uint32_t events);
void sg_hand_tick(sg_hand_t *h, uint32_t now_ms);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif

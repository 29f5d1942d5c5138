/* hand_protocol.h - the host <-> hand CAN protocol: the ONE source of truth for frame IDs,
 * payload layouts, scaling and nominal rates. Included by the firmware (C11) and by the host
 * tools (C++17): plain C, static inline pack/unpack, no allocation, no I/O.
 *
 * Bus: classic CAN 2.0A (11-bit IDs), 1 Mbit/s, shared with the three F/T sensors
 * (ft_sensor.h: sensor IDs are (base << 4) | opcode; bases 0x1..0x3 -> 0x010..0x03F,
 * below every host/hand ID, so sensor traffic wins arbitration).
 * All multi-byte fields little-endian (the sensors' own frames are big-endian: see ft_sensor.h).
 *
 * ID map (lower ID = higher priority)           dir  DLC  nominal rate
 *   0x100        SG_ID_COMMAND    mode + commit  H->h  8   100 Hz (with every setpoint set)
 *   0x101        SG_ID_HOST_HB    heartbeat      H->h  2    10 Hz
 *   0x102        SG_ID_TLM_CFG    telemetry rates H->h 4    on change
 *   0x110+f      SG_ID_SP_POINT   contact point  H->h  8   100 Hz per finger
 *   0x118+f      SG_ID_SP_DIR     push dir+limit H->h  8   100 Hz per finger
 *   0x120+f      SG_ID_GAINS      PD gains       H->h  8     1 Hz per finger (on change)
 *   0x180        SG_ID_STATUS     mode, faults   h->H  8    50 Hz + one per transition
 *   0x181        SG_ID_HAND_HB    heartbeat      h->H  4    10 Hz
 *   0x190+f      SG_ID_TLM_JOINTS joint angles   h->H  8    50 Hz per finger
 *   0x198+f      SG_ID_TLM_FORCE  tip force      h->H  8    50 Hz per finger
 *   0x1A0+f      SG_ID_TLM_TORQUE tip torque     h->H  6    50 Hz per finger
 *   (f = finger 0..2). Setpoint frames are staged; SG_ID_COMMAND commits them atomically, so
 *   their order on the bus does not matter and a lost COMMAND never applies half a setpoint.
 *
 * Bus load at nominal rates (worst-case bit stuffing, 11-bit ID, including the 3-bit
 * interframe space: bits(n) = 47 + 8n + floor((33 + 8n) / 4), Davis et al. 2007, eq. 1;
 * n = 0 -> 55, n = 2 -> 75, n = 4 -> 95, n = 6 -> 115, n = 8 -> 135 bits):
 *   F/T: 3 sensors x 250 Hz x (request 55 + response 135 + response 115) = 228 750 bit/s
 *   COMMAND 100 x 135 = 13 500;  SP_POINT + SP_DIR 3 x 100 x 2 x 135 = 81 000
 *   GAINS 3 x 1 x 135 = 405;  HOST_HB 10 x 75 = 750;  STATUS 50 x 135 = 6 750
 *   HAND_HB 10 x 95 = 950;  TLM 3 x 50 x (135 + 135 + 115) = 57 750
 *   total 389 855 bit/s = 39.0 % of 1 Mbit/s (budget: < 50 %). sg_bus_load_nominal_bps()
 *   computes it from the constants below; tests/firmware/test_fw_hand_protocol.c asserts it.
 */
#ifndef SOFTGRASP_FW_HAND_PROTOCOL_H
#define SOFTGRASP_FW_HAND_PROTOCOL_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------------------------------- */
/* Bus, fingers, frame                                                                      */
/* ---------------------------------------------------------------------------------------- */
#define SG_CAN_BITRATE_BPS 1000000u
#define SG_NUM_FINGERS 3u
#define SG_JOINTS_PER_FINGER 3u

/** One classic CAN data frame (standard 11-bit ID). */
typedef struct sg_can_frame {
  uint16_t id;      /**< 11-bit identifier */
  uint8_t dlc;      /**< 0..8 */
  uint8_t data[8];
} sg_can_frame_t;

/* ---------------------------------------------------------------------------------------- */
/* IDs                                                                                      */
/* ---------------------------------------------------------------------------------------- */
#define SG_ID_COMMAND 0x100u
#define SG_ID_HOST_HB 0x101u
#define SG_ID_TLM_CFG 0x102u
#define SG_ID_SP_POINT 0x110u /* + finger */
#define SG_ID_SP_DIR 0x118u   /* + finger */
#define SG_ID_GAINS 0x120u    /* + finger */
#define SG_ID_STATUS 0x180u
#define SG_ID_HAND_HB 0x181u
#define SG_ID_TLM_JOINTS 0x190u /* + finger */
#define SG_ID_TLM_FORCE 0x198u  /* + finger */
#define SG_ID_TLM_TORQUE 0x1A0u /* + finger */

/* Acceptance filters of the hand's CAN controller: a frame reaches the hand when
 * (id & mask) == (filter id & mask) for one of them. Sensors 0x000-0x07F (every F/T base and
 * opcode) and host frames 0x100-0x17F; the hand's own 0x180-0x1FF and everything else is
 * filtered in hardware. port_stm32f4.c programs these into bxCAN banks 0 and 1 (32-bit mask
 * mode); the QEMU relay (host/softgrasp/hil/can_serial_relay.cpp) applies the same set so only
 * these frames use the emulated USART. */
#define SG_CAN_FILTER_SENSORS_ID 0x000u
#define SG_CAN_FILTER_SENSORS_MASK 0x780u
#define SG_CAN_FILTER_HOST_ID 0x100u
#define SG_CAN_FILTER_HOST_MASK 0x780u
static inline bool sg_can_hand_accepts(uint16_t id) {
  return (id & SG_CAN_FILTER_SENSORS_MASK) == (SG_CAN_FILTER_SENSORS_ID & SG_CAN_FILTER_SENSORS_MASK) ||
         (id & SG_CAN_FILTER_HOST_MASK) == (SG_CAN_FILTER_HOST_ID & SG_CAN_FILTER_HOST_MASK);
}

#define SG_DLC_COMMAND 8u
#define SG_DLC_HOST_HB 2u
#define SG_DLC_TLM_CFG 4u
#define SG_DLC_SP_POINT 8u
#define SG_DLC_SP_DIR 8u
#define SG_DLC_GAINS 8u
#define SG_DLC_STATUS 8u
#define SG_DLC_HAND_HB 4u
#define SG_DLC_TLM_JOINTS 8u
#define SG_DLC_TLM_FORCE 8u
#define SG_DLC_TLM_TORQUE 6u

/* ---------------------------------------------------------------------------------------- */
/* Modes, fault bits, transition reasons                                                    */
/* ---------------------------------------------------------------------------------------- */
/* Each list is the one source of its names and numbers: X(NAME, NUMBER, TEXT). The enums below
 * are made from them, and so are the host's names (host/softgrasp/comm/hand_text.cpp), the
 * CAN database's value tables (tools/hand_protocol_dbc.cpp) and the mode legend of the LCM
 * types' comments (checked by tests/host/comm/test_hand_text.cpp). */

/** Hand mode. IDLE (servo torque limits 0: limp) is the safe default: any unknown value is IDLE.
 *  Numbers 0..SG_MODE_COUNT_-1 without gaps. */
#define SG_MODE_LIST(X)                                                                     \
  X(IDLE, 0, "limp: servo torque limits 0")                                                  \
  X(APPROACH, 1, "move to the stand-off point before the target, no force")                  \
  X(GRASP, 2, "A.9-A.13 PD law with the force-limit loop, follows setpoints")                \
  X(HOLD, 3, "same law, setpoints frozen")                                                   \
  X(RELEASE, 4, "retreat along -n at reduced torque, then IDLE")

/** Sticky fault bits (STATUS.faults): X(NAME, BIT, TEXT), SG_FAULT_NAME = 1 << BIT. Set by the
 *  supervisor, cleared only by COMMAND with SG_CMD_FLAG_CLEAR_FAULTS; a condition still present
 *  sets its bit again on the next tick. Bits 0..SG_FAULT_COUNT_-1 without gaps (16 at most:
 *  STATUS and HAND_HB carry them in 16 bits). */
#define SG_FAULT_LIST(X)                                                                    \
  X(SETPOINT_STALE, 0, "no COMMAND for the stale bound: HOLD, later RELEASE")                \
  X(HOST_HB_LOST, 1, "no HOST_HB for its bound: HOLD")                                       \
  X(FT_SILENT, 2, "a sensor gave no sample within its bound")                                \
  X(FT_ERROR, 3, "sensor status error bit (ADC, supply, EEPROM..)")                          \
  X(FT_CAN_RESET, 4, "sensor reported CAN bus error (bit 14): reset")                        \
  X(SERVO_TIMEOUT, 5, "servo reply timeouts in a row")                                       \
  X(SERVO_ERROR, 6, "servo status error: voltage, overheat, overload")                       \
  X(SERVO_COMM, 7, "servo checksum/instruction errors in a row")                             \
  X(FORCE_LIMIT, 8, "measured normal force over the commanded limit")                        \
  X(CAN_BUS_OFF, 9, "controller went bus-off (auto-recovers)")                               \
  X(LOOP_OVERRUN, 10, "control tick late or overran")                                        \
  X(WATCHDOG_RESET, 11, "last reset was by the independent watchdog")                        \
  X(CONFIG, 12, "sensor units/config invalid, bad setpoint")

/** Why the mode changed (STATUS.reason): X(NAME, NUMBER, TEXT), TEXT as the host says it. A
 *  rejected request is reported with from == to. */
#define SG_REASON_LIST(X)                                                                   \
  X(BOOT, 0, "boot")                                                                         \
  X(HOST_REQUEST, 1, "host request")                                                         \
  X(SETPOINT_STALE, 2, "setpoint stale") /* first stale bound: -> HOLD */                    \
  X(STALE_RELEASE, 3, "setpoint stale, release") /* second stale bound: -> RELEASE */        \
  X(HB_LOST, 4, "host heartbeat lost")                                                       \
  X(FAULT, 5, "fault") /* any other fault -> RELEASE (or IDLE from APPROACH/RELEASE) */      \
  X(RELEASE_DONE, 6, "release done") /* RELEASE -> IDLE after its time bound */              \
  X(REJECT_FAULT, 7, "refused: faults set")                                                  \
  X(REJECT_NOT_READY, 8, "refused: not ready") /* sensors/servos still initialising */       \
  X(REJECT_INVALID, 9, "refused: invalid") /* transition not allowed / bad setpoint */       \
  X(FAULTS_CLEARED, 10, "faults cleared")                                                    \
  X(PERIODIC, 0xFF, "periodic") /* periodic STATUS, not a transition */

#define SG_LIST_ENUM_MODE_(name, number, text) SG_MODE_##name = (number),
#define SG_LIST_ENUM_REASON_(name, number, text) SG_REASON_##name = (number),
#define SG_LIST_ENUM_FAULT_(name, bit, text) SG_FAULT_##name = (1 << (bit)),
#define SG_LIST_COUNT_(name, number, text) +1

typedef enum sg_mode { SG_MODE_LIST(SG_LIST_ENUM_MODE_) SG_MODE_COUNT_ = 0 SG_MODE_LIST(SG_LIST_COUNT_) } sg_mode_t;
typedef enum sg_reason { SG_REASON_LIST(SG_LIST_ENUM_REASON_) } sg_reason_t;
enum sg_fault_bit { SG_FAULT_LIST(SG_LIST_ENUM_FAULT_) SG_FAULT_COUNT_ = 0 SG_FAULT_LIST(SG_LIST_COUNT_) };
/** Every fault bit. */
#define SG_FAULT_ALL_ ((1u << SG_FAULT_COUNT_) - 1u)
/** What the hand does on a fault (the supervisor's rule, which a host judging a run relies on):
 *  the host going quiet HOLDs (and a second stale bound releases); every other fault RELEASEs. */
#define SG_FAULTS_HOLD (SG_FAULT_SETPOINT_STALE | SG_FAULT_HOST_HB_LOST)
#define SG_FAULTS_RELEASE (SG_FAULT_ALL_ & ~(unsigned)SG_FAULTS_HOLD)

/* The lists' shapes: modes numbered 0..COUNT-1 (their sum and their largest), fault bits
 * 0..COUNT-1 (their masks' sum is ALL) within the 16 bits of STATUS and HAND_HB. */
#ifdef __cplusplus
#define SG_PROTOCOL_ASSERT_(cond, why) static_assert(cond, why)
#else
#define SG_PROTOCOL_ASSERT_(cond, why) _Static_assert(cond, why)
#endif
#define SG_LIST_SUM_(name, number, text) +(number)
#define SG_LIST_MASK_SUM_(name, bit, text) +(1u << (bit))
SG_PROTOCOL_ASSERT_(0 SG_MODE_LIST(SG_LIST_SUM_) == SG_MODE_COUNT_ * (SG_MODE_COUNT_ - 1) / 2 && SG_MODE_RELEASE == SG_MODE_COUNT_ - 1,
                    "SG_MODE_LIST: numbers 0..COUNT-1");
SG_PROTOCOL_ASSERT_((0u SG_FAULT_LIST(SG_LIST_MASK_SUM_)) == SG_FAULT_ALL_ && SG_FAULT_COUNT_ <= 16,
                    "SG_FAULT_LIST: bits 0..COUNT-1, at most 16");

/* ---------------------------------------------------------------------------------------- */
/* Scaling                                                                                  */
/* ---------------------------------------------------------------------------------------- */
#define SG_SCALE_POS_M 1.0e-4f        /**< SP_POINT x,y,z: int16 units of 0.1 mm (+-3.27 m) */
#define SG_SCALE_DIR 3.0518509e-5f    /**< SP_DIR n: int16 Q15, 1/32767 */
#define SG_SCALE_PEN_M 1.0e-6f        /**< SP_POINT target (penetration): 1 um */
#define SG_SCALE_FORCE_TARGET_N 1.0e-3f /**< SP_POINT target (normal force): 1 mN */
#define SG_SCALE_FORCE_LIMIT_N 1.0e-3f  /**< SP_DIR force limit: u16 mN (<= 65.5 N) */
#define SG_SCALE_KP 1.0f              /**< GAINS Kp: u16 N/m */
#define SG_SCALE_KD 0.01f             /**< GAINS Kd: u16 0.01 N*s/m */
#define SG_SCALE_Q_RAD 1.0e-4f        /**< TLM_JOINTS q: int16 1e-4 rad */
#define SG_SCALE_TLM_FORCE_N 0.01f    /**< TLM_FORCE: int16 0.01 N (+-327 N) */
#define SG_SCALE_TLM_TORQUE_NM 1.0e-4f /**< TLM_TORQUE: int16 1e-4 N*m (+-3.27 N*m) */
#define SG_TARGET_KIND_FORCE_BIT 0x8000u /**< SP_POINT target bit 15: 1 = force, 0 = penetration */

/** How HOLD holds the grasp (COMMAND byte 6; committed with the setpoints, so a HOLD already
 *  running keeps its behaviour). The hand model each one is for the grasp planner:
 *  host/softgrasp/grasp/hand_compliance.hpp. Any other value is not taken (the hand keeps the
 *  hold mode it has) and counts as a bad setpoint: APPROACH and GRASP are refused
 *  (REJECT_INVALID); HOLD, a safe mode, is not. */
typedef enum sg_hold_mode {
  SG_HOLD_FORCE = 0, /**< the normal force loop goes on (the GRASP law: the force target's
                          integrator on the measured force): the force stays at the target */
  SG_HOLD_LOCK = 1,  /**< once the measured force has settled at the target, the fingertip is
                          locked where it is: the integrator frozen and, along n, a spring of
                          stiffness Kp_pos about the locked point (pd_control.h) */
  SG_HOLD_MODE_COUNT_ = 2
} sg_hold_mode_t;

#define SG_CMD_FLAG_CLEAR_FAULTS 0x01u /**< clear the fault bits of clear_mask */
#define SG_CMD_FLAG_TARE 0x02u         /**< re-tare every F/T sensor (honoured in IDLE only) */

/* ---------------------------------------------------------------------------------------- */
/* Nominal rates and bus load                                                               */
/* ---------------------------------------------------------------------------------------- */
#define SG_NOMINAL_FT_HZ 250u        /**< per sensor: one 0x0 request -> two responses */
#define SG_NOMINAL_SETPOINT_HZ 100u  /**< COMMAND + 2 setpoint frames per finger */
#define SG_NOMINAL_GAINS_HZ 1u
#define SG_NOMINAL_HB_HZ 10u         /**< both directions */
#define SG_NOMINAL_STATUS_HZ 50u
#define SG_NOMINAL_TLM_HZ 50u        /**< JOINTS + FORCE + TORQUE per finger */
#define SG_FT_DLC_REQUEST 0u
#define SG_FT_DLC_RESPONSE_A 8u      /**< status, SG0, SG2, SG4 */
#define SG_FT_DLC_RESPONSE_B 6u      /**< SG1, SG3, SG5 */

/** Worst-case length in bits of one standard-ID data frame with n data bytes, with stuffing
 *  and the interframe space (Davis, Burns, Bril, Lukkien 2007, eq. 1 with g = 34). */
static inline uint32_t sg_can_frame_bits_worst(uint32_t n) {
  return 47u + 8u * n + (33u + 8u * n) / 4u;
}

/** The nominal traffic at the rates above, one call per kind of frame: its DLC, frames per
 *  second and whether the host sends it. The one list of the bus's traffic: the bus load below
 *  and the host's SLCAN capacity check (host/softgrasp/can/slcan_bus.hpp) read it. */
typedef void (*sg_traffic_visit_t)(uint32_t dlc, uint32_t frames_per_s, bool from_host, void *ctx);
static inline void sg_nominal_traffic(sg_traffic_visit_t visit, void *ctx) {
  const uint32_t F = SG_NUM_FINGERS;
  visit(SG_FT_DLC_REQUEST, F * SG_NOMINAL_FT_HZ, false, ctx);
  visit(SG_FT_DLC_RESPONSE_A, F * SG_NOMINAL_FT_HZ, false, ctx);
  visit(SG_FT_DLC_RESPONSE_B, F * SG_NOMINAL_FT_HZ, false, ctx);
  visit(SG_DLC_COMMAND, SG_NOMINAL_SETPOINT_HZ, true, ctx);
  visit(SG_DLC_SP_POINT, F * SG_NOMINAL_SETPOINT_HZ, true, ctx);
  visit(SG_DLC_SP_DIR, F * SG_NOMINAL_SETPOINT_HZ, true, ctx);
  visit(SG_DLC_GAINS, F * SG_NOMINAL_GAINS_HZ, true, ctx);
  visit(SG_DLC_HOST_HB, SG_NOMINAL_HB_HZ, true, ctx);
  visit(SG_DLC_HAND_HB, SG_NOMINAL_HB_HZ, false, ctx);
  visit(SG_DLC_STATUS, SG_NOMINAL_STATUS_HZ, false, ctx);
  visit(SG_DLC_TLM_JOINTS, F * SG_NOMINAL_TLM_HZ, false, ctx);
  visit(SG_DLC_TLM_FORCE, F * SG_NOMINAL_TLM_HZ, false, ctx);
  visit(SG_DLC_TLM_TORQUE, F * SG_NOMINAL_TLM_HZ, false, ctx);
}
static inline void sg_bus_bits_visit_(uint32_t dlc, uint32_t frames_per_s, bool from_host, void *ctx) {
  (void)from_host;
  *(uint32_t *)ctx += frames_per_s * sg_can_frame_bits_worst(dlc);
}
/** Total bit/s on the bus at the nominal rates above (see header comment). */
static inline uint32_t sg_bus_load_nominal_bps(void) {
  uint32_t b = 0;
  sg_nominal_traffic(sg_bus_bits_visit_, &b);
  return b;
}

/* ---------------------------------------------------------------------------------------- */
/* Byte helpers (little-endian)                                                             */
/* ---------------------------------------------------------------------------------------- */
static inline void sg_put_u16(uint8_t *p, uint16_t v) { p[0] = (uint8_t)v; p[1] = (uint8_t)(v >> 8); }
static inline uint16_t sg_get_u16(const uint8_t *p) { return (uint16_t)(p[0] | (p[1] << 8)); }
static inline void sg_put_i16(uint8_t *p, int16_t v) { sg_put_u16(p, (uint16_t)v); }
static inline int16_t sg_get_i16(const uint8_t *p) { return (int16_t)sg_get_u16(p); }
/** Round to nearest and saturate to int16 (NaN -> 0). */
static inline int16_t sg_sat_i16(float x) {
  if (!(x == x)) return 0;
  if (x >= 32767.0f) return 32767;
  if (x <= -32768.0f) return -32768;
  return (int16_t)(x >= 0.0f ? x + 0.5f : x - 0.5f);
}
static inline uint16_t sg_sat_u16(float x) {
  if (!(x == x) || x <= 0.0f) return 0;
  if (x >= 65535.0f) return 65535u;
  return (uint16_t)(x + 0.5f);
}

/* ---------------------------------------------------------------------------------------- */
/* Host -> hand                                                                             */
/* ---------------------------------------------------------------------------------------- */
/** COMMAND: [0] mode, [1] finger mask (bit f: finger f active), [2] seq, [3] flags,
 *  [4..5] clear mask (fault bits to clear when flags has CLEAR_FAULTS), [6] hold mode
 *  (sg_hold_mode_t; 0, what a host that predates it sends, is the force loop), [7] reserved 0. */
typedef struct sg_msg_command {
  uint8_t mode;
  uint8_t finger_mask;
  uint8_t seq;
  uint8_t flags;
  uint16_t clear_mask;
  uint8_t hold_mode;
} sg_msg_command_t;

static inline void sg_pack_command(const sg_msg_command_t *m, sg_can_frame_t *f) {
  f->id = SG_ID_COMMAND; f->dlc = SG_DLC_COMMAND;
  f->data[0] = m->mode; f->data[1] = m->finger_mask; f->data[2] = m->seq; f->data[3] = m->flags;
  sg_put_u16(&f->data[4], m->clear_mask); f->data[6] = m->hold_mode; f->data[7] = 0;
}
static inline bool sg_unpack_command(const sg_can_frame_t *f, sg_msg_command_t *m) {
  if (f->id != SG_ID_COMMAND || f->dlc != SG_DLC_COMMAND) return false;
  m->mode = f->data[0]; m->finger_mask = f->data[1]; m->seq = f->data[2]; m->flags = f->data[3];
  m->clear_mask = sg_get_u16(&f->data[4]); m->hold_mode = f->data[6];
  return true;
}

/** HOST_HB: [0] counter, [1] flags (reserved 0). */
static inline void sg_pack_host_hb(uint8_t counter, sg_can_frame_t *f) {
  f->id = SG_ID_HOST_HB; f->dlc = SG_DLC_HOST_HB; f->data[0] = counter; f->data[1] = 0;
}

/** TLM_CFG: [0..1] telemetry period [ms] (JOINTS/FORCE/TORQUE, 0 = off), [2..3] STATUS
 *  period [ms] (0 = transitions only). */
typedef struct sg_msg_tlm_cfg {
  uint16_t tlm_period_ms;
  uint16_t status_period_ms;
} sg_msg_tlm_cfg_t;
static inline void sg_pack_tlm_cfg(const sg_msg_tlm_cfg_t *m, sg_can_frame_t *f) {
  f->id = SG_ID_TLM_CFG; f->dlc = SG_DLC_TLM_CFG;
  sg_put_u16(&f->data[0], m->tlm_period_ms); sg_put_u16(&f->data[2], m->status_period_ms);
}
static inline bool sg_unpack_tlm_cfg(const sg_can_frame_t *f, sg_msg_tlm_cfg_t *m) {
  if (f->id != SG_ID_TLM_CFG || f->dlc != SG_DLC_TLM_CFG) return false;
  m->tlm_period_ms = sg_get_u16(&f->data[0]); m->status_period_ms = sg_get_u16(&f->data[2]);
  return true;
}

/** SP_POINT(f): target contact point p_HC in the hand frame [m] (int16 x 0.1 mm each) and the
 *  target: penetration along n [m] (A.9 delta_pen, 1 um units) or desired normal force [N]
 *  (1 mN units), chosen by bit 15 of the u16 at [6..7]. */
typedef struct sg_msg_sp_point {
  float p_HC_m[3];
  bool target_is_force;
  float target;  /**< [m] penetration or [N] normal force */
} sg_msg_sp_point_t;
static inline void sg_pack_sp_point(uint8_t finger, const sg_msg_sp_point_t *m, sg_can_frame_t *f) {
  f->id = (uint16_t)(SG_ID_SP_POINT + finger); f->dlc = SG_DLC_SP_POINT;
  for (int i = 0; i < 3; ++i) sg_put_i16(&f->data[2 * i], sg_sat_i16(m->p_HC_m[i] / SG_SCALE_POS_M));
  float u = m->target / (m->target_is_force ? SG_SCALE_FORCE_TARGET_N : SG_SCALE_PEN_M);
  uint16_t t = sg_sat_u16(u > 32767.0f ? 32767.0f : u);
  if (m->target_is_force) t |= SG_TARGET_KIND_FORCE_BIT;
  sg_put_u16(&f->data[6], t);
}
/** Returns the finger index (0..2) or -1 when f is not a valid SP_POINT. */
static inline int sg_unpack_sp_point(const sg_can_frame_t *f, sg_msg_sp_point_t *m) {
  if (f->id < SG_ID_SP_POINT || f->id >= SG_ID_SP_POINT + SG_NUM_FINGERS || f->dlc != SG_DLC_SP_POINT) return -1;
  for (int i = 0; i < 3; ++i) m->p_HC_m[i] = (float)sg_get_i16(&f->data[2 * i]) * SG_SCALE_POS_M;
  uint16_t t = sg_get_u16(&f->data[6]);
  m->target_is_force = (t & SG_TARGET_KIND_FORCE_BIT) != 0;
  m->target = (float)(t & 0x7FFFu) * (m->target_is_force ? SG_SCALE_FORCE_TARGET_N : SG_SCALE_PEN_M);
  return (int)(f->id - SG_ID_SP_POINT);
}

/** SP_DIR(f): push direction n (unit vector, hand frame, Q15 x3) and force limit [N] (u16 mN). */
typedef struct sg_msg_sp_dir {
  float n_H[3];
  float force_limit_N;
} sg_msg_sp_dir_t;
static inline void sg_pack_sp_dir(uint8_t finger, const sg_msg_sp_dir_t *m, sg_can_frame_t *f) {
  f->id = (uint16_t)(SG_ID_SP_DIR + finger); f->dlc = SG_DLC_SP_DIR;
  for (int i = 0; i < 3; ++i) sg_put_i16(&f->data[2 * i], sg_sat_i16(m->n_H[i] / SG_SCALE_DIR));
  sg_put_u16(&f->data[6], sg_sat_u16(m->force_limit_N / SG_SCALE_FORCE_LIMIT_N));
}
static inline int sg_unpack_sp_dir(const sg_can_frame_t *f, sg_msg_sp_dir_t *m) {
  if (f->id < SG_ID_SP_DIR || f->id >= SG_ID_SP_DIR + SG_NUM_FINGERS || f->dlc != SG_DLC_SP_DIR) return -1;
  for (int i = 0; i < 3; ++i) m->n_H[i] = (float)sg_get_i16(&f->data[2 * i]) * SG_SCALE_DIR;
  m->force_limit_N = (float)sg_get_u16(&f->data[6]) * SG_SCALE_FORCE_LIMIT_N;
  return (int)(f->id - SG_ID_SP_DIR);
}

/** GAINS(f): diagonal gains of A.10 and A.12: Kp_grasp, Kd_grasp, Kp_pos, Kd_pos
 *  (u16 each: Kp in N/m, Kd in 0.01 N*s/m). */
typedef struct sg_msg_gains {
  float kp_grasp_N_per_m, kd_grasp_Ns_per_m, kp_pos_N_per_m, kd_pos_Ns_per_m;
} sg_msg_gains_t;
static inline void sg_pack_gains(uint8_t finger, const sg_msg_gains_t *m, sg_can_frame_t *f) {
  f->id = (uint16_t)(SG_ID_GAINS + finger); f->dlc = SG_DLC_GAINS;
  sg_put_u16(&f->data[0], sg_sat_u16(m->kp_grasp_N_per_m / SG_SCALE_KP));
  sg_put_u16(&f->data[2], sg_sat_u16(m->kd_grasp_Ns_per_m / SG_SCALE_KD));
  sg_put_u16(&f->data[4], sg_sat_u16(m->kp_pos_N_per_m / SG_SCALE_KP));
  sg_put_u16(&f->data[6], sg_sat_u16(m->kd_pos_Ns_per_m / SG_SCALE_KD));
}
static inline int sg_unpack_gains(const sg_can_frame_t *f, sg_msg_gains_t *m) {
  if (f->id < SG_ID_GAINS || f->id >= SG_ID_GAINS + SG_NUM_FINGERS || f->dlc != SG_DLC_GAINS) return -1;
  m->kp_grasp_N_per_m = (float)sg_get_u16(&f->data[0]) * SG_SCALE_KP;
  m->kd_grasp_Ns_per_m = (float)sg_get_u16(&f->data[2]) * SG_SCALE_KD;
  m->kp_pos_N_per_m = (float)sg_get_u16(&f->data[4]) * SG_SCALE_KP;
  m->kd_pos_Ns_per_m = (float)sg_get_u16(&f->data[6]) * SG_SCALE_KD;
  return (int)(f->id - SG_ID_GAINS);
}

/* ---------------------------------------------------------------------------------------- */
/* Hand -> host                                                                             */
/* ---------------------------------------------------------------------------------------- */
/** STATUS: [0] mode, [1] previous mode, [2] reason (sg_reason_t), [3] transition counter
 *  (+1 per transition or rejection: the host sees a gap when it missed one), [4..5] sticky
 *  fault bits, [6] finger mask of faulted fingers, [7] ready bits (bit f: finger f sensor and
 *  servos initialised). */
typedef struct sg_msg_status {
  uint8_t mode, prev_mode, reason, counter;
  uint16_t faults;
  uint8_t fault_fingers, ready;
} sg_msg_status_t;
static inline void sg_pack_status(const sg_msg_status_t *m, sg_can_frame_t *f) {
  f->id = SG_ID_STATUS; f->dlc = SG_DLC_STATUS;
  f->data[0] = m->mode; f->data[1] = m->prev_mode; f->data[2] = m->reason; f->data[3] = m->counter;
  sg_put_u16(&f->data[4], m->faults); f->data[6] = m->fault_fingers; f->data[7] = m->ready;
}
static inline bool sg_unpack_status(const sg_can_frame_t *f, sg_msg_status_t *m) {
  if (f->id != SG_ID_STATUS || f->dlc != SG_DLC_STATUS) return false;
  m->mode = f->data[0]; m->prev_mode = f->data[1]; m->reason = f->data[2]; m->counter = f->data[3];
  m->faults = sg_get_u16(&f->data[4]); m->fault_fingers = f->data[6]; m->ready = f->data[7];
  return true;
}

/** HAND_HB: [0] counter, [1] mode, [2..3] fault bits. */
static inline void sg_pack_hand_hb(uint8_t counter, uint8_t mode, uint16_t faults, sg_can_frame_t *f) {
  f->id = SG_ID_HAND_HB; f->dlc = SG_DLC_HAND_HB;
  f->data[0] = counter; f->data[1] = mode; sg_put_u16(&f->data[2], faults);
}
typedef struct sg_msg_hand_hb {
  uint8_t counter, mode;
  uint16_t faults;
} sg_msg_hand_hb_t;
static inline bool sg_unpack_hand_hb(const sg_can_frame_t *f, sg_msg_hand_hb_t *m) {
  if (f->id != SG_ID_HAND_HB || f->dlc != SG_DLC_HAND_HB) return false;
  m->counter = f->data[0]; m->mode = f->data[1]; m->faults = sg_get_u16(&f->data[2]);
  return true;
}

/** TLM_JOINTS(f): q[3] int16 1e-4 rad, [6] flags (bit0 in contact, bit1 sensor ok, bit2 servos
 *  ok, bit3 HOLD lock engaged (SG_HOLD_LOCK), bit4 the force-limit clamp of pd_control.h acted
 *  on a tick since the previous TLM_JOINTS of this finger), [7] contact step s of A.19 x 255. */
#define SG_TLM_FLAG_CONTACT 0x01u
#define SG_TLM_FLAG_SENSOR_OK 0x02u
#define SG_TLM_FLAG_SERVOS_OK 0x04u
#define SG_TLM_FLAG_LOCKED 0x08u
#define SG_TLM_FLAG_FORCE_LIMITED 0x10u
typedef struct sg_msg_tlm_joints {
  float q_rad[3];
  uint8_t flags;
  float contact_step; /**< 0..1 */
} sg_msg_tlm_joints_t;
static inline void sg_pack_tlm_joints(uint8_t finger, const sg_msg_tlm_joints_t *m, sg_can_frame_t *f) {
  f->id = (uint16_t)(SG_ID_TLM_JOINTS + finger); f->dlc = SG_DLC_TLM_JOINTS;
  for (int i = 0; i < 3; ++i) sg_put_i16(&f->data[2 * i], sg_sat_i16(m->q_rad[i] / SG_SCALE_Q_RAD));
  f->data[6] = m->flags;
  float s = m->contact_step * 255.0f;
  f->data[7] = (uint8_t)(s <= 0.0f ? 0 : (s >= 255.0f ? 255 : (int)(s + 0.5f)));
}
static inline int sg_unpack_tlm_joints(const sg_can_frame_t *f, sg_msg_tlm_joints_t *m) {
  if (f->id < SG_ID_TLM_JOINTS || f->id >= SG_ID_TLM_JOINTS + SG_NUM_FINGERS || f->dlc != SG_DLC_TLM_JOINTS) return -1;
  for (int i = 0; i < 3; ++i) m->q_rad[i] = (float)sg_get_i16(&f->data[2 * i]) * SG_SCALE_Q_RAD;
  m->flags = f->data[6]; m->contact_step = (float)f->data[7] / 255.0f;
  return (int)(f->id - SG_ID_TLM_JOINTS);
}

/** TLM_FORCE(f): fingertip force on the fingertip, hand frame, int16 0.01 N x3, and the measured
 *  normal force Fn = -n . f (positive when pushing), int16 0.01 N. */
static inline void sg_pack_tlm_force(uint8_t finger, const float f_H_N[3], float fn_N, sg_can_frame_t *f) {
  f->id = (uint16_t)(SG_ID_TLM_FORCE + finger); f->dlc = SG_DLC_TLM_FORCE;
  for (int i = 0; i < 3; ++i) sg_put_i16(&f->data[2 * i], sg_sat_i16(f_H_N[i] / SG_SCALE_TLM_FORCE_N));
  sg_put_i16(&f->data[6], sg_sat_i16(fn_N / SG_SCALE_TLM_FORCE_N));
}
static inline int sg_unpack_tlm_force(const sg_can_frame_t *f, float f_H_N[3], float *fn_N) {
  if (f->id < SG_ID_TLM_FORCE || f->id >= SG_ID_TLM_FORCE + SG_NUM_FINGERS || f->dlc != SG_DLC_TLM_FORCE) return -1;
  for (int i = 0; i < 3; ++i) f_H_N[i] = (float)sg_get_i16(&f->data[2 * i]) * SG_SCALE_TLM_FORCE_N;
  *fn_N = (float)sg_get_i16(&f->data[6]) * SG_SCALE_TLM_FORCE_N;
  return (int)(f->id - SG_ID_TLM_FORCE);
}

/** TLM_TORQUE(f): fingertip torque, hand frame, int16 1e-4 N*m x3. */
static inline void sg_pack_tlm_torque(uint8_t finger, const float t_H_Nm[3], sg_can_frame_t *f) {
  f->id = (uint16_t)(SG_ID_TLM_TORQUE + finger); f->dlc = SG_DLC_TLM_TORQUE;
  for (int i = 0; i < 3; ++i) sg_put_i16(&f->data[2 * i], sg_sat_i16(t_H_Nm[i] / SG_SCALE_TLM_TORQUE_NM));
}
static inline int sg_unpack_tlm_torque(const sg_can_frame_t *f, float t_H_Nm[3]) {
  if (f->id < SG_ID_TLM_TORQUE || f->id >= SG_ID_TLM_TORQUE + SG_NUM_FINGERS || f->dlc != SG_DLC_TLM_TORQUE) return -1;
  for (int i = 0; i < 3; ++i) t_H_Nm[i] = (float)sg_get_i16(&f->data[2 * i]) * SG_SCALE_TLM_TORQUE_NM;
  return (int)(f->id - SG_ID_TLM_TORQUE);
}

#ifdef __cplusplus
} /* extern "C" */
#endif
#endif /* SOFTGRASP_FW_HAND_PROTOCOL_H */

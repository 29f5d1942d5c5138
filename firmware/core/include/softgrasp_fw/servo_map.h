/* servo_map.h - THE one place where a joint torque becomes an AX-12A command, and where servo
 * units become joint angles.
 *
 * Angles: 0..1023 units over 300 deg (AX-12A e-Manual: 0.29 deg/unit), so
 *   q [rad] = sign (units - zero_units) * SG_AX_RAD_PER_UNIT.
 * Torque -> command. The AX-12A is a position servo: it drives toward its goal with a torque
 * that grows with the position error (compliance slope, modelled as a stiffness k_s [N*m/rad])
 * and saturates at its torque limit (0..1023 = 0..100 % of the stall torque tau_stall).
 * To apply a joint torque tau at the present angle q:
 *   torque limit = ceil(|tau| / tau_stall * 1023)            (the servo never exceeds |tau|)
 *   goal         = q + overdrive * tau / k_s                   (overdrive > 1: the goal lies
 *                  far enough that the limit, not the slope, sets the torque even when the
 *                  true k_s is below the configured one by that factor)
 * clamped to the joint limits and to 0..1023. tau = 0 gives torque limit 0 (limp).
 * Present load (addr 40): bits 0-9 magnitude (of 1023 = stall), bit 10 set = CW direction;
 *   tau_load = -+ (magnitude / 1023) tau_stall, sign by `sign`.
 */
#ifndef SOFTGRASP_FW_SERVO_MAP_H
#define SOFTGRASP_FW_SERVO_MAP_H

#include <stdint.h>

#define SG_AX_UNITS_MAX 1023u
#define SG_AX_RAD_PER_UNIT 0.0051182676f /* (300 deg = 5.2359878 rad) / 1023 */
#define SG_AX_LOAD_DIR_BIT (1u << 10)

typedef struct sg_servo_joint_cfg {
  int8_t sign;                 /**< +1 or -1: servo positive rotation vs joint axis */
  uint16_t zero_units;         /**< servo units at q = 0 */
  float stiffness_Nm_per_rad;  /**< k_s of the compliance slope */
  float stall_torque_Nm;       /**< tau_stall at the supply voltage */
  float overdrive;             /**< > 1, see above */
} sg_servo_joint_cfg_t;

typedef struct sg_servo_cmd {
  uint16_t goal_units;         /**< goal position 0..1023 */
  uint16_t torque_limit_units; /**< torque limit 0..1023 */
} sg_servo_cmd_t;

float sg_servo_units_to_rad(const sg_servo_joint_cfg_t *c, uint16_t units);
uint16_t sg_servo_rad_to_units(const sg_servo_joint_cfg_t *c, float q_rad);
float sg_servo_load_to_Nm(const sg_servo_joint_cfg_t *c, uint16_t load_raw);
/** The torque mapping above. q_min/q_max: joint limits [rad]. */
sg_servo_cmd_t sg_servo_from_torque(const sg_servo_joint_cfg_t *c, float q_rad, float tau_Nm, float q_min, float q_max);
/** A position command with a torque cap (RELEASE), cap as a fraction of stall 0..1. */
sg_servo_cmd_t sg_servo_position(const sg_servo_joint_cfg_t *c, float q_goal_rad, float torque_fraction);

#endif

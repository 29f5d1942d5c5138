/* kinematics.h - forward kinematics and position Jacobian of one finger (a serial chain of
 * revolute and prismatic joints), from a configuration struct.
 *
 * Frames: H = hand (palm) frame, B = finger base, k = frame after joint k, T = fingertip.
 * Chain: R_H0 = R_HB, p_0 = p_HB; for joint k = 1..n (axis a_k and offset o_k in frame k-1):
 *   origin       c_k = p_{k-1} + R_{k-1} o_k
 *   revolute     R_k = R_{k-1} Rot(a_k, q_k),  p_k = c_k
 *   prismatic    R_k = R_{k-1},                p_k = c_k + R_{k-1} a_k q_k
 *   tip          p_HT = p_n + R_n t,  R_HT = R_n          (t: tip offset in frame n)
 * Rot(a, q) by Rodrigues: I + sin q [a]x + (1 - cos q) [a]x^2.
 * Position Jacobian J = d p_HT / d q (3 x n), world joint axis z_k = R_{k-1} a_k:
 *   revolute  J_k = z_k x (p_HT - c_k);   prismatic  J_k = z_k.
 * Units: metres, radians; q_k in rad (revolute) or m (prismatic).
 */
#ifndef SOFTGRASP_FW_KINEMATICS_H
#define SOFTGRASP_FW_KINEMATICS_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" { /* the host links the portable core too (comm, sim tests) */
#endif

#define SG_MAX_JOINTS 4u

typedef enum sg_joint_type { SG_JOINT_REVOLUTE = 0, SG_JOINT_PRISMATIC = 1 } sg_joint_type_t;

typedef struct sg_joint_cfg {
  sg_joint_type_t type;
  float offset_m[3]; /**< joint origin in the previous frame at q = 0 [m] */
  float axis[3];     /**< unit joint axis in the previous frame */
  float q_min, q_max; /**< joint limits [rad] or [m] */
} sg_joint_cfg_t;

typedef struct sg_chain_cfg {
  uint8_t n_joints;                     /**< 1..SG_MAX_JOINTS */
  sg_joint_cfg_t joint[SG_MAX_JOINTS];
  float p_HB_m[3];                      /**< finger base origin in the hand frame [m] */
  float R_HB[3][3];                     /**< finger base orientation in the hand frame */
  float tip_m[3];                       /**< fingertip contact centre in the last frame [m] */
  float R_TS[3][3];                     /**< F/T sensor frame S in the tip frame T */
} sg_chain_cfg_t;

/** Result of sg_fk. */
typedef struct sg_fk_out {
  float p_HT_m[3];                 /**< fingertip position, hand frame [m] */
  float R_HT[3][3];                /**< fingertip orientation, hand frame */
  float J[3][SG_MAX_JOINTS];       /**< position Jacobian d p_HT / d q [m/rad or m/m] */
} sg_fk_out_t;

/** Forward kinematics and Jacobian. q has cfg->n_joints entries. Returns 0, or -1 when the
 *  configuration is invalid (n_joints out of range); out is zeroed then. */
int sg_fk(const sg_chain_cfg_t *cfg, const float *q, sg_fk_out_t *out);

/** Joint torques tau = J^T F for a fingertip force F_H [N] (hand frame), n entries [N*m or N]. */
void sg_jacobian_transpose(const sg_fk_out_t *fk, uint8_t n_joints, const float F_H_N[3], float *tau);

/* Small vector helpers shared by the core (pure, inline). */
static inline float sg_dot3(const float a[3], const float b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void sg_cross3(const float a[3], const float b[3], float out[3]) {
  const float x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  out[0] = x; out[1] = y; out[2] = z;
}
static inline void sg_mat3_vec(const float R[3][3], const float v[3], float out[3]) {
  const float x = R[0][0] * v[0] + R[0][1] * v[1] + R[0][2] * v[2];
  const float y = R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2];
  const float z = R[2][0] * v[0] + R[2][1] * v[1] + R[2][2] * v[2];
  out[0] = x; out[1] = y; out[2] = z;
}
void sg_mat3_mul(const float A[3][3], const float B[3][3], float out[3][3]);
/** Rodrigues rotation about unit axis a by angle q [rad]. */
void sg_rot_axis(const float a[3], float q_rad, float R[3][3]);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif

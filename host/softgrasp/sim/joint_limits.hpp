#pragma once
// Joint limits in the dynamics: a stiff, critically damped spring-damper beyond each limit, a
// penalty the adaptive integrator resolves like the contact springs (no constraint solver).
//
// Law (per joint, q in [q_min, q_max] of hand_model.hpp):
//   q > q_max:  tau_lim = min(0, -k (q - q_max) - b qd)
//   q < q_min:  tau_lim = max(0, -k (q - q_min) - b qd)
//   otherwise 0.
// The clamp lets a limit only push back (the damper never pulls the joint into the limit when
// it leaves fast); the spring stores (1/2) k (q - q_lim)^2, which total_energy counts. Inside the
// limits the term is exactly zero, so a motion that never reaches a limit is unchanged.
// Power: tau_lim qd = -d/dt((1/2) k x^2) - b qd^2 while unclamped, and 0 <= -d/dt((1/2) k x^2)
// while clamped (the joint is leaving: x qd < 0): the limit never creates energy. The clamp
// releases a joint that leaves while the damper would pull: at zeta = 1 an impact at v0 leaves
// at v0 e^-2 (x = -v0 t e^(-wt) until wt = 2), a restitution of 0.14.
// The undamped spring's force is only C0 at the limit; an embedded error estimate underrates a
// step across that kink (~4e-4 of the energy per bounce at 0.5 ms steps), the damping dwarfs it.
//
// Stiffness and damping as Drake's MultibodyPlant chooses its joint-limit penalty parameters
// (multibody_plant.cc, JointLimitsPenaltyParametersEstimator): the joint against its limit is a
// harmonic oscillator m q'' + b q' + k q = 0 of period tau0 and damping ratio zeta = 1,
//   omega0 = 2 pi / tau0,   k = m omega0^2,   b = 2 zeta sqrt(k m) = 2 zeta m omega0.
// Drake ties tau0 to its discrete time step; here the integrator is continuous and adaptive, so
// tau0 is a model constant: 10 ms by default (omega0 = 628 rad/s, inside the 1e2-1.5e3 rad/s
// band the contact springs already set, so a limit does not make the system stiffer; the
// overshoot under a load tau is tau / k, e.g. 0.6 mrad for 1 N m on the LLR swing joint). For
// the inertia m Drake takes the body's own; a serial chain's joint moves the whole outboard
// subtree, so m = M_ii(q_home), the joint's diagonal entry of the mass matrix (CRBA) at home.

#include <Eigen/Core>
#include <vector>

#include "softgrasp/sim/hand_model.hpp"

namespace softgrasp {

struct JointLimitParams {
  bool enabled = true;
  double time_scale_s = 0.01;   ///< tau0, period of the limit oscillator [s]
  double damping_ratio = 1.0;   ///< zeta (1: critically damped, a "hard" stop)
};

/// Per joint of one finger: stiffness k [N m/rad or N/m] and damping b [N m s/rad or N s/m].
struct JointLimitModel {
  Eigen::VectorXd k, b;
};

/// Checks the parameters (time_scale_s > 0, damping_ratio >= 0; std::invalid_argument) and
/// derives k and b from the finger's mass matrix at q_home.
JointLimitModel make_joint_limit_model(const FingerModel& finger, const JointLimitParams& params);

/// Adds the limit torques at (q, qd) to tau (sizes: the finger's joints).
void add_joint_limit_torques(const FingerModel& finger, const JointLimitModel& lim, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd, Eigen::VectorXd& tau);

/// Elastic energy stored in the limit springs at q [J].
double joint_limit_energy(const FingerModel& finger, const JointLimitModel& lim, const Eigen::VectorXd& q);

}  // namespace softgrasp

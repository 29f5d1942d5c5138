#pragma once
// Kinematics and rigid-body dynamics of one finger, a serial chain of revolute/prismatic joints
// (proposal A.1 forward kinematics and Jacobian; A.14-A.17 joint-space dynamics
// M(q) qdd + C(q, qd) qd + g(q) = tau - J^T f). Algorithms as in Featherstone, "Rigid Body
// Dynamics Algorithms" (2008): RNEA (ch. 5.3), CRBA (ch. 6.2), with spatial quantities
// expressed in world-aligned axes at each link's frame origin.
//
// Pinocchio style: a const FingerModel and a mutable FingerData built by make_finger_data; the
// functions check vector sizes at entry and throw std::invalid_argument naming the finger.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "softgrasp/sim/hand_model.hpp"

namespace softgrasp {

/// Workspace for one finger, sized by make_finger_data.
struct FingerData {
  std::vector<Eigen::Isometry3d> X_world_joint;      ///< pose of each joint (child link) frame in world (after FK)
  Eigen::Vector3d p_world_tip_m = Eigen::Vector3d::Zero();  ///< tip centre in world [m]
  /// Rows 0-2: linear velocity of the tip centre; rows 3-5: angular velocity of the last link;
  /// world frame. Columns: joints.
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_world_tip;
  Eigen::MatrixXd M;  ///< joint-space mass matrix (after mass_matrix)
  Eigen::VectorXd h;  ///< bias C(q,qd) qd + g(q) (after bias_forces), joint friction excluded

  // Scratch (world axes): joint axes, link COMs, spatial velocities/accelerations/forces.
  std::vector<Eigen::Vector3d> axis_world;
  std::vector<Eigen::Vector3d> p_world_com_m;
  std::vector<Eigen::Matrix3d> I_world;      ///< link inertia about its COM, world axes (R I R^T)
  std::vector<Eigen::Vector3d> w, v, wd, vd;  ///< link angular/linear velocity and acceleration of the COM
  std::vector<Eigen::Vector3d> f, n;          ///< force / moment transmitted through each joint (about joint origin)
  Eigen::VectorXd tau_scratch, zero_scratch;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
};

FingerData make_finger_data(const FingerModel& finger);

/// Fills X_world_joint and p_world_tip_m.
void forward_kinematics(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q);

/// Fills J_world_tip (runs forward_kinematics first).
void tip_jacobian(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q);

/// Linear velocity of the tip centre in world [m/s] (J_world_tip rows 0-2 times qd).
Eigen::Vector3d tip_velocity(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd);

/// Recursive Newton-Euler inverse dynamics: tau = M(q) qdd + C(q,qd) qd + g(q); joint friction
/// (damping) NOT included. g_world_mps2 is the gravity vector (e.g. (0,0,-9.81)).
void rnea(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
          const Eigen::VectorXd& qdd, const Eigen::Vector3d& g_world_mps2, Eigen::VectorXd& tau);

/// Composite rigid body algorithm -> data.M (symmetric positive definite).
void mass_matrix(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q);

/// data.h = rnea(q, qd, 0, g).
void bias_forces(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                 const Eigen::Vector3d& g_world_mps2);

/// Solves M qdd = tau - h - damping .* qd (LDLT). Fills data.M and data.h too.
void forward_dynamics(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& qd, const Eigen::VectorXd& tau, const Eigen::Vector3d& g_world_mps2,
                      Eigen::VectorXd& qdd);

/// forward_dynamics on the kinematics already in `data` (from forward_kinematics or
/// tip_jacobian at the same q: the simulator's right-hand side computes them once per finger).
void forward_dynamics_at_kinematics(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& qd,
                                    const Eigen::VectorXd& tau, const Eigen::Vector3d& g_world_mps2,
                                    Eigen::VectorXd& qdd);

/// Kinetic energy 1/2 sum_i (m_i |v_ci|^2 + w_i^T R I R^T w_i) [J].
double kinetic_energy(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& qd);

/// Potential energy -sum_i m_i g . p_ci [J] (zero at the world origin).
double potential_energy(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q,
                        const Eigen::Vector3d& g_world_mps2);

}  // namespace softgrasp

#pragma once
// The grasped object as a free rigid body with six degrees of freedom (proposal A.1: q0 in R^6,
// frame B at pose (R0, d0) in W; A.14 for i = 0). Orientation is a unit quaternion (no
// singular Euler angles); velocities are world-frame. Newton-Euler about the centre of mass,
// with the body inertia tensor rotated into the world: I_W = R0 I_B R0^T,
//   m dv/dt = F + m g,     I_W dw/dt = T - w x (I_W w)        (Euler's equations, world axes)
// which is A.14 for the object: D0 = diag(m, I_W), C0 qd0 = (0, w x I_W w), G0 = -m g.
// The body frame's origin is the centre of mass (superquadric centroid).

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace softgrasp {

/// Mass properties of the object (const model).
struct RigidBodyModel {
  double mass_kg = 1.0;
  Eigen::Matrix3d inertia_B_kg_m2 = Eigen::Matrix3d::Identity() * 1e-3;  ///< about the COM, body axes
};

/// Checks mass > 0 and a symmetric positive definite inertia; throws std::invalid_argument.
RigidBodyModel make_rigid_body(double mass_kg, const Eigen::Matrix3d& inertia_B_kg_m2);

/// Pose and twist. 13 numbers when packed: p (3), q (w, x, y, z), v (3), w (3).
struct RigidBodyState {
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();          ///< d0: COM position in W [m]
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  ///< R0: orientation of B in W
  Eigen::Vector3d v_W_m_s = Eigen::Vector3d::Zero();        ///< COM velocity in W [m/s]
  Eigen::Vector3d w_W_rad_s = Eigen::Vector3d::Zero();      ///< angular velocity in W [rad/s]
};

inline constexpr int kRigidBodyStateSize = 13;

void pack(const RigidBodyState& s, double* y);
/// Unpacks and normalises the quaternion (integrators do not keep it unit).
RigidBodyState unpack_rigid_body(const double* y);

/// Time derivative of the packed state under the world wrench (F, T about the COM) and gravity:
/// dp = v, dq = (1/2) (0, w) * q, dv = F/m + g, dw = I_W^-1 (T - w x I_W w).
void rigid_body_derivative(const RigidBodyModel& m, const RigidBodyState& s, const Eigen::Vector3d& F_W_N,
                           const Eigen::Vector3d& T_W_Nm, const Eigen::Vector3d& g_W_m_s2, double* dy);

/// Kinetic energy (1/2) m v^2 + (1/2) w^T I_W w [J].
double kinetic_energy(const RigidBodyModel& m, const RigidBodyState& s);

/// Velocity of the body-fixed material point currently at world position x [m/s].
inline Eigen::Vector3d point_velocity(const RigidBodyState& s, const Eigen::Vector3d& x_W_m) {
  return s.v_W_m_s + s.w_W_rad_s.cross(x_W_m - s.p_W_m);
}

/// Rotation angle between two orientations [rad], in [0, pi].
double rotation_angle_rad(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace softgrasp

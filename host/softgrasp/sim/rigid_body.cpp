#include "softgrasp/sim/rigid_body.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace softgrasp {

RigidBodyModel make_rigid_body(double mass_kg, const Eigen::Matrix3d& I) {
  if (!(mass_kg > 0.0) || !std::isfinite(mass_kg))
    throw std::invalid_argument("object mass must be finite and > 0 kg");
  if (!I.allFinite() || (I - I.transpose()).norm() > 1e-9 * I.norm())
    throw std::invalid_argument("object inertia tensor must be finite and symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  if (!(es.eigenvalues().minCoeff() > 0.0))
    throw std::invalid_argument("object inertia tensor must be positive definite");
  return RigidBodyModel{mass_kg, I};
}

void pack(const RigidBodyState& s, double* y) {
  for (int i = 0; i < 3; ++i) y[i] = s.p_W_m[i];
  y[3] = s.q_WB.w();
  y[4] = s.q_WB.x();
  y[5] = s.q_WB.y();
  y[6] = s.q_WB.z();
  for (int i = 0; i < 3; ++i) y[7 + i] = s.v_W_m_s[i];
  for (int i = 0; i < 3; ++i) y[10 + i] = s.w_W_rad_s[i];
}

RigidBodyState unpack_rigid_body(const double* y) {
  RigidBodyState s;
  s.p_W_m = Eigen::Vector3d(y[0], y[1], y[2]);
  s.q_WB = Eigen::Quaterniond(y[3], y[4], y[5], y[6]);
  const double n = s.q_WB.norm();
  if (n > 0.0) s.q_WB.coeffs() /= n;
  s.v_W_m_s = Eigen::Vector3d(y[7], y[8], y[9]);
  s.w_W_rad_s = Eigen::Vector3d(y[10], y[11], y[12]);
  return s;
}

void rigid_body_derivative(const RigidBodyModel& m, const RigidBodyState& s, const Eigen::Vector3d& F,
                           const Eigen::Vector3d& T, const Eigen::Vector3d& g, double* dy) {
  for (int i = 0; i < 3; ++i) dy[i] = s.v_W_m_s[i];
  // dq/dt = (1/2) (0, w) (x) q, w in world axes (left multiplication).
  const Eigen::Quaterniond& q = s.q_WB;
  const Eigen::Vector3d& w = s.w_W_rad_s;
  dy[3] = -0.5 * (w.x() * q.x() + w.y() * q.y() + w.z() * q.z());
  dy[4] = 0.5 * (w.x() * q.w() + w.y() * q.z() - w.z() * q.y());
  dy[5] = 0.5 * (w.y() * q.w() + w.z() * q.x() - w.x() * q.z());
  dy[6] = 0.5 * (w.z() * q.w() + w.x() * q.y() - w.y() * q.x());
  const Eigen::Vector3d a = F / m.mass_kg + g;
  for (int i = 0; i < 3; ++i) dy[7 + i] = a[i];
  const Eigen::Matrix3d R = q.toRotationMatrix();
  const Eigen::Matrix3d I_W = R * m.inertia_B_kg_m2 * R.transpose();
  const Eigen::Vector3d alpha = I_W.llt().solve(T - w.cross(I_W * w));
  for (int i = 0; i < 3; ++i) dy[10 + i] = alpha[i];
}

double kinetic_energy(const RigidBodyModel& m, const RigidBodyState& s) {
  const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
  const Eigen::Vector3d w_B = R.transpose() * s.w_W_rad_s;
  return 0.5 * m.mass_kg * s.v_W_m_s.squaredNorm() + 0.5 * w_B.dot(m.inertia_B_kg_m2 * w_B);
}

double rotation_angle_rad(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

}  // namespace softgrasp

#include "softgrasp/sim/joint_limits.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "softgrasp/sim/chain_dynamics.hpp"

namespace softgrasp {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

JointLimitModel make_joint_limit_model(const FingerModel& finger, const JointLimitParams& p) {
  if (!(p.time_scale_s > 0.0) || !std::isfinite(p.time_scale_s))
    throw std::invalid_argument("joint limit time scale must be finite and > 0 s");
  if (!(p.damping_ratio >= 0.0) || !std::isfinite(p.damping_ratio))
    throw std::invalid_argument("joint limit damping ratio must be finite and >= 0");
  const int n = finger.dofs();
  JointLimitModel lim;
  lim.k = Eigen::VectorXd::Zero(n);
  lim.b = Eigen::VectorXd::Zero(n);
  if (!p.enabled) return lim;
  FingerData d = make_finger_data(finger);
  Eigen::VectorXd q(n);
  for (int j = 0; j < n; ++j) q[j] = finger.joints[static_cast<size_t>(j)].q_home;
  mass_matrix(finger, d, q);
  const double w0 = 2.0 * kPi / p.time_scale_s;
  for (int j = 0; j < n; ++j) {
    const double m = d.M(j, j);  // > 0: M is positive definite (validate)
    lim.k[j] = m * w0 * w0;
    lim.b[j] = 2.0 * p.damping_ratio * m * w0;
  }
  return lim;
}

void add_joint_limit_torques(const FingerModel& finger, const JointLimitModel& lim, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd, Eigen::VectorXd& tau) {
  for (int j = 0; j < finger.dofs(); ++j) {
    const JointModel& jm = finger.joints[static_cast<size_t>(j)];
    if (q[j] > jm.q_max)
      tau[j] += std::min(0.0, -lim.k[j] * (q[j] - jm.q_max) - lim.b[j] * qd[j]);
    else if (q[j] < jm.q_min)
      tau[j] += std::max(0.0, -lim.k[j] * (q[j] - jm.q_min) - lim.b[j] * qd[j]);
  }
}

double joint_limit_energy(const FingerModel& finger, const JointLimitModel& lim, const Eigen::VectorXd& q) {
  double E = 0.0;
  for (int j = 0; j < finger.dofs(); ++j) {
    const JointModel& jm = finger.joints[static_cast<size_t>(j)];
    const double x = q[j] > jm.q_max ? q[j] - jm.q_max : (q[j] < jm.q_min ? q[j] - jm.q_min : 0.0);
    E += 0.5 * lim.k[j] * x * x;
  }
  return E;
}

}  // namespace softgrasp

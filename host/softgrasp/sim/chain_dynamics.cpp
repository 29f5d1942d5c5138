#include "softgrasp/sim/chain_dynamics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace softgrasp {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

void check_data(const FingerModel& f, const FingerData& d) {
  const size_t n = f.joints.size();
  if (d.X_world_joint.size() != n || d.axis_world.size() != n || d.w.size() != n)
    throw std::invalid_argument("finger '" + f.name + "': FingerData was made for " +
                                std::to_string(d.X_world_joint.size()) + " joints, the finger has " +
                                std::to_string(n) + " (use make_finger_data of this finger)");
}

void check_size(const FingerModel& f, const Eigen::VectorXd& v, const char* what) {
  if (v.size() != f.dofs())
    throw std::invalid_argument("finger '" + f.name + "': " + what + " has " + std::to_string(v.size()) +
                                " entries, expected " + std::to_string(f.dofs()) + " (one per joint)");
}

/// Forward kinematics plus the world-frame link quantities every algorithm below uses: joint
/// axes z_i, link COMs c_i, link inertias I_i^W = R_i I_i R_i^T (shared by CRBA and RNEA).
/// Frame origin P_i (= X_world_joint[i].translation()) lies on the joint axis for both joint
/// types. Written with 3x3 rotations and translations rather than Isometry3d products (which
/// Eigen evaluates out of line); the joint's own motion is Rodrigues' rotation
/// R(q) = c I + s [a]x + (1 - c) a a^T about the unit axis a, or the translation a q.
void kinematics(const FingerModel& f, FingerData& d, const Eigen::VectorXd& q) {
  Matrix3d R = f.X_world_base.linear();
  Vector3d p = f.X_world_base.translation();
  for (int i = 0; i < f.dofs(); ++i) {
    const size_t u = static_cast<size_t>(i);
    const JointModel& j = f.joints[u];
    p += R * j.X_parent_joint.translation();
    R = (R * j.X_parent_joint.linear()).eval();
    const Vector3d z = R * j.axis;  // unchanged by the joint's own motion
    d.axis_world[u] = z;
    if (j.type == JointType::kRevolute) {
      const double c = std::cos(q[i]), s = std::sin(q[i]);
      const Vector3d& a = j.axis;
      Matrix3d Rq = (1.0 - c) * (a * a.transpose());
      Rq.diagonal().array() += c;
      Rq(0, 1) -= s * a.z();
      Rq(1, 0) += s * a.z();
      Rq(0, 2) += s * a.y();
      Rq(2, 0) -= s * a.y();
      Rq(1, 2) -= s * a.x();
      Rq(2, 1) += s * a.x();
      R = (R * Rq).eval();
    } else {
      p += z * q[i];
    }
    Eigen::Isometry3d& X = d.X_world_joint[u];
    X.linear() = R;
    X.translation() = p;
    d.p_world_com_m[u] = R * j.com_m + p;
    d.I_world[u] = R * j.inertia_kg_m2 * R.transpose();
  }
  d.p_world_tip_m = R * f.tip.center_m + p;
}

/// Newton-Euler recursion with world-aligned vectors (Luh, Walker, Paul 1980; the vector form
/// of Featherstone's RNEA, RBDA Table 5.1). Outward: link angular velocity w_i and
/// acceleration wd_i, frame-origin velocity/acceleration, COM acceleration; gravity enters as
/// a base acceleration -g. Inward: force f_i and moment n_i (about P_i) that link i-1 exerts on
/// link i through joint i; tau_i is their component along the joint's motion axis.
void newton_euler(const FingerModel& f, FingerData& d, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                  const Vector3d& g, Eigen::VectorXd& tau) {
  const int n = f.dofs();
  Vector3d w_prev = Vector3d::Zero(), wd_prev = Vector3d::Zero();
  Vector3d vP_prev = Vector3d::Zero(), aP_prev = -g;  // base frame origin, fixed
  Vector3d P_prev = f.X_world_base.translation();
  for (int i = 0; i < n; ++i) {
    const size_t u = static_cast<size_t>(i);
    const JointModel& j = f.joints[u];
    const Vector3d& z = d.axis_world[u];
    const Vector3d P = d.X_world_joint[u].translation();
    const Vector3d r = P - P_prev;  // fixed in link i-1, plus z q_i for a prismatic joint
    Vector3d vP = vP_prev + w_prev.cross(r);
    Vector3d aP = aP_prev + wd_prev.cross(r) + w_prev.cross(w_prev.cross(r));
    Vector3d w = w_prev, wd = wd_prev;
    if (j.type == JointType::kRevolute) {
      w += z * qd[i];
      wd += z * qdd[i] + w_prev.cross(z) * qd[i];  // z rotates with link i-1
    } else {
      vP += z * qd[i];
      aP += z * qdd[i] + 2.0 * w_prev.cross(z) * qd[i];  // Coriolis of the sliding joint
    }
    const Vector3d s = d.p_world_com_m[u] - P;
    d.w[u] = w;
    d.wd[u] = wd;
    d.v[u] = vP + w.cross(s);                                // COM velocity
    d.vd[u] = aP + wd.cross(s) + w.cross(w.cross(s));        // COM acceleration (incl. -g)
    w_prev = w;
    wd_prev = wd;
    vP_prev = vP;
    aP_prev = aP;
    P_prev = P;
  }
  tau.resize(n);
  Vector3d f_next = Vector3d::Zero(), n_next = Vector3d::Zero(), P_next = Vector3d::Zero();
  for (int i = n - 1; i >= 0; --i) {
    const size_t u = static_cast<size_t>(i);
    const JointModel& j = f.joints[u];
    const Matrix3d& Iw = d.I_world[u];
    const Vector3d P = d.X_world_joint[u].translation();
    const Vector3d s = d.p_world_com_m[u] - P;
    const Vector3d F = j.mass_kg * d.vd[u];
    const Vector3d N = Iw * d.wd[u] + d.w[u].cross(Iw * d.w[u]);
    d.f[u] = F + f_next;
    d.n[u] = N + n_next + s.cross(F) + (i + 1 < n ? (P_next - P).cross(f_next) : Vector3d::Zero());
    tau[i] = j.type == JointType::kRevolute ? d.axis_world[u].dot(d.n[u]) : d.axis_world[u].dot(d.f[u]);
    f_next = d.f[u];
    n_next = d.n[u];
    P_next = P;
  }
}

}  // namespace

FingerData make_finger_data(const FingerModel& finger) {
  const size_t n = finger.joints.size();
  const int m = finger.dofs();
  FingerData d;
  d.X_world_joint.assign(n, Eigen::Isometry3d::Identity());
  d.J_world_tip = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, m);
  d.M = Eigen::MatrixXd::Zero(m, m);
  d.h = Eigen::VectorXd::Zero(m);
  d.axis_world.assign(n, Vector3d::Zero());
  d.p_world_com_m.assign(n, Vector3d::Zero());
  d.I_world.assign(n, Matrix3d::Zero());
  d.w.assign(n, Vector3d::Zero());
  d.v.assign(n, Vector3d::Zero());
  d.wd.assign(n, Vector3d::Zero());
  d.vd.assign(n, Vector3d::Zero());
  d.f.assign(n, Vector3d::Zero());
  d.n.assign(n, Vector3d::Zero());
  d.tau_scratch = Eigen::VectorXd::Zero(m);
  d.zero_scratch = Eigen::VectorXd::Zero(m);
  // Factor the identity once so the decomposition's status (m_info) is set: Eigen 3.4 leaves it
  // uninitialised until compute(), and copying this workspace would read it (UBSan caught that).
  d.ldlt.compute(Eigen::MatrixXd::Identity(m, m));
  return d;
}

void forward_kinematics(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q) {
  check_data(finger, data);
  check_size(finger, q, "q");
  kinematics(finger, data, q);
}

void tip_jacobian(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q) {
  forward_kinematics(finger, data, q);
  // A.1: column i = (z_i x (p_tip - P_i); z_i) for a revolute joint, (z_i; 0) for a prismatic one.
  for (int i = 0; i < finger.dofs(); ++i) {
    const size_t u = static_cast<size_t>(i);
    const Vector3d& z = data.axis_world[u];
    if (finger.joints[u].type == JointType::kRevolute) {
      data.J_world_tip.col(i).head<3>() = z.cross(data.p_world_tip_m - data.X_world_joint[u].translation());
      data.J_world_tip.col(i).tail<3>() = z;
    } else {
      data.J_world_tip.col(i).head<3>() = z;
      data.J_world_tip.col(i).tail<3>().setZero();
    }
  }
}

Eigen::Vector3d tip_velocity(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd) {
  check_size(finger, qd, "qd");
  tip_jacobian(finger, data, q);
  return data.J_world_tip.topRows<3>() * qd;
}

void rnea(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
          const Eigen::VectorXd& qdd, const Eigen::Vector3d& g_world_mps2, Eigen::VectorXd& tau) {
  check_data(finger, data);
  check_size(finger, q, "q");
  check_size(finger, qd, "qd");
  check_size(finger, qdd, "qdd");
  if (&tau == &q || &tau == &qd || &tau == &qdd)
    throw std::invalid_argument("finger '" + finger.name + "': rnea output tau aliases an input");
  kinematics(finger, data, q);
  newton_euler(finger, data, qd, qdd, g_world_mps2, tau);
  for (int i = 0; i < finger.dofs(); ++i) tau[i] += finger.joints[static_cast<size_t>(i)].armature * qdd[i];
}

namespace {

/// CRBA on the kinematics already in `data` (see mass_matrix).
void composite_rigid_body(const FingerModel& finger, FingerData& data) {
  // Composite rigid body algorithm (Featherstone RBDA 6.2) in world-aligned vectors: walking
  // inward, the subtree i..n-1 is one rigid body of mass mc, COM cc and rotational inertia Ic
  // about cc. Unit motion of joint i moves it with twist S_i; its momentum is
  //   revolute:  p = mc z_i x (cc - P_i),  L_cc = Ic z_i;      prismatic: p = mc z_i, L_cc = 0,
  // and M(k, i) (k <= i) is the generalised momentum of joint k: z_k . (L_cc + (cc - P_k) x p)
  // for a revolute k, z_k . p for a prismatic k.
  const int n = finger.dofs();
  double mc = 0.0;
  Vector3d cc = Vector3d::Zero();
  Matrix3d Ic = Matrix3d::Zero();
  for (int i = n - 1; i >= 0; --i) {
    const size_t u = static_cast<size_t>(i);
    const JointModel& j = finger.joints[u];
    const Vector3d& ci = data.p_world_com_m[u];
    const double m_new = mc + j.mass_kg;
    const Vector3d c_new = (mc * cc + j.mass_kg * ci) / m_new;  // m_new > 0 (validate: every mass > 0)
    const Vector3d d1 = cc - c_new, d2 = ci - c_new;
    Ic = Ic + mc * (d1.squaredNorm() * Matrix3d::Identity() - d1 * d1.transpose()) +
         data.I_world[u] + j.mass_kg * (d2.squaredNorm() * Matrix3d::Identity() - d2 * d2.transpose());
    mc = m_new;
    cc = c_new;
    const Vector3d& zi = data.axis_world[u];
    Vector3d p, L;
    if (j.type == JointType::kRevolute) {
      p = mc * zi.cross(cc - data.X_world_joint[u].translation());
      L = Ic * zi;
    } else {
      p = mc * zi;
      L.setZero();
    }
    for (int k = 0; k <= i; ++k) {
      const size_t v = static_cast<size_t>(k);
      const Vector3d& zk = data.axis_world[v];
      const double Mki = finger.joints[v].type == JointType::kRevolute
                             ? zk.dot(L + (cc - data.X_world_joint[v].translation()).cross(p))
                             : zk.dot(p);
      data.M(k, i) = Mki;
      data.M(i, k) = Mki;
    }
  }
  for (int i = 0; i < n; ++i) data.M(i, i) += finger.joints[static_cast<size_t>(i)].armature;  // rotor J_r N^2
}

/// M qdd = tau - h - damping .* qd on the kinematics already in `data`.
void solve_forward_dynamics(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& qd,
                            const Eigen::VectorXd& tau, const Eigen::Vector3d& g_world_mps2, Eigen::VectorXd& qdd) {
  composite_rigid_body(finger, data);
  data.zero_scratch.setZero(finger.dofs());
  newton_euler(finger, data, qd, data.zero_scratch, g_world_mps2, data.h);
  // A.14: D qdd + C qd + G + fric(qd) = tau, fric = viscous joint damping (Table A.1 "fric").
  data.tau_scratch = tau - data.h;
  for (int i = 0; i < finger.dofs(); ++i) data.tau_scratch[i] -= finger.joints[static_cast<size_t>(i)].damping * qd[i];
  if (finger.dofs() == 3) {
    // Three joints (every preset, the hold test's Cartesian tips): a fixed-size LDLT on the
    // stack, the same factorisation as the dynamic one without its heap and loop overhead.
    const Eigen::LDLT<Eigen::Matrix3d> ldlt3(Eigen::Matrix3d(data.M));
    qdd.resize(3);
    qdd = ldlt3.solve(Eigen::Vector3d(data.tau_scratch));
  } else {
    data.ldlt.compute(data.M);
    qdd = data.ldlt.solve(data.tau_scratch);
  }
}

}  // namespace

void mass_matrix(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q) {
  check_data(finger, data);
  check_size(finger, q, "q");
  kinematics(finger, data, q);
  composite_rigid_body(finger, data);
}

void bias_forces(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                 const Eigen::Vector3d& g_world_mps2) {
  check_data(finger, data);
  check_size(finger, q, "q");
  check_size(finger, qd, "qd");
  data.zero_scratch.setZero(finger.dofs());
  kinematics(finger, data, q);
  newton_euler(finger, data, qd, data.zero_scratch, g_world_mps2, data.h);
}

void forward_dynamics(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& qd, const Eigen::VectorXd& tau, const Eigen::Vector3d& g_world_mps2,
                      Eigen::VectorXd& qdd) {
  check_data(finger, data);
  check_size(finger, q, "q");
  check_size(finger, qd, "qd");
  check_size(finger, tau, "tau");
  if (&qdd == &q || &qdd == &qd || &qdd == &tau)
    throw std::invalid_argument("finger '" + finger.name + "': forward_dynamics output qdd aliases an input");
  kinematics(finger, data, q);  // once for both CRBA and RNEA
  solve_forward_dynamics(finger, data, qd, tau, g_world_mps2, qdd);
}

void forward_dynamics_at_kinematics(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& qd,
                                    const Eigen::VectorXd& tau, const Eigen::Vector3d& g_world_mps2,
                                    Eigen::VectorXd& qdd) {
  check_data(finger, data);
  check_size(finger, qd, "qd");
  check_size(finger, tau, "tau");
  if (&qdd == &qd || &qdd == &tau)
    throw std::invalid_argument("finger '" + finger.name + "': forward_dynamics output qdd aliases an input");
  solve_forward_dynamics(finger, data, qd, tau, g_world_mps2, qdd);
}

double kinetic_energy(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& qd) {
  check_data(finger, data);
  check_size(finger, q, "q");
  check_size(finger, qd, "qd");
  data.zero_scratch.setZero(finger.dofs());
  kinematics(finger, data, q);
  newton_euler(finger, data, qd, data.zero_scratch, Vector3d::Zero(), data.tau_scratch);  // fills w, v
  double T = 0.0;
  for (int i = 0; i < finger.dofs(); ++i) {
    const size_t u = static_cast<size_t>(i);
    const JointModel& j = finger.joints[u];
    const Matrix3d R = data.X_world_joint[u].linear();
    const Vector3d wl = R.transpose() * data.w[u];  // angular velocity in the link frame
    T += 0.5 * (j.mass_kg * data.v[u].squaredNorm() + wl.dot(j.inertia_kg_m2 * wl) + j.armature * qd[i] * qd[i]);
  }
  return T;
}

double potential_energy(const FingerModel& finger, FingerData& data, const Eigen::VectorXd& q,
                        const Eigen::Vector3d& g_world_mps2) {
  forward_kinematics(finger, data, q);
  double V = 0.0;
  for (int i = 0; i < finger.dofs(); ++i)
    V -= finger.joints[static_cast<size_t>(i)].mass_kg * g_world_mps2.dot(data.p_world_com_m[static_cast<size_t>(i)]);
  return V;
}

}  // namespace softgrasp

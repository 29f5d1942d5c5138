// Tests for sim/chain_dynamics: every quantity against a second, independent derivation —
// closed-form trigonometry, central finite differences of forward kinematics, the Jacobian form
// of the mass matrix, the Lagrangian form of the bias forces, energy conservation under RK4,
// and pendulum / slider results by hand.
#include <functional>

#include "sg_test.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/sim/chain_dynamics.hpp"
#include "softgrasp/sim/hand_presets.hpp"

using namespace softgrasp;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

static constexpr double kPi = 3.14159265358979323846;
static const Vector3d kG(0, 0, -9.81);

// ---------------------------------------------------------------------------------------------
// Fixtures

static JointModel revolute_z(const char* name, const Vector3d& offset, double m, const Vector3d& com) {
  JointModel j;
  j.name = name;
  j.type = JointType::kRevolute;
  j.X_parent_joint.translation() = offset;
  j.axis = Vector3d::UnitZ();
  j.q_min = -kPi;
  j.q_max = kPi;
  j.mass_kg = m;
  j.com_m = com;
  j.inertia_kg_m2 = Vector3d(1e-4, 2e-4, 2.5e-4).asDiagonal();
  return j;
}

/// Planar chain in the base x-y plane: joint k about z, offset L_{k-1} along x; tip L_n along x.
static FingerModel planar_chain(const std::vector<double>& L) {
  FingerModel f;
  f.name = "planar";
  for (size_t k = 0; k < L.size(); ++k)
    f.joints.push_back(revolute_z(("j" + std::to_string(k)).c_str(), Vector3d(k == 0 ? 0.0 : L[k - 1], 0, 0), 0.1,
                                  Vector3d(L[k] / 2, 0, 0)));
  f.tip.center_m = Vector3d(L.back(), 0, 0);
  return f;
}

static Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

/// A general chain: random joint types, axes, offsets and fixed rotations, masses, COMs and full
/// (non-diagonal) inertias — exercises every term the presets' simple geometry leaves at zero.
static FingerModel random_chain(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1, 1), pos(0.5, 1.5);
  FingerModel f;
  f.name = "random";
  f.X_world_base.linear() = random_rotation(rng);
  f.X_world_base.translation() = 0.1 * Vector3d(u(rng), u(rng), u(rng));
  for (int k = 0; k < n; ++k) {
    JointModel j;
    j.name = "j" + std::to_string(k);
    j.type = (k % 3 == 1) ? JointType::kPrismatic : JointType::kRevolute;
    j.X_parent_joint.linear() = random_rotation(rng);
    j.X_parent_joint.translation() = 0.08 * Vector3d(u(rng), u(rng), u(rng));
    j.axis = Vector3d(u(rng), u(rng), u(rng)).normalized();
    j.q_min = -3;
    j.q_max = 3;
    j.mass_kg = 0.05 * pos(rng);
    j.com_m = 0.04 * Vector3d(u(rng), u(rng), u(rng));
    const Matrix3d R = random_rotation(rng);
    j.inertia_kg_m2 = R * Vector3d(1e-4 * pos(rng), 1e-4 * pos(rng), 1.5e-4 * pos(rng)).asDiagonal() * R.transpose();
    f.joints.push_back(j);
  }
  f.tip.center_m = 0.05 * Vector3d(u(rng), u(rng), u(rng));
  return f;
}

static VectorXd random_q(std::mt19937& rng, const FingerModel& f) {
  VectorXd q(f.dofs());
  for (int i = 0; i < f.dofs(); ++i) {
    const JointModel& j = f.joints[static_cast<size_t>(i)];
    q[i] = std::uniform_real_distribution<double>(j.q_min, j.q_max)(rng);
  }
  return q;
}

static VectorXd random_vec(std::mt19937& rng, int n, double scale) {
  VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = std::uniform_real_distribution<double>(-scale, scale)(rng);
  return v;
}

/// Every finger a suite checks: both presets' fingers and random general chains.
static std::vector<FingerModel> fingers_under_test() {
  std::vector<FingerModel> v;
  for (const std::string& name : hand_preset_names())
    for (const FingerModel& f : hand_preset(name).fingers) v.push_back(f);
  std::mt19937 rng(7);
  for (int n : {1, 2, 4, 6}) v.push_back(random_chain(rng, n));
  return v;
}

/// Angular velocity from two rotations a small step apart: R(+h) R(-h)^T ~ I + 2h [w]x.
static Vector3d omega_fd(const Matrix3d& Rp, const Matrix3d& Rm, double h) {
  const Matrix3d S = (Rp * Rm.transpose() - Rm * Rp.transpose()) / (4 * h);
  return Vector3d(S(2, 1), S(0, 2), S(1, 0));
}

struct FdJacobians {
  std::vector<MatrixXd> Jv;  ///< COM linear velocity Jacobians, per link
  std::vector<MatrixXd> Jw;  ///< angular velocity Jacobians, per link
  MatrixXd Jtip;             ///< 6 x n, tip centre linear + last-link angular
};

/// Central finite differences of forward kinematics (only forward_kinematics and the model's
/// COM offsets are used).
static FdJacobians fd_jacobians(const FingerModel& f, const VectorXd& q, double h) {
  FingerData d = make_finger_data(f);
  const int n = f.dofs();
  FdJacobians J;
  J.Jv.assign(static_cast<size_t>(n), MatrixXd::Zero(3, n));
  J.Jw.assign(static_cast<size_t>(n), MatrixXd::Zero(3, n));
  J.Jtip = MatrixXd::Zero(6, n);
  for (int c = 0; c < n; ++c) {
    VectorXd qp = q, qm = q;
    qp[c] += h;
    qm[c] -= h;
    forward_kinematics(f, d, qp);
    const std::vector<Eigen::Isometry3d> Xp = d.X_world_joint;
    const Vector3d tp = d.p_world_tip_m;
    forward_kinematics(f, d, qm);
    const std::vector<Eigen::Isometry3d> Xm = d.X_world_joint;
    const Vector3d tm = d.p_world_tip_m;
    for (int i = 0; i < n; ++i) {
      const size_t u = static_cast<size_t>(i);
      J.Jv[u].col(c) = (Xp[u] * f.joints[u].com_m - Xm[u] * f.joints[u].com_m) / (2 * h);
      J.Jw[u].col(c) = omega_fd(Xp[u].linear(), Xm[u].linear(), h);
    }
    J.Jtip.col(c).head<3>() = (tp - tm) / (2 * h);
    J.Jtip.col(c).tail<3>() = omega_fd(Xp.back().linear(), Xm.back().linear(), h);
  }
  return J;
}

// ---------------------------------------------------------------------------------------------
// Kinematics

static void planar_chain_fk_matches_trigonometry(void** /*state*/) {
  // tip = sum_k L_k (cos(q_0 + .. + q_k), sin(q_0 + .. + q_k), 0)
  for (const std::vector<double>& L : {std::vector<double>{0.3, 0.2}, std::vector<double>{0.1, 0.07, 0.055}}) {
    FingerModel f = planar_chain(L);
    // A base pose moves the whole chain: p_world = R_base p_planar + t_base.
    f.X_world_base = make_pose(Vector3d(0.1, -0.2, 0.3), Vector3d(0, 0, 0.7));
    FingerData d = make_finger_data(f);
    std::mt19937 rng(1);
    for (int trial = 0; trial < 20; ++trial) {
      const VectorXd q = random_q(rng, f);
      forward_kinematics(f, d, q);
      double angle = 0;
      Vector3d p = Vector3d::Zero();
      for (size_t k = 0; k < L.size(); ++k) {
        angle += q[static_cast<int>(k)];
        p += L[k] * Vector3d(std::cos(angle), std::sin(angle), 0);
      }
      const Vector3d expect = f.X_world_base.linear() * p + f.X_world_base.translation();
      SG_ASSERT_NEAR((d.p_world_tip_m - expect).norm(), 0, 1e-14);
      // The last link frame is rotated by the yaw of the base plus the summed joint angles.
      const Matrix3d Rz = Eigen::AngleAxisd(0.7 + angle, Vector3d::UnitZ()).toRotationMatrix();
      SG_ASSERT_NEAR((d.X_world_joint.back().linear() - Rz).norm(), 0, 1e-13);
    }
  }
}

static void llr_finger_fk_matches_hand_formula(void** /*state*/) {
  // Proposal A.5 finger "right" (base at x = 0.25 m): slides y, z, swing about +y of a 0.2 m
  // rod hanging down: tip = (0.25 - 0.2 sin q3, q1, q2 - 0.2 cos q3). The "left" finger is its
  // mirror image through the y-z plane with y flipped (base yawed by pi): (-0.25 + 0.2 sin q3, -q1, q2 - 0.2 cos q3).
  const HandModel h = hand_preset("proposal_llr_2f");
  std::mt19937 rng(2);
  for (int side = 0; side < 2; ++side) {
    const FingerModel& f = h.fingers[static_cast<size_t>(side)];
    FingerData d = make_finger_data(f);
    for (int trial = 0; trial < 20; ++trial) {
      const VectorXd q = random_q(rng, f);
      forward_kinematics(f, d, q);
      const double sx = side == 0 ? 1.0 : -1.0;
      const Vector3d expect(sx * (0.25 - 0.2 * std::sin(q[2])), sx * q[0], q[1] - 0.2 * std::cos(q[2]));
      SG_ASSERT_NEAR((d.p_world_tip_m - expect).norm(), 0, 1e-14);
    }
  }
}

static void tip_jacobian_matches_finite_differences(void** /*state*/) {
  // Central differences with h = 1e-6: truncation ~ h^2 |d3p| ~ 1e-12, rounding ~ 1e-16/h ~ 1e-10.
  std::mt19937 rng(3);
  for (const FingerModel& f : fingers_under_test()) {
    FingerData d = make_finger_data(f);
    for (int trial = 0; trial < 10; ++trial) {
      const VectorXd q = random_q(rng, f);
      tip_jacobian(f, d, q);
      const FdJacobians fd = fd_jacobians(f, q, 1e-6);
      const double err = (MatrixXd(d.J_world_tip) - fd.Jtip).cwiseAbs().maxCoeff();
      SG_ASSERT_TRUE_MSG(err < 1e-8, "finger %s: |J - J_fd|max = %.3g", f.name.c_str(), err);
      // tip_velocity = J qd, and = the derivative of the tip position along qd.
      const VectorXd qd = random_vec(rng, f.dofs(), 1.0);
      const Vector3d v = tip_velocity(f, d, q, qd);
      forward_kinematics(f, d, q + 1e-6 * qd);
      const Vector3d pp = d.p_world_tip_m;
      forward_kinematics(f, d, q - 1e-6 * qd);
      SG_ASSERT_NEAR((v - (pp - d.p_world_tip_m) / 2e-6).norm(), 0, 1e-8);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Mass matrix

static void mass_matrix_is_spd_and_matches_jacobian_form(void** /*state*/) {
  // M = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i (Spong 7.4), Jacobians by differences.
  std::mt19937 rng(4);
  for (const FingerModel& f : fingers_under_test()) {
    FingerData d = make_finger_data(f);
    for (int trial = 0; trial < 5; ++trial) {
      const VectorXd q = random_q(rng, f);
      mass_matrix(f, d, q);
      const MatrixXd M = d.M;
      SG_ASSERT_NEAR((M - M.transpose()).norm(), 0, 1e-15);
      const double lmin = Eigen::SelfAdjointEigenSolver<MatrixXd>(M).eigenvalues()[0];
      SG_ASSERT_TRUE_MSG(lmin > 0, "finger %s: M has eigenvalue %.3g", f.name.c_str(), lmin);
      const FdJacobians J = fd_jacobians(f, q, 1e-6);
      forward_kinematics(f, d, q);
      MatrixXd Mj = MatrixXd::Zero(f.dofs(), f.dofs());
      for (int i = 0; i < f.dofs(); ++i) {
        const size_t u = static_cast<size_t>(i);
        const Matrix3d R = d.X_world_joint[u].linear();
        Mj += f.joints[u].mass_kg * J.Jv[u].transpose() * J.Jv[u] +
              J.Jw[u].transpose() * R * f.joints[u].inertia_kg_m2 * R.transpose() * J.Jw[u];
      }
      const double err = (M - Mj).cwiseAbs().maxCoeff() / M.cwiseAbs().maxCoeff();
      SG_ASSERT_TRUE_MSG(err < 1e-8, "finger %s: relative |M - M_jac| = %.3g", f.name.c_str(), err);
      // Kinetic energy, a third route: 1/2 qd^T M qd.
      const VectorXd qd = random_vec(rng, f.dofs(), 2.0);
      SG_ASSERT_REL(kinetic_energy(f, d, q, qd), 0.5 * qd.dot(M * qd), 1e-12);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Inverse and forward dynamics

static void rnea_equals_mass_matrix_times_qdd_plus_bias(void** /*state*/) {
  std::mt19937 rng(5);
  for (const FingerModel& f : fingers_under_test()) {
    FingerData d = make_finger_data(f);
    for (int trial = 0; trial < 5; ++trial) {
      const VectorXd q = random_q(rng, f), qd = random_vec(rng, f.dofs(), 2.0), qdd = random_vec(rng, f.dofs(), 5.0);
      VectorXd tau;
      rnea(f, d, q, qd, qdd, kG, tau);
      mass_matrix(f, d, q);
      bias_forces(f, d, q, qd, kG);
      const VectorXd expect = d.M * qdd + d.h;
      SG_ASSERT_TRUE_MSG((tau - expect).norm() <= 1e-12 * (1 + expect.norm()), "finger %s: |rnea - (M qdd + h)| = %.3g",
                         f.name.c_str(), (tau - expect).norm());
    }
  }
}

static void bias_matches_lagrangian_form(void** /*state*/) {
  // Lagrange (Spong 7.3): h_i = sum_j Mdot_ij qd_j - 1/2 qd^T dM/dq_i qd + dV/dq_i, with
  // Mdot = sum_k dM/dq_k qd_k; dM/dq and dV/dq by central differences of mass_matrix (checked
  // against the Jacobian form above) and potential_energy. This checks the Coriolis/centrifugal
  // and gravity terms of the Newton-Euler recursion by a different route.
  std::mt19937 rng(6);
  const double step = 1e-5;
  for (const FingerModel& f : fingers_under_test()) {
    FingerData d = make_finger_data(f);
    const int n = f.dofs();
    for (int trial = 0; trial < 4; ++trial) {
      const VectorXd q = random_q(rng, f), qd = random_vec(rng, n, 2.0);
      std::vector<MatrixXd> dM(static_cast<size_t>(n));
      VectorXd dV(n);
      for (int k = 0; k < n; ++k) {
        VectorXd qp = q, qm = q;
        qp[k] += step;
        qm[k] -= step;
        mass_matrix(f, d, qp);
        const MatrixXd Mp = d.M;
        mass_matrix(f, d, qm);
        dM[static_cast<size_t>(k)] = (Mp - d.M) / (2 * step);
        dV[k] = (potential_energy(f, d, qp, kG) - potential_energy(f, d, qm, kG)) / (2 * step);
      }
      MatrixXd Mdot = MatrixXd::Zero(n, n);
      for (int k = 0; k < n; ++k) Mdot += dM[static_cast<size_t>(k)] * qd[k];
      VectorXd expect = Mdot * qd + dV;
      for (int i = 0; i < n; ++i) expect[i] -= 0.5 * qd.dot(dM[static_cast<size_t>(i)] * qd);
      bias_forces(f, d, q, qd, kG);
      SG_ASSERT_TRUE_MSG((d.h - expect).norm() <= 1e-7 * (1 + expect.norm()), "finger %s: |h - h_lagrange| = %.3g",
                         f.name.c_str(), (d.h - expect).norm());
      // Skew symmetry of Mdot - 2C (Spong Property 7.1) in its energy form: with C qd = h - g,
      // qd^T (Mdot - 2C) qd = 0, i.e. qd^T (h - g) = 1/2 qd^T Mdot qd.
      VectorXd grav;
      rnea(f, d, q, VectorXd::Zero(n), VectorXd::Zero(n), kG, grav);
      bias_forces(f, d, q, qd, kG);
      const double lhs = qd.dot(d.h - grav), rhs = 0.5 * qd.dot(Mdot * qd);
      SG_ASSERT_NEAR(lhs, rhs, 1e-7 * (1 + std::fabs(rhs)));
    }
  }
}

static FingerModel undamped(FingerModel f) {
  for (JointModel& j : f.joints) j.damping = 0;
  return f;
}

using Accel = std::function<VectorXd(const VectorXd&, const VectorXd&)>;

/// Classical RK4 on (q, qd).
static void rk4(const Accel& acc, VectorXd& q, VectorXd& qd, double dt) {
  const VectorXd a1 = acc(q, qd);
  const VectorXd q2 = q + 0.5 * dt * qd, v2 = qd + 0.5 * dt * a1;
  const VectorXd a2 = acc(q2, v2);
  const VectorXd q3 = q + 0.5 * dt * v2, v3 = qd + 0.5 * dt * a2;
  const VectorXd a3 = acc(q3, v3);
  const VectorXd q4 = q + dt * v3, v4 = qd + dt * a3;
  const VectorXd a4 = acc(q4, v4);
  q += dt / 6 * (qd + 2 * v2 + 2 * v3 + v4);
  qd += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
}

/// Largest |E(t) - E(0)| over `steps` RK4 steps of free motion (tau = 0, no damping, gravity).
static double energy_drift(const FingerModel& f, const Accel& acc, VectorXd q, VectorXd qd, double dt, int steps) {
  FingerData d = make_finger_data(f);
  const double E0 = kinetic_energy(f, d, q, qd) + potential_energy(f, d, q, kG);
  double worst = 0;
  for (int s = 0; s < steps; ++s) {
    rk4(acc, q, qd, dt);
    worst = std::fmax(worst, std::fabs(kinetic_energy(f, d, q, qd) + potential_energy(f, d, q, kG) - E0));
  }
  return worst;
}

static void free_motion_conserves_energy(void** /*state*/) {
  // Tolerance: RK4's global error is O(dt^4). With dt = 1e-4 s and these chains' fastest
  // time scales (~10 ms: joint speeds of a few rad/s on 50-200 mm links) the expected drift
  // over 0.5 s is ~(dt/T)^4 * E ~ 1e-8 * 0.1 J; we allow 1e-7 J. The same integration with the
  // velocity terms of h left out (gravity only) must drift by far more — the check has teeth.
  std::mt19937 rng(8);
  std::vector<FingerModel> fs = {undamped(hand_preset("three_finger_3j").fingers[1]),
                                 undamped(hand_preset("proposal_llr_2f").fingers[0]), undamped(random_chain(rng, 4))};
  for (const FingerModel& f : fs) {
    FingerData d = make_finger_data(f);
    const VectorXd q0 = random_q(rng, f), qd0 = random_vec(rng, f.dofs(), 2.0);
    const VectorXd zero = VectorXd::Zero(f.dofs());
    Accel acc = [&](const VectorXd& q, const VectorXd& qd) {
      VectorXd qdd;
      forward_dynamics(f, d, q, qd, zero, kG, qdd);
      return qdd;
    };
    const double drift = energy_drift(f, acc, q0, qd0, 1e-4, 5000);
    SG_ASSERT_TRUE_MSG(drift < 1e-7, "finger %s: energy drift %.3g J", f.name.c_str(), drift);
    Accel wrong = [&](const VectorXd& q, const VectorXd& /*qd*/) {
      VectorXd qdd;
      forward_dynamics(f, d, q, zero, zero, kG, qdd);  // Coriolis/centrifugal dropped
      return qdd;
    };
    const double bad = energy_drift(f, wrong, q0, qd0, 1e-4, 5000);
    SG_ASSERT_TRUE_MSG(bad > 1e3 * 1e-7, "finger %s: dropping C qd drifted only %.3g J", f.name.c_str(), bad);
  }
}

/// A rod on a revolute joint about +y hanging along -z: COM at distance l, inertia Ic about it.
static FingerModel pendulum(double m, double l, double Iyy, double damping) {
  FingerModel f;
  f.name = "pendulum";
  JointModel j;
  j.name = "hinge";
  j.type = JointType::kRevolute;
  j.axis = Vector3d::UnitY();
  j.q_min = -kPi;
  j.q_max = kPi;
  j.damping = damping;
  j.mass_kg = m;
  j.com_m = Vector3d(0, 0, -l);
  j.inertia_kg_m2 = Vector3d(Iyy, Iyy, 1e-7).asDiagonal();
  f.joints.push_back(j);
  f.tip.center_m = Vector3d(0, 0, -2 * l);
  return f;
}

static void pendulum_torque_and_period_by_hand(void** /*state*/) {
  const double m = 0.3, l = 0.25, Ic = 2e-3, g = 9.81;
  const FingerModel f = pendulum(m, l, Ic, 0.0);
  FingerData d = make_finger_data(f);
  // Holding torque m g l sin q; with acceleration (Ic + m l^2) qdd on top; no velocity term.
  for (double q : {-2.0, -0.4, 0.3, 1.2, 3.0}) {
    VectorXd tau;
    rnea(f, d, VectorXd::Constant(1, q), VectorXd::Constant(1, 1.7), VectorXd::Constant(1, 0.9), kG, tau);
    SG_ASSERT_NEAR(tau[0], m * g * l * std::sin(q) + (Ic + m * l * l) * 0.9, 1e-12);
  }
  // Small oscillation: T = 2 pi sqrt((Ic + m l^2) / (m g l)) (1 + q0^2 / 16 + ...).
  const double q0 = 0.02;
  const double T = 2 * kPi * std::sqrt((Ic + m * l * l) / (m * g * l)) * (1 + q0 * q0 / 16);
  VectorXd q = VectorXd::Constant(1, q0), qd = VectorXd::Zero(1);
  const VectorXd zero = VectorXd::Zero(1);
  Accel acc = [&](const VectorXd& qq, const VectorXd& vv) {
    VectorXd a;
    forward_dynamics(f, d, qq, vv, zero, kG, a);
    return a;
  };
  const double dt = 1e-4;
  std::vector<double> crossings;  // downward zero crossings of q, linearly interpolated
  for (int s = 0; s < 40000 && crossings.size() < 4; ++s) {
    const double before = q[0];
    rk4(acc, q, qd, dt);
    if (before > 0 && q[0] <= 0) crossings.push_back((s + before / (before - q[0])) * dt);
  }
  assert_true(crossings.size() >= 4);
  SG_ASSERT_REL((crossings[3] - crossings[0]) / 3, T, 1e-5);
}

static void damping_enters_forward_dynamics(void** /*state*/) {
  // No gravity, no torque, qd = 2: qdd = -b qd / (Ic + m l^2).
  const double m = 0.3, l = 0.25, Ic = 2e-3, b = 0.05;
  const FingerModel f = pendulum(m, l, Ic, b);
  FingerData d = make_finger_data(f);
  VectorXd qdd;
  forward_dynamics(f, d, VectorXd::Constant(1, 0.4), VectorXd::Constant(1, 2.0), VectorXd::Zero(1), Vector3d::Zero(), qdd);
  SG_ASSERT_NEAR(qdd[0], -b * 2.0 / (Ic + m * l * l), 1e-12);
  // rnea excludes joint friction: zero torque needed for zero acceleration at any speed.
  VectorXd tau;
  rnea(f, d, VectorXd::Constant(1, 0.4), VectorXd::Constant(1, 2.0), VectorXd::Zero(1), Vector3d::Zero(), tau);
  SG_ASSERT_NEAR(tau[0], 0.0, 1e-15);
}

static void armature_adds_to_the_diagonal_of_M(void** /*state*/) {
  // A geared joint's reflected rotor inertia J_a adds to M(q)'s diagonal: a pendulum needs
  // (Ic + m l^2 + J_a) qdd, accelerates as tau / (Ic + m l^2 + J_a) and stores (1/2) J_a qd^2
  // more kinetic energy; gravity and the other joints' terms are unchanged.
  const double m = 0.3, l = 0.25, Ic = 2e-3, Ja = 4.5e-3, g = 9.81;
  FingerModel f = pendulum(m, l, Ic, 0.0);
  f.joints[0].armature = Ja;
  f.tip.material = make_elastic_from_shear(6e5, 0.4);
  validate(HandModel{"h", {f}});
  FingerData d = make_finger_data(f);
  const double q = 0.7, qd = 1.3, qdd = -0.8;
  VectorXd tau;
  rnea(f, d, VectorXd::Constant(1, q), VectorXd::Constant(1, qd), VectorXd::Constant(1, qdd), kG, tau);
  SG_ASSERT_NEAR(tau[0], m * g * l * std::sin(q) + (Ic + m * l * l + Ja) * qdd, 1e-12);
  mass_matrix(f, d, VectorXd::Constant(1, q));
  SG_ASSERT_NEAR(d.M(0, 0), Ic + m * l * l + Ja, 1e-14);
  VectorXd a;
  forward_dynamics(f, d, VectorXd::Constant(1, q), VectorXd::Zero(1), VectorXd::Constant(1, 0.02), Vector3d::Zero(), a);
  SG_ASSERT_NEAR(a[0], 0.02 / (Ic + m * l * l + Ja), 1e-12);
  SG_ASSERT_NEAR(kinetic_energy(f, d, VectorXd::Constant(1, q), VectorXd::Constant(1, qd)),
                 0.5 * (Ic + m * l * l + Ja) * qd * qd, 1e-14);
  f.joints[0].armature = -1e-3;
  bool threw = false;
  try {
    validate(HandModel{"h", {f}});
  } catch (const InputError& e) {
    threw = std::string(e.what()).find("armature") != std::string::npos;
  }
  assert_true(threw);
}

static void prismatic_under_gravity_needs_m_g(void** /*state*/) {
  // A vertical slider of mass m: tau = m (qdd + g); a horizontal one needs none at rest.
  FingerModel f;
  f.name = "slider";
  JointModel j;
  j.name = "lift";
  j.type = JointType::kPrismatic;
  j.axis = Vector3d::UnitZ();
  j.mass_kg = 0.4;
  j.com_m = Vector3d(0.03, 0, 0.1);
  j.inertia_kg_m2 = Vector3d(1e-4, 1e-4, 1e-4).asDiagonal();
  f.joints.push_back(j);
  FingerData d = make_finger_data(f);
  VectorXd tau;
  rnea(f, d, VectorXd::Constant(1, 0.05), VectorXd::Constant(1, 0.3), VectorXd::Zero(1), kG, tau);
  SG_ASSERT_NEAR(tau[0], 0.4 * 9.81, 1e-12);
  rnea(f, d, VectorXd::Constant(1, 0.05), VectorXd::Zero(1), VectorXd::Constant(1, 2.0), kG, tau);
  SG_ASSERT_NEAR(tau[0], 0.4 * (2.0 + 9.81), 1e-12);
  // The proposal finger: slide_z holds links 2 and 3 (0.2 kg), slide_y is horizontal, the swing
  // rod (0.1 kg, COM 0.1 m from the joint) needs m g (L/2) sin q3.
  for (const FingerModel& llr : hand_preset("proposal_llr_2f").fingers) {
    FingerData dl = make_finger_data(llr);
    const VectorXd q = (VectorXd(3) << 0.1, -0.05, 0.6).finished();
    rnea(llr, dl, q, VectorXd::Zero(3), VectorXd::Zero(3), kG, tau);
    SG_ASSERT_NEAR(tau[0], 0.0, 1e-14);
    SG_ASSERT_NEAR(tau[1], 0.2 * 9.81, 1e-12);
    SG_ASSERT_NEAR(tau[2], 0.1 * 9.81 * 0.1 * std::sin(0.6), 1e-12);
  }
}

static void potential_energy_by_hand(void** /*state*/) {
  // Pendulum at q: COM height -l cos q, V = -m g l cos q.
  const FingerModel f = pendulum(0.3, 0.25, 2e-3, 0.0);
  FingerData d = make_finger_data(f);
  SG_ASSERT_NEAR(potential_energy(f, d, VectorXd::Constant(1, 0.5), kG), -0.3 * 9.81 * 0.25 * std::cos(0.5), 1e-14);
  // Spinning at qd: T = 1/2 (Ic + m l^2) qd^2.
  SG_ASSERT_NEAR(kinetic_energy(f, d, VectorXd::Constant(1, 0.5), VectorXd::Constant(1, 3.0)),
                 0.5 * (2e-3 + 0.3 * 0.0625) * 9.0, 1e-14);
}

// ---------------------------------------------------------------------------------------------
// Size checks at entry

template <typename F>
static void expect_invalid(F&& call, const char* words) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    SG_ASSERT_TRUE_MSG(std::string(e.what()).find(words) != std::string::npos, "message '%s' lacks '%s'", e.what(), words);
    return;
  }
  fail_msg("accepted a wrongly sized argument (%s)", words);
}

static void wrong_sizes_are_rejected_naming_the_finger(void** /*state*/) {
  const FingerModel f = hand_preset("three_finger_3j").fingers[2];
  FingerData d = make_finger_data(f);
  const VectorXd q3 = VectorXd::Zero(3), q2 = VectorXd::Zero(2);
  VectorXd out;
  expect_invalid([&] { forward_kinematics(f, d, q2); }, "finger 'f2': q has 2 entries, expected 3");
  expect_invalid([&] { (void)tip_velocity(f, d, q3, q2); }, "qd has 2");
  expect_invalid([&] { rnea(f, d, q3, q3, q2, kG, out); }, "qdd has 2");
  expect_invalid([&] { forward_dynamics(f, d, q3, q3, q2, kG, out); }, "tau has 2");
  expect_invalid([&] { (void)kinetic_energy(f, d, q3, q2); }, "qd has 2");
  const FingerModel llr = hand_preset("proposal_llr_2f").fingers[0];
  FingerData wrong = make_finger_data(planar_chain({0.1, 0.2}));
  expect_invalid([&] { mass_matrix(llr, wrong, q3); }, "finger 'right': FingerData was made for 2 joints");
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(planar_chain_fk_matches_trigonometry),
      cmocka_unit_test(llr_finger_fk_matches_hand_formula),
      cmocka_unit_test(tip_jacobian_matches_finite_differences),
      cmocka_unit_test(mass_matrix_is_spd_and_matches_jacobian_form),
      cmocka_unit_test(rnea_equals_mass_matrix_times_qdd_plus_bias),
      cmocka_unit_test(bias_matches_lagrangian_form),
      cmocka_unit_test(free_motion_conserves_energy),
      cmocka_unit_test(pendulum_torque_and_period_by_hand),
      cmocka_unit_test(damping_enters_forward_dynamics),
      cmocka_unit_test(armature_adds_to_the_diagonal_of_M),
      cmocka_unit_test(prismatic_under_gravity_needs_m_g),
      cmocka_unit_test(potential_energy_by_hand),
      cmocka_unit_test(wrong_sizes_are_rejected_naming_the_finger),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

// Tests for sim/joint_limits: the limit law against its formula (k = M_ii omega0^2 with M_ii by
// hand, the clamp), a finger driven past its limit by a constant torque stopping at the static
// deflection tau / k and never beyond the energy bound, a passive drop onto a limit that
// rebounds to its height with an undamped limit spring (the spring is conservative) and lower
// with damping (energy never created), and bad limits rejected naming the field.
#include "sg_test.hpp"
#include "../io/input_error_check.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/sim/hand_input.hpp"
#include "softgrasp/sim/joint_limits.hpp"
#include "softgrasp/sim/simulator.hpp"

using namespace softgrasp;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kM = 0.1, kL = 0.2, kRod = 0.005;  // rod mass [kg], length, radius [m]

// One revolute joint about world z at the origin, a rod along x (COM at L/2), gravity off.
FingerModel rod_finger(double q_min, double q_max) {
  FingerModel f;
  f.name = "rod";
  JointModel j;
  j.name = "hinge";
  j.type = JointType::kRevolute;
  j.axis = Eigen::Vector3d::UnitZ();
  j.q_min = q_min;
  j.q_max = q_max;
  j.mass_kg = kM;
  j.com_m = Eigen::Vector3d(kL / 2, 0, 0);
  const double across = kM * (3 * kRod * kRod + kL * kL) / 12.0;
  j.inertia_kg_m2 = Eigen::Vector3d(0.5 * kM * kRod * kRod, across, across).asDiagonal();
  f.joints.push_back(j);
  f.tip.center_m = Eigen::Vector3d(kL, 0, 0);
  f.tip.radius_m = 0.01;
  f.tip.material = ElasticMaterial{1e6, 0.45};
  return f;
}

// One prismatic joint along world z (a carriage of mass m), limits [0, 1] m.
FingerModel slider(double m_kg, double q_home) {
  FingerModel f;
  f.name = "slider";
  JointModel j;
  j.name = "z";
  j.type = JointType::kPrismatic;
  j.axis = Eigen::Vector3d::UnitZ();
  j.q_min = 0.0;
  j.q_max = 1.0;
  j.mass_kg = m_kg;
  j.inertia_kg_m2 = Eigen::Matrix3d::Identity() * 1e-6;
  j.q_home = q_home;
  f.joints.push_back(j);
  f.tip.radius_m = 0.01;
  f.tip.material = ElasticMaterial{1e6, 0.45};
  return f;
}

SimObject far_ball() {
  SimObject o;
  o.shape = make_superquadric({0.04, 0.04, 0.04}, 1, 1);
  o.material = ElasticMaterial{2e6, 0.35};
  o.body = make_rigid_body(0.2, inertia_kg_m2(o.shape, 0.2));
  return o;
}

class ConstantTorque final : public Controller {
 public:
  explicit ConstantTorque(double tau) : tau_(tau) {}
  void compute(const ControlInput& in, ControlOutput& out) override {
    out.tau.assign(in.fingers.size(), Eigen::VectorXd::Constant(1, tau_));
    out.channels.clear();
  }

 private:
  double tau_;
};

SimData start(const SimModel& m, std::shared_ptr<Controller> c, double q0) {
  SimData d = make_sim_data(m, std::move(c));
  d.settings.rtol = 1e-8;
  d.settings.h_max_s = 1e-3;
  RigidBodyState far;
  far.p_W_m = Eigen::Vector3d(5, 5, 5);
  set_state(m, d, far, {Eigen::VectorXd::Constant(1, q0)}, {Eigen::VectorXd::Zero(1)});
  return d;
}

}  // namespace

static void law_is_the_critically_damped_penalty(void**) {
  const FingerModel f = rod_finger(-0.5, 0.5);
  JointLimitParams p;  // tau0 = 10 ms, zeta = 1
  const JointLimitModel lim = make_joint_limit_model(f, p);
  // M = I_zz(COM) + m (L/2)^2 for the rod about the hinge (parallel axes), omega0 = 2 pi / tau0.
  const double M = kM * (3 * kRod * kRod + kL * kL) / 12.0 + kM * kL * kL / 4.0;
  const double w0 = 2 * kPi / 0.01;
  SG_ASSERT_REL(lim.k[0], M * w0 * w0, 1e-12);
  SG_ASSERT_REL(lim.b[0], 2 * M * w0, 1e-12);
  auto torque = [&](double q, double qd) {
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(1);
    add_joint_limit_torques(f, lim, Eigen::VectorXd::Constant(1, q), Eigen::VectorXd::Constant(1, qd), tau);
    return tau[0];
  };
  SG_ASSERT_NEAR(torque(0.3, 5.0), 0.0, 0);   // inside: nothing
  SG_ASSERT_NEAR(torque(0.5, 5.0), 0.0, 0);   // at the limit: nothing
  SG_ASSERT_REL(torque(0.51, 0.0), -lim.k[0] * 0.01, 1e-12);
  SG_ASSERT_REL(torque(0.51, 0.2), -lim.k[0] * 0.01 - lim.b[0] * 0.2, 1e-12);
  SG_ASSERT_NEAR(torque(0.51, -100.0), 0.0, 0);  // leaving fast: the damper may not pull
  SG_ASSERT_REL(torque(-0.52, 0.0), lim.k[0] * 0.02, 1e-12);
  SG_ASSERT_NEAR(torque(-0.52, 100.0), 0.0, 0);
  SG_ASSERT_REL(joint_limit_energy(f, lim, Eigen::VectorXd::Constant(1, -0.52)), 0.5 * lim.k[0] * 4e-4, 1e-12);
  // Off: no limit force at all.
  p.enabled = false;
  const JointLimitModel off = make_joint_limit_model(f, p);
  SG_ASSERT_NEAR(off.k[0], 0.0, 0);
  // Bad parameters.
  for (JointLimitParams bad : {JointLimitParams{true, 0.0, 1.0}, JointLimitParams{true, 0.01, -1.0}}) {
    bool threw = false;
    try {
      (void)make_joint_limit_model(f, bad);
    } catch (const std::invalid_argument&) {
      threw = true;
    }
    assert_true(threw);
  }
}

static void constant_torque_stops_at_tau_over_k(void**) {
  const double q_max = 0.5, tau = 0.5;
  const SimModel m = make_sim_model(HandModel{"h", {rod_finger(-0.5, q_max)}}, far_ball(), ContactParams{},
                                    Eigen::Vector3d::Zero());
  SimData d = start(m, std::make_shared<ConstantTorque>(tau), 0.0);
  const double k = m.limits[0].k[0];
  const double M = kM * (3 * kRod * kRod + kL * kL) / 12.0 + kM * kL * kL / 4.0;
  // Energy bound of the overshoot x: the torque's work tau (D + x) from rest at distance D
  // becomes (at most) the spring's (1/2) k x^2, so x <= tau/k + sqrt((tau/k)^2 + 2 tau D / k).
  const double D = q_max, xs = tau / k;
  const double x_bound = xs + std::sqrt(xs * xs + 2 * tau * D / k);
  // It reaches the limit at t = sqrt(2 D M / tau) (constant acceleration tau / M).
  const double t_hit = std::sqrt(2 * D * M / tau);
  double q_peak = -1;
  for (double t = 0.002; t <= 0.5 + 1e-12; t += 0.002) {
    assert_true(advance_to(m, d, t) == IntegrateStatus::kOk);
    const double q = finger_q(m, d, 0)[0];
    q_peak = std::max(q_peak, q);
    if (t < 0.9 * t_hit) SG_ASSERT_NEAR(q, 0.5 * tau / M * t * t, 1e-6);  // free: no limit force inside
  }
  assert_true(q_peak > q_max);
  SG_ASSERT_TRUE_MSG(q_peak - q_max <= x_bound, "overshoot %.3g > bound %.3g", q_peak - q_max, x_bound);
  // At rest against the limit: the spring carries tau (the damper is idle at rest).
  SG_ASSERT_NEAR(finger_q(m, d, 0)[0] - q_max, xs, 1e-3 * xs);
  SG_ASSERT_NEAR(finger_qd(m, d, 0)[0], 0.0, 1e-6);
}

static void passive_drop_rebounds_no_higher(void**) {
  // A 0.1 kg carriage falls 5 cm onto its lower limit under gravity. Undamped limit spring:
  // conservative, it must come back to 5 cm. Damped: lower, and the energy never grows.
  const double m_kg = 0.1, h0 = 0.05, g = 9.81;
  auto drop = [&](double zeta, double& apex, double& max_energy_gain) {
    JointLimitParams lp;
    lp.damping_ratio = zeta;
    const SimModel m = make_sim_model(HandModel{"h", {slider(m_kg, h0)}}, far_ball(), ContactParams{},
                                      Eigen::Vector3d(0, 0, -g), lp);
    SimData d = start(m, std::make_shared<ZeroController>(), h0);
    // The undamped spring's force is only C0 at the limit (its rate jumps there), and an
    // embedded error estimate underestimates the error of a step across such a kink (both orders
    // drop to the same): at 0.5 ms steps that error gains ~4e-4 of E0 per bounce. Steps of 20 us
    // make it O(h^3 k v / m), ~1e-6 of E0 over two bounces, so that what is measured is the law's conservation.
    if (zeta == 0.0) d.settings.h_max_s = 2e-5;
    const double k = m.limits[0].k[0];
    auto energy = [&]() {
      const double q = finger_q(m, d, 0)[0], qd = finger_qd(m, d, 0)[0];
      const double x = std::min(q, 0.0);
      return 0.5 * m_kg * qd * qd + m_kg * g * q + 0.5 * k * x * x;
    };
    const double E0 = energy();
    bool hit = false;
    apex = -1;
    max_energy_gain = 0;
    for (double t = 5e-4; t <= 0.5 + 1e-12; t += 5e-4) {
      assert_true(advance_to(m, d, t) == IntegrateStatus::kOk);
      const double q = finger_q(m, d, 0)[0];
      if (q < 0.0) hit = true;
      if (hit) apex = std::max(apex, q);
      max_energy_gain = std::max(max_energy_gain, energy() - E0);
    }
    assert_true(hit);
  };
  double apex = 0, gain = 0;
  drop(0.0, apex, gain);  // t_fall = sqrt(2 h / g) = 0.10 s: the rebound peaks at ~0.2 s, before 0.5 s
  SG_ASSERT_NEAR(apex, h0, 1e-5 * h0);
  SG_ASSERT_NEAR(gain, 0.0, 1e-5 * m_kg * g * h0);
  drop(0.2, apex, gain);
  assert_true(apex > std::exp(-4.0) * h0 && apex < 0.8 * h0);  // loses energy in the limit, rebounds lower
  assert_true(gain <= 1e-6 * m_kg * g * h0);
  // Critically damped, x'' + 2 w x' + w^2 x = 0 from x = 0, x' = -v0 (gravity aside):
  // x = -v0 t e^(-wt), and the limit force per mass v0 w e^(-wt) (2 - wt) turns into a pull at
  // wt = 2, where the clamp releases the joint with x' = v0 e^-2; it leaves the limit with that
  // speed: restitution e^-2, apex e^-4 h0 (gravity during the contact only lowers it).
  drop(1.0, apex, gain);
  SG_ASSERT_TRUE_MSG(apex > 0.0 && apex <= std::exp(-4.0) * h0, "apex %.4g vs e^-4 h0 = %.4g", apex, std::exp(-4.0) * h0);
  assert_true(gain <= 1e-6 * m_kg * g * h0);
}

static void bad_limits_are_rejected_naming_the_field(void**) {
  // min > max: the hand reader names the field (hand_model.cpp validate).
  auto r = [](const std::string& t) { return read_hand(parse_document(t, "hand.yaml")); };
  expect_input_error(r,
                     "hand:\n  name: t\n  fingers:\n    - name: a\n      joints:\n"
                     "        - {name: j0, type: revolute, axis: [0, 0, 1], limits: [0.5, -0.5], mass_kg: 0.1,"
                     " inertia_kg_m2: [1e-4, 1e-4, 1e-4, 0, 0, 0]}\n"
                     "      tip: {center_m: [0.1, 0, 0], radius_m: 0.01}\n",
                     "hand.fingers[0].joints[0].limits", "> max");
  // And the simulator model, from a hand built in code.
  try {
    (void)make_sim_model(HandModel{"h", {rod_finger(0.5, -0.5)}}, far_ball(), ContactParams{}, Eigen::Vector3d::Zero());
    fail_msg("accepted min > max");
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(e.field() == "fingers[0].joints[0].limits", "%s", e.what());
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(law_is_the_critically_damped_penalty),
      cmocka_unit_test(constant_torque_stops_at_tau_over_k),
      cmocka_unit_test(passive_drop_rebounds_no_higher),
      cmocka_unit_test(bad_limits_are_rejected_naming_the_field),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

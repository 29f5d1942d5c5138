// Tests for sim/rigid_body: Newton-Euler of the free object against closed forms.
#include "sg_test.hpp"

#include "softgrasp/sim/integrator.hpp"
#include "softgrasp/sim/rigid_body.hpp"

using namespace softgrasp;

namespace {

struct FreeBody final : OdeSystem {
  RigidBodyModel m;
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), g = Eigen::Vector3d::Zero();
  void rhs(double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy.resize(13);
    rigid_body_derivative(m, unpack_rigid_body(y.data()), F, Eigen::Vector3d::Zero(), g, dy.data());
  }
};

Eigen::VectorXd packed(const RigidBodyState& s) {
  Eigen::VectorXd y(13);
  pack(s, y.data());
  return y;
}

}  // namespace

// Constant force and gravity: p(t) = p0 + v0 t + (F/m + g) t^2 / 2.
static void uniform_acceleration_is_a_parabola(void**) {
  FreeBody b;
  b.m = make_rigid_body(2.0, Eigen::Matrix3d::Identity() * 0.01);
  b.F = Eigen::Vector3d(1.0, 0, 0);
  b.g = Eigen::Vector3d(0, 0, -9.81);
  RigidBodyState s0;
  s0.p_W_m = Eigen::Vector3d(0.1, 0.2, 1.0);
  s0.v_W_m_s = Eigen::Vector3d(0, 0.5, 0);
  Eigen::VectorXd y = packed(s0);
  double t = 0;
  IntegratorSettings set;
  IntegratorWorkspace ws;
  IntegratorStats st;
  assert_true(integrate(b, t, y, 0.7, set, ws, st) == IntegrateStatus::kOk);
  const RigidBodyState s = unpack_rigid_body(y.data());
  SG_ASSERT_NEAR(s.p_W_m.x(), 0.1 + 0.5 * 0.5 * 0.49, 1e-9);
  SG_ASSERT_NEAR(s.p_W_m.y(), 0.2 + 0.5 * 0.7, 1e-9);
  SG_ASSERT_NEAR(s.p_W_m.z(), 1.0 - 0.5 * 9.81 * 0.49, 1e-9);
}

// Torque-free asymmetric top: kinetic energy and world angular momentum are invariants.
static void torque_free_top_conserves_energy_and_momentum(void**) {
  FreeBody b;
  b.m = make_rigid_body(1.0, Eigen::Vector3d(1e-3, 2e-3, 3e-3).asDiagonal());
  RigidBodyState s0;
  s0.w_W_rad_s = Eigen::Vector3d(0.3, 5.0, 0.2);  // near the unstable middle axis: it tumbles
  Eigen::VectorXd y = packed(s0);
  const double E0 = kinetic_energy(b.m, s0);
  const Eigen::Vector3d L0 = b.m.inertia_B_kg_m2 * s0.w_W_rad_s;  // R = I at t = 0
  double t = 0;
  IntegratorSettings set;
  set.rtol = 1e-10;
  set.atol = Eigen::VectorXd::Constant(13, 1e-12);
  IntegratorWorkspace ws;
  IntegratorStats st;
  assert_true(integrate(b, t, y, 5.0, set, ws, st) == IntegrateStatus::kOk);
  const RigidBodyState s = unpack_rigid_body(y.data());
  const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
  const Eigen::Vector3d L = R * b.m.inertia_B_kg_m2 * R.transpose() * s.w_W_rad_s;
  SG_ASSERT_REL(kinetic_energy(b.m, s), E0, 1e-7);
  SG_ASSERT_NEAR((L - L0).norm(), 0.0, 1e-8 * L0.norm());
  // It did tumble (the middle axis is unstable), so the test exercised the gyroscopic term.
  assert_true(std::fabs(s.w_W_rad_s.y() - 5.0) > 0.1);
}

// Spin about a principal axis: the quaternion turns by w t about it.
static void steady_spin_turns_by_w_t(void**) {
  FreeBody b;
  b.m = make_rigid_body(1.0, Eigen::Vector3d(1e-3, 2e-3, 3e-3).asDiagonal());
  RigidBodyState s0;
  s0.w_W_rad_s = Eigen::Vector3d(0, 0, 2.0);
  Eigen::VectorXd y = packed(s0);
  double t = 0;
  IntegratorSettings set;
  set.rtol = 1e-10;
  set.atol = Eigen::VectorXd::Constant(13, 1e-12);
  IntegratorWorkspace ws;
  IntegratorStats st;
  assert_true(integrate(b, t, y, 1.0, set, ws, st) == IntegrateStatus::kOk);
  const RigidBodyState s = unpack_rigid_body(y.data());
  const Eigen::Quaterniond expect(Eigen::AngleAxisd(2.0, Eigen::Vector3d::UnitZ()));
  SG_ASSERT_NEAR(rotation_angle_rad(s.q_WB, expect), 0.0, 1e-7);
}

static void bad_mass_properties_are_rejected(void**) {
  bool threw = false;
  try { (void)make_rigid_body(0.0, Eigen::Matrix3d::Identity()); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
  threw = false;
  try { (void)make_rigid_body(1.0, Eigen::Vector3d(1, -1, 1).asDiagonal()); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(uniform_acceleration_is_a_parabola),
      cmocka_unit_test(torque_free_top_conserves_energy_and_momentum),
      cmocka_unit_test(steady_spin_turns_by_w_t),
      cmocka_unit_test(bad_mass_properties_are_rejected),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

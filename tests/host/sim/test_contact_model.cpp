// Tests for sim/contact_model against closed forms: Hertz sphere-sphere (A.5), Walton's
// tangential stiffness (A.7), the Coulomb bound (A.2), Kelvin-Voigt damping (A.4), A.18.
#include "sg_test.hpp"

#include "softgrasp/sim/contact_model.hpp"

using namespace softgrasp;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double R1 = 0.05, R2 = 0.0125;  // object sphere, tip
const ElasticMaterial kObj{1.0e6, 0.4}, kTip{0.9e6, 0.49};

struct Fixture {
  Superquadric sphere = make_superquadric({R1, R1, R1}, 1.0, 1.0);
  ContactPair pair = make_contact_pair(kObj, kTip, R2);
  ContactParams params;
  ContactCache cache;
  RigidBodyState obj;
  // Independent numbers (Johnson 1985, eq. 4.22 and 7.38; circular Hertz).
  double E_star = 1.0 / ((1 - 0.4 * 0.4) / 1.0e6 + (1 - 0.49 * 0.49) / 0.9e6);
  double G_star = 1.0 / ((2 - 0.4) / (1.0e6 / 2.8) + (2 - 0.49) / (0.9e6 / 2.98));
  double R = R1 * R2 / (R1 + R2);
  double hertz(double d) const { return 4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(d, 1.5); }
  ContactEval eval(double delta, const Eigen::Vector3d& u = Eigen::Vector3d::Zero(),
                   const Eigen::Vector3d& v = Eigen::Vector3d::Zero(), const Eigen::Vector3d& w = Eigen::Vector3d::Zero()) {
    TipMotion tip{Eigen::Vector3d(0, 0, R1 + R2 - delta), v, w};
    ContactEval out;
    evaluate_contact(sphere, pair, params, obj, tip, u, 0.0, cache, out);
    return out;
  }
};
}  // namespace

static void normal_force_is_hertz(void**) {
  Fixture f;
  for (double d : {1e-5, 1e-4, 5e-4, 2e-3}) {
    f.cache = ContactCache{};
    const ContactEval c = f.eval(d);
    assert_true(c.active);
    SG_ASSERT_REL(c.delta_n_m, d, 1e-9);
    SG_ASSERT_REL(c.fn_N, f.hertz(d), 1e-6);
    // The tip pushes the object down (-z) at the top of the sphere; no tangential force at u = 0.
    SG_ASSERT_NEAR(c.f_obj_W_N.z(), -f.hertz(d), 1e-6 * f.hertz(d));
    SG_ASSERT_NEAR(c.f_obj_W_N.head<2>().norm(), 0.0, 1e-9);
    SG_ASSERT_NEAR(c.n_in_W.z(), -1.0, 1e-9);
    // Peak pressure p0 = 3P / (2 pi a^2), a = sqrt(R delta).
    SG_ASSERT_REL(c.p0_Pa, 3 * f.hertz(d) / (2 * kPi * f.R * d), 1e-6);
  }
}

static void apart_means_no_force(void**) {
  Fixture f;
  const ContactEval c = f.eval(-1e-4);
  assert_false(c.active);
  SG_ASSERT_NEAR(c.fn_N, 0.0, 0);
  SG_ASSERT_NEAR(c.f_obj_W_N.norm(), 0.0, 0);
  SG_ASSERT_NEAR(c.delta_n_m, -1e-4, 1e-9);
  // Far away: the broad phase answers without a closest-point query, still with a negative gap.
  f.cache = ContactCache{};
  assert_true(f.eval(-1.0).delta_n_m < 0.0);
}

static void stick_is_walton_and_slip_is_coulomb(void**) {
  Fixture f;
  f.params.mu = 0.5;
  const double d = 5e-4;
  const double kt = 16.0 / 3.0 * f.G_star * std::sqrt(f.R * d);  // A.7
  const Eigen::Vector3d u(2e-6, 0, 0);
  ContactEval c = f.eval(d, u);
  assert_false(c.slipping);
  SG_ASSERT_REL(c.ft_tip_W_N.x(), -kt * 2e-6, 1e-6);
  SG_ASSERT_REL(c.kt_N_per_m, kt, 1e-6);
  // Ten times the cone: the force saturates at mu fn, opposing u.
  const double u_slip = 10.0 * 0.5 * f.hertz(d) / kt;
  c = f.eval(d, Eigen::Vector3d(0, u_slip, 0));
  assert_true(c.slipping);
  SG_ASSERT_REL(c.ft_tip_W_N.norm(), 0.5 * f.hertz(d), 1e-9);
  assert_true(c.ft_tip_W_N.y() < 0.0);
  // Sliding further outward does not load the spring: du/dt has no outward part at the cone.
  c = f.eval(d, Eigen::Vector3d(0, u_slip, 0), Eigen::Vector3d(0, 0.01, 0));
  SG_ASSERT_NEAR(c.du_B_m_s.y(), 0.0, 1e-12);
  SG_ASSERT_NEAR(c.slip_rate_m_s, 0.01, 1e-12);
  // Frictionless: no tangential force at all.
  f.params.mu = 0.0;
  c = f.eval(d, u);
  SG_ASSERT_NEAR(c.ft_tip_W_N.norm(), 0.0, 0);
}

static void damping_is_kelvin_voigt_on_the_tangent_stiffness(void**) {
  Fixture f;
  f.params.relaxation_time_s = 0.01;
  const double d = 5e-4, v = 0.02;  // tip moving into the object at 2 cm/s
  const ContactEval c = f.eval(d, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -v));
  SG_ASSERT_REL(c.delta_n_rate_m_s, v, 1e-9);
  const double kn = 1.5 * f.hertz(d) / d;
  SG_ASSERT_REL(c.fn_N, f.hertz(d) + 0.01 * kn * v, 1e-6);
  // Receding fast: the viscous part would pull; the contact force is clamped at zero.
  const ContactEval r = f.eval(d, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 10.0));
  SG_ASSERT_NEAR(r.fn_N, 0.0, 0);
}

static void torsion_is_a18(void**) {
  Fixture f;
  f.params.mu = 0.5;
  f.params.torsion_viscosity = 0.01;
  const double d = 5e-4, w = 0.3;
  const ContactEval c = f.eval(d, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, w));
  // T = mu_rot * (pi a^2) * omega_n with a^2 = R delta; on the object, about n_in = -z.
  const double T = 0.01 * kPi * f.R * d * w;
  SG_ASSERT_REL(std::fabs(c.torsion_Nm), T, 1e-6);
  SG_ASSERT_REL(std::fabs(c.T_obj_W_Nm.z()), T, 1e-6);
  assert_true(c.T_obj_W_Nm.z() > 0.0);  // the spinning tip drags the object along
}

static void two_rigid_bodies_are_rejected(void**) {
  bool threw = false;
  try { (void)make_contact_pair(rigid_material(), rigid_material(), 0.01); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(normal_force_is_hertz),
      cmocka_unit_test(apart_means_no_force),
      cmocka_unit_test(stick_is_walton_and_slip_is_coulomb),
      cmocka_unit_test(damping_is_kelvin_voigt_on_the_tangent_stiffness),
      cmocka_unit_test(torsion_is_a18),
      cmocka_unit_test(two_rigid_bodies_are_rejected),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

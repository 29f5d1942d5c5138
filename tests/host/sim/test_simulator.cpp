// Tests for sim/simulator with independently derived numbers: free fall, a sphere resting on a
// plane at the Hertz penetration, energy conservation through a frictionless elastic bounce, and
// stick then slip on an incline as the angle crosses atan(mu).
#include "sg_test.hpp"

#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/sim/simulator.hpp"

using namespace softgrasp;

namespace {

constexpr double kG = 9.81;
constexpr double kTipR = 0.0125;
const ElasticMaterial kTipMat{0.9e6, 0.49};
const ElasticMaterial kSlabMat{1.0e7, 0.3};

// A fingertip on three prismatic joints (world x, y, z) from `base`; the last link carries the
// mass m, the two carriages 1 mg each (the chain model wants every link massive), so that the
// tip is a point mass m in every direction (a "free sphere") to 2e-5.
FingerModel cartesian_tip(const Eigen::Vector3d& base, double m_kg, const ElasticMaterial& mat) {
  FingerModel f;
  f.name = "tip";
  f.X_world_base = Eigen::Isometry3d::Identity();
  f.X_world_base.translation() = base;
  for (int a = 0; a < 3; ++a) {
    JointModel j;
    j.name = std::string("slide_") + "xyz"[a];
    j.type = JointType::kPrismatic;
    j.axis = Eigen::Vector3d::Unit(a);
    j.q_min = -10;
    j.q_max = 10;
    j.mass_kg = a == 2 ? m_kg : 1e-6;
    j.inertia_kg_m2 = Eigen::Matrix3d::Identity() * (a == 2 ? 1e-6 : 1e-12);
    j.q_home = 0;
    f.joints.push_back(j);
  }
  f.tip.radius_m = kTipR;
  f.tip.material = mat;
  return f;
}

SimObject slab(double mass_kg) {
  SimObject o;
  o.name = "slab";
  o.shape = make_superquadric({0.3, 0.3, 0.02}, 0.2, 1.0);  // flat top face at z = 0.02
  o.material = kSlabMat;
  o.body = make_rigid_body(mass_kg, inertia_kg_m2(o.shape, mass_kg));
  return o;
}

double e_star() { return 1.0 / ((1 - 0.49 * 0.49) / 0.9e6 + (1 - 0.3 * 0.3) / 1.0e7); }

// Tip resting on the slab's top face under a normal load P: Hertz against a plane, R = kTipR.
double hertz_plane_delta(double P) { return std::cbrt(9.0 * P * P / (16.0 * e_star() * e_star() * kTipR)); }

struct Rig {
  SimModel m;
  SimData d;
};

// Slab (heavy, its weight and the tip's carried by an external load) with a tip resting on top,
// gravity g_W. The tip starts at the Hertz penetration of its normal weight.
Rig incline_rig(const Eigen::Vector3d& g_W, double mu, double m_tip, double beta) {
  HandModel h;
  h.name = "one_tip";
  h.fingers.push_back(cartesian_tip(Eigen::Vector3d::Zero(), m_tip, kTipMat));
  ContactParams cp;
  cp.mu = mu;
  cp.relaxation_time_s = beta;
  const double m_slab = 1000.0;
  Rig r{make_sim_model(h, slab(m_slab), cp, g_W), {}};
  r.d = make_sim_data(r.m, std::make_shared<ZeroController>());
  r.d.settings.rtol = 1e-7;
  r.d.settings.h_max_s = 1e-3;
  const double P = m_tip * std::fabs(g_W.z());
  std::vector<Eigen::VectorXd> q = {Eigen::Vector3d(0, 0, 0.02 + kTipR - hertz_plane_delta(P))};
  std::vector<Eigen::VectorXd> qd = {Eigen::Vector3d::Zero()};
  set_state(r.m, r.d, RigidBodyState{}, q, qd);
  r.d.load.force_W_N = -(m_slab + m_tip) * g_W;  // the table under the slab
  return r;
}

}  // namespace

// Fixture: a 0.2 kg sphere of radius 40 mm with one finger 5 m away (it never touches).
static SimObject far_sphere(HandModel& h) {
  h.name = "far";
  h.fingers.push_back(cartesian_tip(Eigen::Vector3d(5, 5, 5), 0.05, kTipMat));
  SimObject o;
  o.shape = make_superquadric({0.04, 0.04, 0.04}, 1, 1);
  o.material = ElasticMaterial{2e6, 0.35};
  o.body = make_rigid_body(0.2, inertia_kg_m2(o.shape, 0.2));
  return o;
}

static void free_fall(void**) {
  HandModel h;
  const SimObject o = far_sphere(h);
  const SimModel m = make_sim_model(h, o, ContactParams{}, Eigen::Vector3d(0, 0, -kG));
  SimData d = make_sim_data(m, std::make_shared<ZeroController>());
  RigidBodyState s0;
  s0.p_W_m = Eigen::Vector3d(0, 0, 1.0);
  set_state(m, d, s0, {Eigen::Vector3d::Zero()}, {Eigen::Vector3d::Zero()});
  for (double t : {0.1, 0.25, 0.4}) {
    assert_true(advance_to(m, d, t) == IntegrateStatus::kOk);
    const RigidBodyState s = object_state(m, d);
    SG_ASSERT_NEAR(s.p_W_m.z(), 1.0 - 0.5 * kG * t * t, 1e-9);
    SG_ASSERT_NEAR(s.v_W_m_s.z(), -kG * t, 1e-9);
  }
  assert_false(d.diag.active[0]);
}

// A state-dependent wrench on the object (ObjectWrench): a linear spring k to the origin and
// a constant torque about z. Gravity off: x(t) = x0 cos(omega t), omega = sqrt(k / m); the spin
// grows as T t / I_zz.
struct SpringAndTorque final : ObjectWrench {
  double k = 0, T = 0;
  void compute(double, const RigidBodyState& s, Eigen::Vector3d& F, Eigen::Vector3d& Tq) override {
    F = -k * s.p_W_m;
    Tq = Eigen::Vector3d(0, 0, T);
  }
};

static void object_wrench_enters_the_object_dynamics(void**) {
  HandModel h;
  const SimObject o = far_sphere(h);
  const SimModel m = make_sim_model(h, o, ContactParams{}, Eigen::Vector3d::Zero());
  SimData d = make_sim_data(m, std::make_shared<ZeroController>());
  auto w = std::make_shared<SpringAndTorque>();
  w->k = 50.0;
  w->T = 1e-3;
  d.object_wrench = w;
  RigidBodyState s0;
  s0.p_W_m = Eigen::Vector3d(0.01, 0, 0);
  set_state(m, d, s0, {Eigen::Vector3d::Zero()}, {Eigen::Vector3d::Zero()});
  const double omega = std::sqrt(50.0 / 0.2), Izz = o.body.inertia_B_kg_m2(2, 2);
  for (double t : {0.05, 0.13, 0.3}) {
    assert_true(advance_to(m, d, t) == IntegrateStatus::kOk);
    const RigidBodyState s = object_state(m, d);
    SG_ASSERT_NEAR(s.p_W_m.x(), 0.01 * std::cos(omega * t), 1e-8);
    SG_ASSERT_NEAR(s.w_W_rad_s.z(), 1e-3 * t / Izz, 1e-6);
  }
}

static void sphere_rests_on_a_plane_at_the_hertz_penetration(void**) {
  const double m_tip = 0.1;
  Rig r = incline_rig(Eigen::Vector3d(0, 0, -kG), 0.5, m_tip, 5e-3);
  // Start 0.3 mm higher than the answer: it must settle there by itself.
  r.d.y[r.m.q_offset[0] + 2] += 3e-4;
  assert_true(advance_to(r.m, r.d, 0.5) == IntegrateStatus::kOk);
  evaluate(r.m, r.d);
  const double delta = hertz_plane_delta(m_tip * kG);  // (9 F^2 / (16 E*^2 R))^(1/3)
  SG_ASSERT_REL(r.d.contacts[0].delta_n_m, delta, 5e-3);
  SG_ASSERT_REL(r.d.contacts[0].fn_N, m_tip * kG, 2e-3);
  assert_true(r.d.diag.max_penetration_m > delta);  // it overshot on landing, then settled
}

static void frictionless_elastic_bounce_conserves_energy(void**) {
  // A sphere thrown at a free tip: no gravity, friction, damping or actuation. (A sphere: its
  // curvature, hence the Hertz law's coefficient, is the same wherever the tip lands; on other
  // shapes the simulator re-takes the curvature as the contact point moves, a ~1e-6 effect.)
  HandModel h;
  h.name = "target";
  h.fingers.push_back(cartesian_tip(Eigen::Vector3d(0.1, 0.0, 0.0), 0.05, kTipMat));
  SimObject o;
  o.shape = make_superquadric({0.05, 0.05, 0.05}, 1, 1);
  o.material = ElasticMaterial{2e6, 0.35};
  o.body = make_rigid_body(0.2, inertia_kg_m2(o.shape, 0.2));
  ContactParams cp;
  cp.mu = 0.0;
  cp.relaxation_time_s = 0.0;
  const SimModel m = make_sim_model(h, o, cp, Eigen::Vector3d::Zero());
  RigidBodyState s0;
  s0.v_W_m_s = Eigen::Vector3d(0.3, 0.01, 0.02);  // slightly oblique
  s0.w_W_rad_s = Eigen::Vector3d(0.5, -1.0, 2.0);  // and spinning (frictionless: the spin is kept)
  auto energy_error = [&](double rtol, SimData* out) {
    SimData d = make_sim_data(m, std::make_shared<ZeroController>());
    d.settings.rtol = rtol;
    d.settings.atol = default_atol(m) * (rtol / 1e-7);
    set_state(m, d, s0, {Eigen::Vector3d::Zero()}, {Eigen::Vector3d::Zero()});
    const double E0 = total_energy(m, d);
    const double I = 0.4 * 0.2 * 0.05 * 0.05;  // solid sphere
    SG_ASSERT_REL(E0, 0.5 * 0.2 * s0.v_W_m_s.squaredNorm() + 0.5 * I * s0.w_W_rad_s.squaredNorm(), 1e-9);
    assert_true(advance_to(m, d, 0.4) == IntegrateStatus::kOk);
    const double err = std::fabs(total_energy(m, d) / E0 - 1.0);
    if (out) *out = d;
    return err;
  };
  SimData d;
  const double e_tight = energy_error(1e-11, &d);
  assert_true(d.diag.first_contact_s > 0.0);   // it did hit
  assert_false(d.diag.active[0]);              // and came off again
  assert_true(d.diag.max_penetration_m > 1e-5);
  SG_ASSERT_NEAR(e_tight, 0.0, 1e-7);
  // The residual is the integrator's (it shrinks with the tolerance), not the model's.
  assert_true(energy_error(1e-8, nullptr) > 10.0 * e_tight);
  SG_ASSERT_NEAR((object_state(m, d).w_W_rad_s - s0.w_W_rad_s).norm(), 0.0, 1e-9);
  // Momentum went into the tip: the object slowed down along x.
  assert_true(object_state(m, d).v_W_m_s.x() < 0.25);
}

static void incline_sticks_below_atan_mu_and_slides_above(void**) {
  const double mu = 0.5, m_tip = 0.05;
  // Gravity tilted by theta about y: the slab's top is an incline, downhill +x.
  auto g_of = [](double th) { return Eigen::Vector3d(kG * std::sin(th), 0, -kG * std::cos(th)); };
  {
    const double th = std::atan(0.8 * mu);  // tan theta = 0.4 < mu
    Rig r = incline_rig(g_of(th), mu, m_tip, 5e-3);
    assert_true(advance_to(r.m, r.d, 0.2) == IntegrateStatus::kOk);
    const double x1 = r.d.y[r.m.q_offset[0]];
    assert_true(advance_to(r.m, r.d, 0.4) == IntegrateStatus::kOk);
    const double x2 = r.d.y[r.m.q_offset[0]];
    SG_ASSERT_NEAR(x2 - x1, 0.0, 1e-6);          // at rest: no creep (< 1 % of the deflection)
    assert_true(std::fabs(x2) < 5e-4);           // only the elastic tangential deflection
    evaluate(r.m, r.d);
    SG_ASSERT_REL(r.d.contacts[0].ft_tip_W_N.norm(), m_tip * kG * std::sin(th), 5e-3);
    assert_false(r.d.contacts[0].slipping);
  }
  {
    const double th = std::atan(1.4 * mu);  // tan theta = 0.7 > mu
    Rig r = incline_rig(g_of(th), mu, m_tip, 2e-3);
    assert_true(advance_to(r.m, r.d, 0.1) == IntegrateStatus::kOk);
    const double v1 = r.d.y[r.m.qd_offset[0]];
    assert_true(advance_to(r.m, r.d, 0.3) == IntegrateStatus::kOk);
    const double v2 = r.d.y[r.m.qd_offset[0]];
    const double a = (v2 - v1) / 0.2;
    SG_ASSERT_REL(a, kG * (std::sin(th) - mu * std::cos(th)), 0.01);  // g (sin - mu cos)
    evaluate(r.m, r.d);
    assert_true(r.d.contacts[0].slipping);
    assert_true(r.d.diag.slip_events >= 1);
    assert_true(slip_distance_m(r.m, r.d, 0) > 0.01);
  }
}

static void step_api_matches_advance_to(void**) {
  Rig a = incline_rig(Eigen::Vector3d(0, 0, -kG), 0.5, 0.05, 2e-3);
  Rig b = incline_rig(Eigen::Vector3d(0, 0, -kG), 0.5, 0.05, 2e-3);
  a.d.settings.method = b.d.settings.method = IntegratorMethod::kRk4Fixed;
  a.d.settings.fixed_dt_s = b.d.settings.fixed_dt_s = 1e-4;
  for (int i = 0; i < 100; ++i) assert_true(step(a.m, a.d, 1e-3) == IntegrateStatus::kOk);
  assert_true(advance_to(b.m, b.d, 0.1) == IntegrateStatus::kOk);
  SG_ASSERT_NEAR(a.d.t_s, 0.1, 1e-12);
  SG_ASSERT_NEAR((a.d.y - b.d.y).norm(), 0.0, 1e-9);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(free_fall),
      cmocka_unit_test(object_wrench_enters_the_object_dynamics),
      cmocka_unit_test(sphere_rests_on_a_plane_at_the_hertz_penetration),
      cmocka_unit_test(frictionless_elastic_bounce_conserves_energy),
      cmocka_unit_test(incline_sticks_below_atan_mu_and_slides_above),
      cmocka_unit_test(step_api_matches_advance_to),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

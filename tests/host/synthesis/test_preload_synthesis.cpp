// Tests for synthesis/preload_synthesis: the program finds the smallest setpoints one hand can
// hold for every load, in cases whose optimum is derived by hand in the comments (statics of the
// stuck contacts with the friction safety factor sf), and its exact judgement refuses what
// does not hold.
#include "sg_test.hpp"

#include <cmath>

#include "softgrasp/synthesis/preload_synthesis.hpp"
#include "softgrasp/geometry/surface_chart.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;
static constexpr double kR = 0.04, kW = 2.0, kMu = 0.5, kSf = 1.25;  // sphere radius [m], weight [N]

static HandCompliance hand_of(FingerControl control, double kn, double kt, const char* name) {
  HandCompliance h;
  h.name = name;
  h.fingers = {FingerCompliance{control, kn, kt}};
  return h;
}
static HandCompliance force_hand() { return hand_of(FingerControl::kForce, kInf, kInf, "force"); }

static Vector6d force_at_centre(const Eigen::Vector3d& F) {
  Vector6d w = Vector6d::Zero();
  w.head<3>() = F;
  return w;
}

// Fixture: an elastic sphere (E 2 MPa, nu 0.35; no damage limit) held by rigid 10 mm tips.
static SynthesisProblem sphere_problem(int k, const HandCompliance& hand) {
  SynthesisProblem p;
  p.object.shape = make_superquadric({kR, kR, kR}, 1.0, 1.0);
  p.object.material = ElasticMaterial{2.0e6, 0.35};
  p.tip.radius_m = 0.01;
  p.tip.material = ElasticMaterial{};  // rigid
  p.mu = kMu;
  p.k = k;
  p.hand = hand;
  p.friction_safety = kSf;
  return p;
}

static std::vector<SurfacePoint> points_at(const Superquadric& sq, const std::vector<Eigen::Vector3d>& dirs) {
  std::vector<SurfacePoint> v;
  for (const auto& d : dirs) v.push_back(chart_point(sq, make_chart(d), 0, 0).sp);
  return v;
}

static void fix_all(SynthesisProblem& p, const std::vector<SurfacePoint>& pts) {
  for (int i = 0; i < p.k; ++i) {
    FixedContact f;
    f.index = i;
    f.point_B_m = pts[static_cast<size_t>(i)].p_B_m;
    p.fixed.push_back(f);
  }
}

static void antipodal_pair_under_tangential_loads(void** /*state*/) {
  // Two contacts at +-x, the weight W along -z, +y and (y - z)/sqrt(2): every load is
  // tangential to both contacts. By symmetry each contact carries W/2 in its tangent plane and
  // nothing about its axis; the first-order closure n . e = 0 for a translation normal to x, so
  // the normal forces stay at the settled preload P (position fingers) or P0 (force fingers).
  // Stuck within the safety factor: (W/2) / (mu P) <= 1/sf, so the least P is sf W / (2 mu)
  // = 1.25 * 2 / (2 * 0.5) = 2.5 N, whatever the hand.
  const double expect = kSf * kW / (2 * kMu);
  for (const HandCompliance& hand : {force_hand(), hand_compliance_preset("stiff"), hand_compliance_preset("sim_cartesian")}) {
    SynthesisProblem p = sphere_problem(2, hand);
    const std::vector<Eigen::Vector3d> dirs{Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 1, -1).normalized()};
    for (const Eigen::Vector3d& d : dirs)
      p.loads.push_back({"w", force_at_centre(kW * d)});
    const std::vector<SurfacePoint> pts = points_at(p.object.shape, {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0)});
    fix_all(p, pts);
    // Act
    const PreloadOptimum o = optimise_preload(p, pts, PreloadOptions{});
    // Assert
    SG_ASSERT_TRUE_MSG(o.converged && o.result.executable, "hand %s: %s, %s", hand.name.c_str(), o.status.c_str(), o.result.why.c_str());
    // The program (first-order kinematics) reaches the closed form; the exact judge also turns
    // the contact frames with the sinking ball (their normals tilt by u/(R + h), a few mrad),
    // which loads the contacts a little more: the executable value lies just above, within 3 %.
    SG_ASSERT_REL(o.nlp_value, expect, 1e-4);
    assert_true(o.result.value_N >= expect * (1 - 1e-6) && o.result.value_N <= expect * 1.03);
    assert_true(o.result.prediction.max_friction_use <= 1 / kSf + 1e-4);
    // The start (eq. 3.4's setpoints scaled until they hold) is never better than the optimum.
    assert_true(o.start.value_N >= o.result.value_N * (1 - 1e-9));
  }
}

static void three_on_a_ring_under_the_weight(void** /*state*/) {
  // Three contacts on the equator at 120 degrees, the weight W down (and, a second load, up):
  // tangential to every contact, shared equally by symmetry (identical fingers, a pure
  // translation along z), normal forces unchanged to first order: W/3 per contact, so
  // P = sf W / (3 mu) = 1.25 * 2 / 1.5 = 1.6667 N for the Cartesian servo hand of the hold test.
  SynthesisProblem p = sphere_problem(3, hand_compliance_preset("sim_cartesian"));
  p.loads.push_back({"down", force_at_centre({0, 0, -kW})});
  p.loads.push_back({"up", force_at_centre({0, 0, kW})});
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 3; ++i) dirs.emplace_back(std::cos(2 * kPi * i / 3), std::sin(2 * kPi * i / 3), 0);
  const std::vector<SurfacePoint> pts = points_at(p.object.shape, dirs);
  fix_all(p, pts);
  const PreloadOptimum o = optimise_preload(p, pts, PreloadOptions{});
  SG_ASSERT_TRUE_MSG(o.result.executable, "%s", o.result.why.c_str());
  // The program's (first-order) optimum is the closed form; the exact, frame-turning judge
  // raises the common setpoint by at most 3 % (see the first test), equally for all three.
  const double expect = kSf * kW / (3 * kMu);
  SG_ASSERT_REL(o.nlp_value, expect, 1e-4);
  assert_true(o.result.value_N >= expect * (1 - 1e-6) && o.result.value_N <= expect * 1.03);
  for (double P0 : o.result.preload_N) SG_ASSERT_REL(P0, o.result.preload_N[0], 1e-6);
}

static void free_ring_sinks_to_the_friction_angle(void** /*state*/) {
  // Three free contacts, force-controlled fingers (P = P0 in every load), one load: the weight
  // W down. By symmetry a ring at latitude -phi (below the equator). Normal force P pushes up by
  // P sin(phi) per contact; with c = mu / sf the vertical tangential force a contact can give is
  // at most c P cos(phi).
  //   unloaded:  3 P sin(phi) is held by friction:  sin(phi) <= c cos(phi), i.e. tan(phi) <= c;
  //   loaded:    3 (P sin(phi) + f_z) = W:          P >= W / (3 (sin(phi) + c cos(phi))).
  // The bound falls with phi up to tan(phi) = c, so the optimum has tan(phi*) = c, where
  // sin + c cos = 2 sin(phi*): P* = W / (6 sin(phi*)), both states at the friction limit.
  // (Over layouts that are not rings: per contact the pair (sin - c cos, sin + c cos) lies on
  // an ellipse; the largest mean of the second with the mean of the first <= 0 is at
  // tan(phi) = c on every contact, so the ring is the optimum of the vertical balance alone.)
  SynthesisProblem p = sphere_problem(3, force_hand());
  p.loads.push_back({"down", force_at_centre({0, 0, -kW})});
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 3; ++i) dirs.emplace_back(std::cos(2 * kPi * i / 3 + 0.2), std::sin(2 * kPi * i / 3 + 0.2), -0.1 - 0.05 * i);
  // The optimum sits exactly at the friction angle in the unloaded state, where a common scale
  // of the setpoints cannot lower the friction use: judge it with the program's own first-order
  // kinematics (with the turning frames the exact judge would refuse this knife edge).
  PreloadOptions po;
  po.judge_frame_turning = false;
  const PreloadOptimum o = optimise_preload(p, points_at(p.object.shape, dirs), po);
  SG_ASSERT_TRUE_MSG(o.converged && o.result.executable, "%s: %s", o.status.c_str(), o.result.why.c_str());
  const double phi = std::atan(kMu / kSf);
  SG_ASSERT_REL(o.nlp_value, kW / (6 * std::sin(phi)), 1e-4);
  SG_ASSERT_REL(o.result.value_N, kW / (6 * std::sin(phi)), 1e-4);
  for (const auto& sp : o.result.points) SG_ASSERT_NEAR(std::asin(sp.p_B_m.z() / kR), -phi, 2e-3);
}

static void damage_limit_refuses_a_preload_that_crushes(void** /*state*/) {
  // The antipodal pair needs 2.5 N (first test); a 2 N force limit leaves nothing executable.
  SynthesisProblem p = sphere_problem(2, hand_compliance_preset("stiff"));
  p.object.damage.max_normal_force_N = 2.0;
  p.loads.push_back({"down", force_at_centre({0, 0, -kW})});
  const std::vector<SurfacePoint> pts = points_at(p.object.shape, {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0)});
  fix_all(p, pts);
  const PreloadOptimum o = optimise_preload(p, pts, PreloadOptions{});
  assert_false(o.result.executable);
  assert_true(std::isinf(o.result.value_N));
  // judge_preload says why, at the unconstrained optimum's setpoints.
  const PreloadCandidate c = judge_preload(p, pts, {2.5, 2.5}, PreloadOptions{});
  assert_false(c.executable);
  SG_ASSERT_TRUE_MSG(c.why.find("damage") != std::string::npos, "%s", c.why.c_str());
}

static void bad_problems_throw_naming_the_field(void** /*state*/) {
  SynthesisProblem p = sphere_problem(2, hand_compliance_preset("stiff"));
  p.loads.push_back({"down", force_at_centre({0, 0, -kW})});
  const std::vector<SurfacePoint> pts = points_at(p.object.shape, {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0)});
  auto message = [&](const SynthesisProblem& q) {
    try {
      optimise_preload(q, pts, PreloadOptions{});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SynthesisProblem sf = p;
  sf.friction_safety = 0.9;
  assert_true(message(sf).find("safety.friction") != std::string::npos);
  SynthesisProblem three = p;
  three.hand.fingers.assign(3, FingerCompliance{});
  assert_true(message(three).find("hand.fingers") != std::string::npos);
  SynthesisProblem neg = p;
  neg.hand.fingers = {FingerCompliance{FingerControl::kPosition, -1.0, kInf}};
  assert_true(message(neg).find("normal_N_per_m") != std::string::npos);
  SynthesisProblem rigid = p;
  rigid.object.material.reset();
  assert_true(message(rigid).find("Hertz") != std::string::npos);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(antipodal_pair_under_tangential_loads),
      cmocka_unit_test(three_on_a_ring_under_the_weight),
      cmocka_unit_test(free_ring_sinks_to_the_friction_angle),
      cmocka_unit_test(damage_limit_refuses_a_preload_that_crushes),
      cmocka_unit_test(bad_problems_throw_naming_the_field),
  };
  return cmocka_run_group_tests_name("synthesis/preload_synthesis", tests, nullptr, nullptr);
}

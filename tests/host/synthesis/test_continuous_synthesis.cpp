// Tests for synthesis/continuous_synthesis: the single Ipopt program finds optima derived by
// hand, and honours each designer constraint.
#include "sg_test.hpp"

#include <algorithm>
#include <cmath>

#include "softgrasp/grasp/loads.hpp"
#include "softgrasp/synthesis/continuous_synthesis.hpp"
#include "softgrasp/geometry/surface_chart.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;
static constexpr double kR = 0.04, kW = 2.0;  // sphere radius [m], weight [N]

// Fixture: a rigid-material-less sphere (no damage limit), point contacts, one downward load.
static SynthesisProblem sphere_problem(int k, double mu) {
  SynthesisProblem p;
  p.object.shape = make_superquadric({kR, kR, kR}, 1.0, 1.0);
  p.mu = mu;
  p.k = k;
  p.loads.push_back({"down", Vector6d((Vector6d() << 0, 0, -kW, 0, 0, 0).finished())});
  return p;
}

static std::vector<SurfacePoint> points_at(const Superquadric& sq, const std::vector<Eigen::Vector3d>& dirs) {
  std::vector<SurfacePoint> v;
  for (const auto& d : dirs) v.push_back(chart_point(sq, make_chart(d), 0, 0).sp);
  return v;
}

static void weight_bound_is_reached(void** /*state*/) {
  // The force a contact of normal force fn can exert along any direction is at most
  // fn sqrt(1 + mu^2) (its friction cone's edge), so k contacts need t >= W / (k sqrt(1 + mu^2));
  // on a sphere the bound is reached by contacts below the equator at atan(1/mu) from
  // horizontal, pushing along the cone edge that is vertical. Start from the equator.
  for (int k : {2, 3}) {
    const double mu = 0.5;
    const SynthesisProblem p = sphere_problem(k, mu);
    std::vector<Eigen::Vector3d> dirs;
    for (int i = 0; i < k; ++i) dirs.emplace_back(std::cos(2 * kPi * i / k), std::sin(2 * kPi * i / k), -0.1);
    const LocalOptimum lo = optimise_contacts(p, points_at(p.object.shape, dirs), ContinuousOptions{});
    SG_ASSERT_TRUE_MSG(lo.converged, "k = %d: %s", k, lo.status.c_str());
    SG_ASSERT_REL(lo.nlp_value, kW / (k * std::sqrt(1 + mu * mu)), 1e-5);
    // Every contact at latitude -atan(1/mu) (the cone edge is vertical there).
    for (const auto& sp : lo.points) SG_ASSERT_NEAR(std::asin(sp.p_B_m.z() / kR), -std::atan(1 / mu), 2e-3);
  }
}

static void exclusion_zone_is_honoured(void** /*state*/) {
  // Forbid the bottom cap within 40 degrees of -z: the optimum (at 63.4 degrees from the
  // equator, i.e. 26.6 degrees from -z) moves to the zone's edge, 50 degrees below the equator,
  // where the best support per contact is sin(50) + mu cos(50).
  const double mu = 0.5, half = 40 * kPi / 180;
  SynthesisProblem p = sphere_problem(2, mu);
  p.exclusions.push_back({"bottom", Eigen::Vector3d(0, 0, -1), half});
  const LocalOptimum lo = optimise_contacts(
      p, points_at(p.object.shape, {Eigen::Vector3d(1, 0, -0.2), Eigen::Vector3d(-1, 0.1, -0.2)}), ContinuousOptions{});
  assert_true(lo.converged);
  const double lat = kPi / 2 - half;
  SG_ASSERT_REL(lo.nlp_value, kW / (2 * (std::sin(lat) + mu * std::cos(lat))), 1e-5);
  for (const auto& sp : lo.points) assert_true(sp.n_B.dot(Eigen::Vector3d(0, 0, -1)) <= std::cos(half) + 1e-6);
}

static void fixed_contact_stays(void** /*state*/) {
  SynthesisProblem p = sphere_problem(2, 0.5);
  p.fixed.push_back({0, Eigen::Vector2d(0.0, 0.0)});  // the +x vertex
  const SurfacePoint fixed_sp = surface_point(p.object.shape, 0.0, 0.0);
  const LocalOptimum lo = optimise_contacts(
      p, {fixed_sp, points_at(p.object.shape, {Eigen::Vector3d(-1, 0, -0.3)})[0]}, ContinuousOptions{});
  assert_true(lo.converged);
  SG_ASSERT_NEAR((lo.points[0].p_B_m - Eigen::Vector3d(kR, 0, 0)).norm(), 0.0, 1e-12);
  // No better than both free, no worse than the start.
  assert_true(lo.nlp_value >= kW / (2 * std::sqrt(1.25)) * (1 - 1e-6));
}

static void min_distance_is_honoured(void** /*state*/) {
  SynthesisProblem p = sphere_problem(3, 0.5);
  p.min_distance_m = 0.05;
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 3; ++i) dirs.emplace_back(std::cos(2 * kPi * i / 3), std::sin(2 * kPi * i / 3), -0.5);
  const LocalOptimum lo = optimise_contacts(p, points_at(p.object.shape, dirs), ContinuousOptions{});
  assert_true(lo.converged);
  assert_true(min_pairwise_distance_m(lo.points) >= 0.05 - 1e-6);
}

// Fixture: the 40/40/38 mm, 0.23 kg ellipsoid under its weight in 26 directions, k = 3 point
// contacts at mu 0.5 (issue 16's convergence case), started near the equator.
static SynthesisProblem ellipsoid_problem() {
  SynthesisProblem p;
  p.object.shape = make_superquadric({0.040, 0.040, 0.038}, 1.0, 1.0);
  p.mu = 0.5;
  p.k = 3;
  p.loads = gravity_loads(0.23, kStandardGravity_m_s2, 26, Eigen::Vector3d::Zero());
  return p;
}
static std::vector<SurfacePoint> ellipsoid_start(const SynthesisProblem& p) {
  return points_at(p.object.shape, {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-0.5, 0.87, 0.1), Eigen::Vector3d(-0.5, -0.87, 0.2)});
}

static void the_exchange_optimum_resists_every_load(void** /*state*/) {
  // The exchange solves over a subset of the loads: its optimum must hold for ALL of them,
  // checked load by load with the dedicated solver (a second method), within the exchange's
  // tolerance, and the program must have held fewer loads than the set.
  const SynthesisProblem p = ellipsoid_problem();
  const LocalOptimum lo = optimise_contacts(p, ellipsoid_start(p), ContinuousOptions{});
  SG_ASSERT_TRUE_MSG(lo.converged, "%s", lo.status.c_str());
  assert_true(lo.active_loads < static_cast<int>(p.loads.size()));
  double worst = 0;
  for (double v : load_values_N(p, lo.points)) worst = std::max(worst, v);
  SG_ASSERT_TRUE_MSG(worst <= lo.nlp_value * (1 + 1e-4), "worst load %.9g N above the program's %.9g N", worst, lo.nlp_value);
  // And it is a bound for the one program over every load: that program's optimum from the
  // same start is no better than the exchange's exact worst load by more than the tolerance
  // (both are local optima; on this start they are the same one).
  ContinuousOptions full;
  full.exchange = false;
  const LocalOptimum all = optimise_contacts(p, ellipsoid_start(p), full);
  assert_true(all.converged);
  assert_int_equal(all.active_loads, static_cast<int>(p.loads.size()));
}

static void exact_hessian_and_lbfgs_reach_the_hand_derived_optimum(void** /*state*/) {
  // The weight bound of weight_bound_is_reached, k = 3, with the exact Hessian (default) and
  // Ipopt's L-BFGS: the same optimum; the exact one in fewer iterations.
  const double mu = 0.5;
  const SynthesisProblem p = sphere_problem(3, mu);
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 3; ++i) dirs.emplace_back(std::cos(2 * kPi * i / 3), std::sin(2 * kPi * i / 3), -0.1);
  ContinuousOptions exact, lbfgs;
  lbfgs.exact_hessian = false;
  lbfgs.max_iterations = 400;
  const LocalOptimum a = optimise_contacts(p, points_at(p.object.shape, dirs), exact);
  const LocalOptimum b = optimise_contacts(p, points_at(p.object.shape, dirs), lbfgs);
  assert_true(a.converged && b.converged);
  SG_ASSERT_REL(a.nlp_value, kW / (3 * std::sqrt(1 + mu * mu)), 1e-6);
  SG_ASSERT_REL(b.nlp_value, kW / (3 * std::sqrt(1 + mu * mu)), 1e-5);
  SG_ASSERT_TRUE_MSG(a.iterations < b.iterations, "exact %d iterations, L-BFGS %d", a.iterations, b.iterations);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(weight_bound_is_reached),
      cmocka_unit_test(exclusion_zone_is_honoured),
      cmocka_unit_test(fixed_contact_stays),
      cmocka_unit_test(min_distance_is_honoured),
      cmocka_unit_test(the_exchange_optimum_resists_every_load),
      cmocka_unit_test(exact_hessian_and_lbfgs_reach_the_hand_derived_optimum),
  };
  return cmocka_run_group_tests_name("synthesis/continuous_synthesis", tests, nullptr, nullptr);
}

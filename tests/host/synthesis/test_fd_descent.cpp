// Tests for synthesis/fd_descent: finite-difference gradient descent on the exact quality
// reaches optima derived by hand from a perturbed start, is never worse than its start, keeps
// fixed contacts and designer constraints, and says how it stopped.
#include "sg_test.hpp"

#include <cmath>
#include <stdexcept>

#include "softgrasp/synthesis/fd_descent.hpp"
#include "softgrasp/synthesis/layout_value.hpp"
#include "host/synthesis/sphere_fixture.hpp"

using namespace softgrasp;
using namespace sphere_fixture;

static void reaches_the_weight_bound_from_a_perturbed_start(void** /*state*/) {
  // Fixture. A contact of normal force fn exerts at most fn sqrt(1 + mu^2) along any direction
  // (its cone's edge), so three contacts need max fn >= W / (3 sqrt(1 + mu^2)); the bound is
  // reached by contacts 120 degrees apart at latitude -atan(1/mu), whose cone edge is vertical.
  ThreeOnASphere f;
  auto& [p, ws, start] = f;
  FdOptions o;
  o.max_evaluations = 20000;
  // Act.
  const LocalOptimum lo = fd_descent(p, start, o, ws);
  // Assert: stationary, with at least 90 % of the start's excess over the bound removed (the
  // start is 87 % above it). The value is nonsmooth near the optimum (the three normal forces
  // tie at the maximum, and the contacts' forces move between the inside and the edge of their
  // cones), so the descent ends at a kink near it rather than on it, and which kink depends on
  // the last digits of the force solutions: measured 1.8 % above with one force solver build,
  // 4.7 % with its step-length change (issue 16). Within 10 % of the bound is what fd promises.
  SG_ASSERT_TRUE_MSG(lo.converged, "status %s after %d evaluations", lo.status.c_str(), lo.iterations);
  const double bound = kW / (3 * std::sqrt(1 + kMu * kMu));
  assert_true(exact_quality(p, start, ws) > 1.8 * bound);
  const double excess0 = exact_quality(p, start, ws) - bound;
  SG_ASSERT_TRUE_MSG(lo.nlp_value >= bound * (1 - 1e-9) && lo.nlp_value - bound <= 0.1 * excess0, "value %.6f N, bound %.6f N (%s, %d evaluations)",
                     lo.nlp_value, bound, lo.status.c_str(), lo.iterations);
  SG_ASSERT_REL(exact_quality(p, lo.points, ws), lo.nlp_value, 1e-12);
  assert_true(lo.recentres > 0);
}

static void lower_hemisphere_excluded_puts_contacts_on_the_equator(void** /*state*/) {
  // Fixture: no contact may have its outward normal below the equator (exclusion of half angle
  // pi/2 about -z). Above the equator a push presses the object down, so the best contacts are
  // on the equator, pushing horizontally: friction alone carries the weight, mu fn >= W / 3,
  // fn = W / (3 mu) (the "perpendicular to the load, W / (k mu)" grasp).
  ThreeOnASphere f;
  auto& [p, ws, start] = f;
  p.exclusions.push_back({"lower", Eigen::Vector3d(0, 0, -1), kPi / 2});
  // Act.
  const LocalOptimum lo = fd_descent(p, perturbed_start(p.object.shape, {0.1, 0.3, 0.05}), FdOptions{}, ws);
  // Assert: within 0.5 % (measured: 2e-6 relative), every contact within 0.01 rad of the
  // equator and never below it.
  const double bound = kW / (3 * kMu);
  SG_ASSERT_TRUE_MSG(lo.nlp_value <= bound * 1.005 && lo.nlp_value >= bound * (1 - 1e-6), "value %.6f N, bound %.6f N (%s)",
                     lo.nlp_value, bound, lo.status.c_str());
  for (const auto& sp : lo.points) {
    assert_true(sp.n_B.z() >= -1e-6);
    SG_ASSERT_NEAR(std::asin(sp.p_B_m.z() / kR), 0.0, 0.01);
  }
}

static void never_worse_than_its_start(void** /*state*/) {
  // Fixture: an ellipsoid under its weight in 26 orientations (a max over 26 loads), with a
  // minimum distance; starts spread over the surface; one run with a budget too small to finish.
  SynthesisProblem p;
  p.object.shape = make_superquadric({0.040, 0.040, 0.038}, 1.0, 1.0);
  p.mu = kMu;
  p.k = 3;
  p.min_distance_m = 0.03;
  p.loads = gravity_loads(0.23, kStandardGravity_m_s2, 26, Eigen::Vector3d::Zero());
  ForceSolverWorkspace ws(3);
  const std::vector<std::vector<Eigen::Vector3d>> starts = {
      {{1, 0, 0.2}, {-0.5, 0.87, -0.1}, {-0.5, -0.87, 0.3}},
      {{0.2, 1, -0.4}, {-1, -0.3, 0.1}, {0.6, -0.8, 0.5}},
  };
  for (const auto& dirs : starts) {
    const std::vector<SurfacePoint> s = points_at(p.object.shape, dirs);
    const double v0 = exact_quality(p, s, ws);
    assert_true(std::isfinite(v0));
    FdOptions o;
    for (int budget : {40, 3000}) {
      o.max_evaluations = budget;
      // Act.
      const LocalOptimum lo = fd_descent(p, s, o, ws);
      // Assert.
      SG_ASSERT_TRUE_MSG(lo.nlp_value <= v0, "budget %d: %g N worse than the start's %g N", budget, lo.nlp_value, v0);
      assert_true(lo.iterations <= budget);
      assert_true(layout_admissible(p, lo.points));
      if (budget == 40) assert_string_equal(lo.status.c_str(), "budget");
      else SG_ASSERT_TRUE_MSG(lo.nlp_value < v0 * 0.99, "3000 evaluations gained less than 1 %%: %g from %g", lo.nlp_value, v0);
    }
  }
}

static void fixed_contact_stays(void** /*state*/) {
  ThreeOnASphere f;
  auto& [p, ws, s] = f;
  p.fixed.push_back({0, Eigen::Vector2d(0.0, 0.0)});  // the +x vertex
  s[0] = surface_point(p.object.shape, 0.0, 0.0);
  const LocalOptimum lo = fd_descent(p, s, FdOptions{}, ws);
  SG_ASSERT_NEAR((lo.points[0].p_B_m - Eigen::Vector3d(kR, 0, 0)).norm(), 0.0, 1e-15);
  assert_true(lo.nlp_value < exact_quality(p, s, ws));
}

static void infeasible_start_is_returned_as_it_is(void** /*state*/) {
  // Two contacts closer than the minimum distance: +inf, nothing to descend from.
  ThreeOnASphere f;
  auto& [p, ws, start] = f;
  p.min_distance_m = 0.02;
  const std::vector<SurfacePoint> s = points_at(p.object.shape, {{1, 0, 0}, {1, 0.05, 0}, {-1, 0, -0.2}});
  const LocalOptimum lo = fd_descent(p, s, FdOptions{}, ws);
  assert_string_equal(lo.status.c_str(), "infeasible-start");
  assert_false(lo.converged);
  assert_int_equal(lo.iterations, 1);
  for (size_t i = 0; i < s.size(); ++i) assert_true(lo.points[i].p_B_m == s[i].p_B_m);
}

static void bad_options_and_starts_throw(void** /*state*/) {
  ThreeOnASphere f;
  auto& [p, ws, s] = f;
  FdOptions o;
  o.difference_step = 0;
  bool threw = false;
  try { fd_descent(p, s, o, ws); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
  threw = false;
  try { fd_descent(p, {s[0], s[1]}, FdOptions{}, ws); } catch (const std::invalid_argument& e) { threw = std::string(e.what()).find("k = 3") != std::string::npos; }
  assert_true(threw);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(reaches_the_weight_bound_from_a_perturbed_start),
      cmocka_unit_test(lower_hemisphere_excluded_puts_contacts_on_the_equator),
      cmocka_unit_test(never_worse_than_its_start),
      cmocka_unit_test(fixed_contact_stays),
      cmocka_unit_test(infeasible_start_is_returned_as_it_is),
      cmocka_unit_test(bad_options_and_starts_throw),
  };
  return cmocka_run_group_tests_name("synthesis/fd_descent", tests, nullptr, nullptr);
}

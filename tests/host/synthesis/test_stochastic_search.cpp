// Tests for synthesis/stochastic_search: the simulated-annealing neighbourhood search is
// deterministic for a seed, only ever accepts admissible layouts, reaches an optimum derived by
// hand, and returns the best layout it accepted.
#include "sg_test.hpp"

#include <cmath>
#include <stdexcept>

#include "host/synthesis/sphere_fixture.hpp"
#include "softgrasp/synthesis/layout_value.hpp"
#include "softgrasp/synthesis/stochastic_search.hpp"

using namespace softgrasp;
using namespace sphere_fixture;

static void the_same_seed_gives_the_same_layout(void** /*state*/) {
  // Fixture.
  ThreeOnASphere f;
  auto& [p, ws, s] = f;
  StochasticOptions o;
  o.max_evaluations = 300;
  o.seed = 7;
  // Act.
  const LocalOptimum a = stochastic_search(p, s, o, ws), b = stochastic_search(p, s, o, ws);
  o.seed = 8;
  const LocalOptimum c = stochastic_search(p, s, o, ws);
  // Assert: bit for bit the same for seed 7; another seed walks elsewhere.
  assert_true(a.nlp_value == b.nlp_value);
  assert_int_equal(a.recentres, b.recentres);
  for (size_t i = 0; i < a.points.size(); ++i) assert_true(a.points[i].p_B_m == b.points[i].p_B_m);
  bool differs = c.nlp_value != a.nlp_value;
  for (size_t i = 0; i < a.points.size(); ++i) differs = differs || c.points[i].p_B_m != a.points[i].p_B_m;
  assert_true(differs);
  assert_string_equal(a.status.c_str(), "cooled");
  assert_int_equal(a.iterations, 300);
}

static void every_accepted_layout_is_admissible(void** /*state*/) {
  // Fixture: a minimum distance of 1.2 R and a forbidden cap of 60 degrees about -z (where the
  // unconstrained optimum lies, 63 degrees below the equator): both bind.
  ThreeOnASphere f;
  auto& [p, ws, start] = f;
  p.min_distance_m = 1.2 * kR;
  p.exclusions.push_back({"bottom", Eigen::Vector3d(0, 0, -1), 60 * kPi / 180});
  const std::vector<SurfacePoint> s = perturbed_start(p.object.shape, {-0.3, -0.3, -0.3});
  assert_true(std::isfinite(exact_quality(p, s, ws)));
  StochasticOptions o;
  o.max_evaluations = 600;
  int accepted = 0, bad = 0;
  o.on_accept = [&](const std::vector<SurfacePoint>& x, double v) {
    ++accepted;
    // (the tolerances of layout_admissible: 1e-9 relative on the distance, 1e-6 on a zone's edge)
    const bool ok = layout_admissible(p, x) && min_pairwise_distance_m(x) >= p.min_distance_m * (1 - 1e-9) &&
                    std::isfinite(v) && v == exact_quality(p, x, ws);
    for (const auto& sp : x) bad += sp.n_B.dot(Eigen::Vector3d(0, 0, -1)) > std::cos(60 * kPi / 180) + 1e-6;
    bad += !ok;
  };
  // Act.
  const LocalOptimum lo = stochastic_search(p, s, o, ws);
  // Assert.
  assert_true(accepted > 10);
  assert_int_equal(bad, 0);
  assert_true(layout_admissible(p, lo.points));
  assert_true(lo.nlp_value <= exact_quality(p, s, ws));
}

static void reaches_the_weight_bound(void** /*state*/) {
  // Fixture: as test_fd_descent, the bound W / (3 sqrt(1 + mu^2)) of three contacts under one
  // load W (contacts 120 degrees apart at latitude -atan(1/mu)).
  ThreeOnASphere f;
  auto& [p, ws, start] = f;
  StochasticOptions o;
  o.max_evaluations = 3000;
  // Act.
  const LocalOptimum lo = stochastic_search(p, start, o, ws);
  // Assert: within 1 % (the end of the schedule moves contacts by sigma_end = 0.002 rad).
  const double bound = kW / (3 * std::sqrt(1 + kMu * kMu));
  SG_ASSERT_TRUE_MSG(lo.nlp_value >= bound * (1 - 1e-9) && lo.nlp_value <= bound * 1.01, "value %.6f N, bound %.6f N",
                     lo.nlp_value, bound);
  SG_ASSERT_REL(exact_quality(p, lo.points, ws), lo.nlp_value, 1e-12);
}

static void infeasible_start_and_bad_options(void** /*state*/) {
  ThreeOnASphere f;
  auto& [p, ws, s] = f;
  p.min_distance_m = 0.1;  // more than the sphere's diameter allows for three contacts
  const LocalOptimum lo = stochastic_search(p, s, StochasticOptions{}, ws);
  assert_string_equal(lo.status.c_str(), "infeasible-start");
  assert_false(lo.converged);
  StochasticOptions o;
  o.sigma_end = -1;
  bool threw = false;
  try { stochastic_search(sphere_problem(3), s, o, ws); } catch (const std::invalid_argument& e) { threw = std::string(e.what()).find("sigma") != std::string::npos; }
  assert_true(threw);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_same_seed_gives_the_same_layout),
      cmocka_unit_test(every_accepted_layout_is_admissible),
      cmocka_unit_test(reaches_the_weight_bound),
      cmocka_unit_test(infeasible_start_and_bad_options),
  };
  return cmocka_run_group_tests_name("synthesis/stochastic_search", tests, nullptr, nullptr);
}

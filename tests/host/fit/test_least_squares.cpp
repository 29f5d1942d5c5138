// Tests for fit/least_squares: Student's t against printed tables, linear least squares against
// the hand formulas, Levenberg-Marquardt on a problem with a known optimum, and the coverage of
// the intervals over many noisy repetitions (the intervals must mean what they say).
#include "sg_test.hpp"

#include "softgrasp/fit/least_squares.hpp"

using namespace softgrasp;

static void student_t_matches_tables(void** /*state*/) {
  // Two-sided 95 % critical values (any statistics table, e.g. Abramowitz & Stegun 26.10).
  SG_ASSERT_NEAR(student_t_quantile(0.975, 1), 12.7062, 1e-4);
  SG_ASSERT_NEAR(student_t_quantile(0.975, 2), 4.3027, 1e-4);
  SG_ASSERT_NEAR(student_t_quantile(0.975, 10), 2.2281, 1e-4);
  SG_ASSERT_NEAR(student_t_quantile(0.975, 60), 2.0003, 1e-4);
  SG_ASSERT_NEAR(student_t_quantile(0.995, 20), 2.8453, 1e-4);
  SG_ASSERT_NEAR(student_t_quantile(0.975, 1e7), 1.95996, 1e-4);  // the normal limit
  SG_ASSERT_NEAR(student_t_quantile(0.025, 10), -2.2281, 1e-4);
  // dof 1 is Cauchy: P(T <= t) = 1/2 + atan(t)/pi.
  SG_ASSERT_NEAR(student_t_cdf(0.7, 1), 0.5 + std::atan(0.7) / M_PI, 1e-12);
  SG_ASSERT_NEAR(student_t_cdf(-0.7, 1), 0.5 - std::atan(0.7) / M_PI, 1e-12);
  // dof 2: P(T <= t) = 1/2 + t / (2 sqrt(2 + t^2)).
  SG_ASSERT_NEAR(student_t_cdf(1.3, 2), 0.5 + 1.3 / (2 * std::sqrt(2 + 1.69)), 1e-12);
}

static void linear_fit_matches_hand_formulas(void** /*state*/) {
  // x = 1..5, y = 2, 4.1, 5.9, 8.2, 9.8: Sxx = 10, slope = Sxy / Sxx.
  Eigen::VectorXd x(5), y(5);
  x << 1, 2, 3, 4, 5;
  y << 2, 4.1, 5.9, 8.2, 9.8;
  const LinearFit f = linear_fit(x, y);
  const double ym = y.mean(), sxy = ((x.array() - 3.0) * (y.array() - ym)).sum();
  SG_ASSERT_NEAR(f.slope.value, sxy / 10.0, 1e-12);
  SG_ASSERT_NEAR(f.intercept.value, ym - 3.0 * sxy / 10.0, 1e-12);
  const Eigen::VectorXd r = (f.intercept.value + f.slope.value * x.array()).matrix() - y;
  const double s2 = r.squaredNorm() / 3.0;
  SG_ASSERT_NEAR(f.slope.std_error, std::sqrt(s2 / 10.0), 1e-12);
  SG_ASSERT_NEAR(f.intercept.std_error, std::sqrt(s2 * (0.2 + 9.0 / 10.0)), 1e-12);
  SG_ASSERT_NEAR(f.slope.ci_high - f.slope.value, 3.18245 * f.slope.std_error, 1e-4 * f.slope.std_error);
  assert_true(f.stats.r2 > 0.99 && f.stats.r2 < 1.0);
}

static void lm_finds_exponential_decay(void** /*state*/) {
  // y = 5 exp(-0.7 t) exactly: LM from far away reaches it, with zero residual.
  const int n = 30;
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0, 6), y(n);
  for (int i = 0; i < n; ++i) y[i] = 5 * std::exp(-0.7 * t[i]);
  const ResidualFn f = [&](const Eigen::VectorXd& p, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r.resize(n);
    J.resize(n, 2);
    for (int i = 0; i < n; ++i) {
      const double e = std::exp(-p[1] * t[i]);
      r[i] = p[0] * e - y[i];
      J(i, 0) = e;
      J(i, 1) = -p[0] * t[i] * e;
    }
  };
  const LmResult res = levenberg_marquardt(f, Eigen::Vector2d(1.0, 3.0), y);
  SG_ASSERT_NEAR(res.p[0], 5.0, 1e-8);
  SG_ASSERT_NEAR(res.p[1], 0.7, 1e-8);
  assert_true(res.converged);
  // The numeric Jacobian reaches the same point.
  const LmResult num = levenberg_marquardt(with_numeric_jacobian([&](const Eigen::VectorXd& p) {
    return ((p[0] * (-p[1] * t.array()).exp()).matrix() - y).eval();
  }), Eigen::Vector2d(1.0, 3.0), y);
  SG_ASSERT_NEAR(num.p[1], 0.7, 1e-7);
}

static void intervals_cover_the_truth_95_percent_of_the_time(void** /*state*/) {
  // 400 noisy repetitions of y = 2 + 3 x with 12 points: the 95 % intervals of the slope (linear)
  // and of the decay rate (LM) must contain the truth in about 95 % of them. The binomial
  // standard deviation of the count is sqrt(400 .95 .05) = 4.4, so [360, 393] is +-7.5 sigma wide
  // on the low side: a wrong t (e.g. the normal 1.96) or a wrong s^2 lands outside.
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  int lin_hits = 0, lm_hits = 0;
  const int reps = 400, n = 12;
  for (int k = 0; k < reps; ++k) {
    Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(n, 0, 2), y(n), y2(n);
    for (int i = 0; i < n; ++i) {
      y[i] = 2 + 3 * x[i] + noise(rng);
      y2[i] = 5 * std::exp(-0.7 * x[i] * 2) + 0.05 * noise(rng);
    }
    lin_hits += linear_fit(x, y).slope.contains(3.0);
    const LmResult r = levenberg_marquardt(with_numeric_jacobian([&](const Eigen::VectorXd& p) {
      return ((p[0] * (-p[1] * 2 * x.array()).exp()).matrix() - y2).eval();
    }), Eigen::Vector2d(4.0, 1.0), y2);
    lm_hits += r.params[1].contains(0.7);
  }
  SG_ASSERT_TRUE_MSG(lin_hits >= 360 && lin_hits <= 393, "linear coverage %d / %d", lin_hits, reps);
  SG_ASSERT_TRUE_MSG(lm_hits >= 360 && lm_hits <= 393, "LM coverage %d / %d", lm_hits, reps);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(student_t_matches_tables),
      cmocka_unit_test(linear_fit_matches_hand_formulas),
      cmocka_unit_test(lm_finds_exponential_decay),
      cmocka_unit_test(intervals_cover_the_truth_95_percent_of_the_time),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

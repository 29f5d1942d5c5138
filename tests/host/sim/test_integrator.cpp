// Tests for sim/integrator: Dormand-Prince error control and RK4's fourth order.
#include "sg_test.hpp"

#include "softgrasp/sim/integrator.hpp"

using namespace softgrasp;

namespace {
// Harmonic oscillator x'' = -w^2 x: x = cos(w t).
struct Oscillator final : OdeSystem {
  double w = 3.0;
  void rhs(double, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    dy.resize(2);
    dy[0] = y[1];
    dy[1] = -w * w * y[0];
  }
};

double error_at(IntegratorSettings s, double T) {
  Oscillator o;
  Eigen::VectorXd y(2);
  y << 1.0, 0.0;
  double t = 0;
  IntegratorWorkspace ws;
  IntegratorStats st;
  assert_true(integrate(o, t, y, T, s, ws, st) == IntegrateStatus::kOk);
  SG_ASSERT_NEAR(t, T, 0);
  return std::fabs(y[0] - std::cos(o.w * T));
}
}  // namespace

static void adaptive_meets_its_tolerance(void**) {
  IntegratorSettings s;
  s.h_max_s = 1.0;
  s.rtol = 1e-8;
  s.atol = Eigen::VectorXd::Constant(2, 1e-10);
  const double e = error_at(s, 10.0);
  // Global error over ~5 periods: a small multiple of the local tolerance.
  assert_true(e < 1e-6);
  s.rtol = 1e-4;
  s.atol = Eigen::VectorXd::Constant(2, 1e-6);
  const double e_loose = error_at(s, 10.0);
  assert_true(e_loose > e);  // the control is real: a looser tolerance gives a larger error
}

static void rk4_is_fourth_order(void**) {
  IntegratorSettings s;
  s.method = IntegratorMethod::kRk4Fixed;
  s.fixed_dt_s = 0.01;
  const double e1 = error_at(s, 2.0);
  s.fixed_dt_s = 0.005;
  const double e2 = error_at(s, 2.0);
  SG_ASSERT_NEAR(std::log2(e1 / e2), 4.0, 0.15);
}

static void stops_exactly_at_the_end_time(void**) {
  IntegratorSettings s;
  s.method = IntegratorMethod::kRk4Fixed;
  s.fixed_dt_s = 0.03;  // not a divisor of 0.1
  Oscillator o;
  Eigen::VectorXd y(2);
  y << 1.0, 0.0;
  double t = 0;
  IntegratorWorkspace ws;
  IntegratorStats st;
  assert_true(integrate(o, t, y, 0.1, s, ws, st) == IntegrateStatus::kOk);
  SG_ASSERT_NEAR(t, 0.1, 0);
  SG_ASSERT_NEAR(y[0], std::cos(0.3), 1e-6);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(adaptive_meets_its_tolerance),
      cmocka_unit_test(rk4_is_fourth_order),
      cmocka_unit_test(stops_exactly_at_the_end_time),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

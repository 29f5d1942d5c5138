// Tests for sim/integrator: Dormand-Prince error control and RK4's fourth order, located events,
// dense output.
#include "sg_test.hpp"

#include <limits>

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

// The oscillator from (1, 0) over [0, T]: |x(T) - cos(w T)|; its counts into st.
double oscillate(const IntegratorSettings& s, double T, IntegratorStats& st, DenseSampler* sp = nullptr) {
  Oscillator o;
  Eigen::VectorXd y(2);
  y << 1.0, 0.0;
  double t = 0;
  IntegratorWorkspace ws;
  assert_true(integrate(o, t, y, T, s, ws, st, sp) == IntegrateStatus::kOk);
  SG_ASSERT_NEAR(t, T, 0);
  return std::fabs(y[0] - std::cos(o.w * T));
}

double error_at(const IntegratorSettings& s, double T) {
  IntegratorStats st;
  return oscillate(s, T, st);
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

namespace {
// x' = r with r = 1 until x reaches 0.3, then r = 2 (an event: the right-hand side switches):
// x(1) = 0.3 + 2 (1 - 0.3) = 1.7, the switch at t = 0.3.
struct Switch final : OdeSystem {
  double rate = 1.0, switched_at = -1.0;
  double cap_after_s = std::numeric_limits<double>::infinity();  ///< step_cap_after_events_s
  double first_step_after_s = -1.0;                              ///< the first accepted step after the switch
  double step_cap_after_events_s() override { return cap_after_s; }
  bool post_step(double t, Eigen::VectorXd&) override {
    if (switched_at >= 0.0 && first_step_after_s < 0.0 && t > switched_at) first_step_after_s = t - switched_at;
    return false;
  }
  void rhs(double, const Eigen::VectorXd&, Eigen::VectorXd& dy) override {
    dy.resize(1);
    dy[0] = rate;
  }
  int event_count() override { return 1; }
  bool events_armed() override { return rate == 1.0; }
  void event_values(double, const Eigen::VectorXd& y, double* g) override { g[0] = rate == 1.0 ? y[0] - 0.3 : -1.0; }
  void apply_event(int j, double t, Eigen::VectorXd&) override {
    assert_int_equal(j, 0);
    rate = 2.0;
    switched_at = t;
  }
};

// Integrates Switch over [0, 1] with s: the end is exact to round-off and the switch at 0.3 s,
// one event.
void expect_located_switch(const IntegratorSettings& s) {
  Switch sys;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(1);
  double t = 0;
  IntegratorWorkspace ws;
  IntegratorStats st;
  assert_true(integrate(sys, t, y, 1.0, s, ws, st) == IntegrateStatus::kOk);
  SG_ASSERT_NEAR(y[0], 1.7, 1e-9);
  SG_ASSERT_NEAR(sys.switched_at, 0.3, 1e-9);
  assert_int_equal(st.events, 1);
}
}  // namespace

// The switch is located inside the step (steps of 0.25 s and 0.07 s do not end at 0.3 s): the
// end is exact to round-off, where switching at the step's end would be off by up to a step.
static void events_are_located_inside_the_step(void**) {
  IntegratorSettings s;
  s.h_init_s = 0.25;
  s.h_max_s = 0.25;
  expect_located_switch(s);
  s.method = IntegratorMethod::kRk4Fixed;
  s.fixed_dt_s = 0.07;
  expect_located_switch(s);
}

// A system may bound the step after its events (the simulator's contact onset): the first
// step after the switch is at most that long, and the result is as exact as without it.
static void the_step_after_an_event_keeps_the_systems_cap(void**) {
  IntegratorSettings s;
  s.h_init_s = 0.25;
  s.h_max_s = 0.25;
  Switch free, capped;
  capped.cap_after_s = 1e-4;
  for (Switch* sys : {&free, &capped}) {
    Eigen::VectorXd y = Eigen::VectorXd::Zero(1);
    double t = 0;
    IntegratorWorkspace ws;
    IntegratorStats st;
    assert_true(integrate(*sys, t, y, 1.0, s, ws, st) == IntegrateStatus::kOk);
    SG_ASSERT_NEAR(y[0], 1.7, 1e-9);
  }
  assert_true(free.first_step_after_s > 1e-2);  // without a cap: the step the error allowed
  SG_ASSERT_TRUE_MSG(capped.first_step_after_s <= 1e-4 * (1 + 1e-9), "first step after the event %.3e s",
                     capped.first_step_after_s);
}

// Dense output: samples every 0.01 s from steps of up to 0.5 s, against cos(w t); the step count
// is the one without sampling (sampling does not shorten the steps) and below half the samples'.
static void dense_output_samples_without_shortening_steps(void**) {
  IntegratorSettings s;
  s.h_max_s = 0.5;
  s.rtol = 1e-7;
  s.atol = Eigen::VectorXd::Constant(2, 1e-9);
  DenseSampler sp;
  sp.dt_s = 0.01;
  double worst = 0;
  const double w = Oscillator{}.w;
  sp.sample = [&](double ts, const Eigen::VectorXd& ys) { worst = std::max(worst, std::fabs(ys[0] - std::cos(w * ts))); };
  IntegratorStats st, st2;
  (void)oscillate(s, 2.0, st, &sp);
  assert_int_equal(sp.delivered, 200);
  assert_true(worst < 1e-4);  // the cubic interpolant's O(h^4) (h ~ 0.1 s here)
  (void)oscillate(s, 2.0, st2);
  assert_int_equal(st.accepted, st2.accepted);
  SG_ASSERT_TRUE_MSG(st.accepted < sp.delivered / 2, "%ld steps for %ld samples", st.accepted, sp.delivered);
}

// The Dormand-Prince interpolant is fourth order (Shampine's extension): inside one step from
// the exact start, its error at mid-step falls ~2^5 = 32 x when the step halves, where the
// cubic Hermite interpolant's would fall 2^4 = 16 x (local errors O(h^5) and O(h^4)).
static void dense_output_is_fourth_order(void**) {
  auto mid_step_error = [](double h) {
    IntegratorSettings s;
    s.h_init_s = s.h_max_s = h;
    s.rtol = 1.0;  // never rejected: every step is h
    s.atol = Eigen::VectorXd::Constant(2, 1.0);
    DenseSampler sp;
    sp.dt_s = 0.5 * h;
    double err = -1.0;
    const double w = Oscillator{}.w;
    sp.sample = [&](double ts, const Eigen::VectorXd& ys) {
      if (err < 0.0) err = std::fabs(ys[0] - std::cos(w * ts));
    };
    IntegratorStats st;
    (void)oscillate(s, h, st, &sp);
    return err;
  };
  const double e1 = mid_step_error(0.1), e2 = mid_step_error(0.05), e3 = mid_step_error(0.025);
  std::printf("mid-step error: %.3e, %.3e, %.3e (ratios %.1f, %.1f)\n", e1, e2, e3, e1 / e2, e2 / e3);
  SG_ASSERT_TRUE_MSG(e1 / e2 > 24.0 && e2 / e3 > 24.0, "ratios %.1f and %.1f: not fifth-order local errors", e1 / e2,
                     e2 / e3);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(adaptive_meets_its_tolerance),
      cmocka_unit_test(rk4_is_fourth_order),
      cmocka_unit_test(stops_exactly_at_the_end_time),
      cmocka_unit_test(events_are_located_inside_the_step),
      cmocka_unit_test(the_step_after_an_event_keeps_the_systems_cap),
      cmocka_unit_test(dense_output_samples_without_shortening_steps),
      cmocka_unit_test(dense_output_is_fourth_order),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

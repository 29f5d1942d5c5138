// Tests for sim/basin: the bisection brackets the recovery threshold, and a firmer grip has the
// larger basin (friction capacity 2 mu fn grows with the grip).
#include "sg_test.hpp"

#include "softgrasp/sim/basin.hpp"

using namespace softgrasp;

namespace {
constexpr double kR = 0.04, kTip = 0.0125, kMu = 0.5;

double penetration_for(double P) {
  const double E_star = 1.0 / ((1 - 0.35 * 0.35) / 2e6 + (1 - 0.49 * 0.49) / 0.9e6);
  const double R = kR * kTip / (kR + kTip);
  return std::cbrt(9.0 * P * P / (16.0 * E_star * E_star * R));
}

nlohmann::json plan(double fn_N) {
  using nlohmann::json;
  json input = {{"object", {{"superquadric", {{"semi_axes_m", {kR, kR, kR}}, {"exponents", {1.0, 1.0}}}},
                            {"material", {{"E_Pa", 2e6}, {"nu", 0.35}}}, {"mass_kg", 0.2}, {"mu", kMu}}},
                {"fingertip", {{"radius_m", kTip}, {"material", {{"E_Pa", 0.9e6}, {"nu", 0.49}}}}},
                {"contacts", {{{"point_m", {kR, 0, 0}}, {"push_dir", {-1, 0, 0}}}, {{"point_m", {-kR, 0, 0}}, {"push_dir", {1, 0, 0}}}}},
                {"loads", {{{"wrench", {0, 0, -1.96, 0, 0, 0}}}}}};
  json contacts = json::array();
  for (int s : {1, -1})
    contacts.push_back({{"point_m", {s * kR, 0, 0}}, {"push_dir", {-s, 0, 0}}, {"mu", kMu},
                        {"penetration_setpoint_m", penetration_for(fn_N)}, {"planned_normal_force_N", fn_N}});
  return {{"format", "softgrasp-plan/1"}, {"contacts", contacts}, {"input", input}};
}

BasinOptions coarse() {
  BasinOptions o;
  o.directions = {Eigen::Vector3d(0, 0, 1)};
  o.settle_s = 0.2;
  o.bisections = 4;
  return o;
}
}  // namespace

static void bisection_brackets_the_threshold(void**) {
  const HoldRig rig = make_hold_rig(plan(3.0), HoldOptions{});
  const BasinOptions o = coarse();
  const BasinReport r = run_basin(rig, o);
  assert_int_equal(r.directions.size(), 1);
  const BasinDirection& b = r.directions[0];
  assert_true(b.impulse_N_s > 0.0);
  assert_true(std::isfinite(b.failed_N_s));
  assert_true(b.failed_N_s > b.impulse_N_s);
  assert_true(b.failed_N_s - b.impulse_N_s <= b.failed_N_s / 8.0);  // 4 halvings of a doubling bracket
  assert_true(basin_trial(rig, b.direction, b.impulse_N_s, o));
  assert_false(basin_trial(rig, b.direction, b.failed_N_s, o));
  SG_ASSERT_NEAR(r.worst_N_s, b.impulse_N_s, 0);
}

static void firmer_grip_larger_basin(void**) {
  const BasinOptions o = coarse();
  const double soft = run_basin(make_hold_rig(plan(2.0), HoldOptions{}), o).worst_N_s;
  const double firm = run_basin(make_hold_rig(plan(6.0), HoldOptions{}), o).worst_N_s;
  assert_true(firm > 1.5 * soft);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(bisection_brackets_the_threshold),
      cmocka_unit_test(firmer_grip_larger_basin),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

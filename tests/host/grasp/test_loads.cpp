// Tests for grasp/loads: the load families' wrenches.
#include "sg_test.hpp"

#include <cmath>

#include "softgrasp/grasp/loads.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;

static void gravity_loads_have_the_weight_and_its_moment(void** /*state*/) {
  const Eigen::Vector3d c(0.01, -0.02, 0.005);
  const auto loads = gravity_loads(0.23, 9.81, 20, c);
  assert_int_equal(static_cast<int>(loads.size()), 20);
  for (const auto& l : loads) {
    SG_ASSERT_NEAR(l.w_B.head<3>().norm(), 0.23 * 9.81, 1e-12);
    SG_ASSERT_NEAR((l.w_B.tail<3>() - c.cross(Eigen::Vector3d(l.w_B.head<3>()))).norm(), 0.0, 1e-15);
  }
}

static void wrench_of_force_is_moment_about_origin(void** /*state*/) {
  // F = 2 N along y at x = 0.1 m: torque 0.2 N m about +z.
  const Vector6d w = wrench_of_force(Eigen::Vector3d(0, 2, 0), Eigen::Vector3d(0.1, 0, 0));
  SG_ASSERT_NEAR(w[1], 2.0, 0);
  SG_ASSERT_NEAR(w[5], 0.2, 1e-15);
  SG_ASSERT_NEAR(w[3], 0.0, 0);
}

static void acceleration_loads_shift_the_weight(void** /*state*/) {
  AccelerationFamily f;
  f.mass_kg = 0.5;
  f.linear_m_s2 = 2.0;
  f.n_directions = 12;
  const auto loads = acceleration_loads(f);
  assert_int_equal(static_cast<int>(loads.size()), 12);
  // Each load is the weight m g (down) minus m a for |a| = 2: distance from the weight is m*2.
  const Eigen::Vector3d weight(0, 0, -0.5 * kStandardGravity_m_s2);
  for (const auto& l : loads) SG_ASSERT_NEAR((Eigen::Vector3d(l.w_B.head<3>()) - weight).norm(), 1.0, 1e-12);
  // Angular part: couples -I alpha; with both bounds the family is the product of the samples.
  f.angular_rad_s2 = 10.0;
  f.inertia_kg_m2 = Eigen::Vector3d(1e-3, 2e-3, 3e-3).asDiagonal();
  f.with_gravity = false;
  const auto both = acceleration_loads(f);
  assert_int_equal(static_cast<int>(both.size()), 144);
  for (const auto& l : both) {
    SG_ASSERT_NEAR(l.w_B.head<3>().norm(), 1.0, 1e-12);
    const double t = l.w_B.tail<3>().norm();
    SG_ASSERT_TRUE_MSG(t >= 1e-2 - 1e-12 && t <= 3e-2 + 1e-12, "couple %g outside [I_min, I_max] * alpha", t);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(gravity_loads_have_the_weight_and_its_moment),
      cmocka_unit_test(wrench_of_force_is_moment_about_origin),
      cmocka_unit_test(acceleration_loads_shift_the_weight),
  };
  return cmocka_run_group_tests_name("grasp/loads", tests, nullptr, nullptr);
}

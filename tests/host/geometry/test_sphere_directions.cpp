// Tests for geometry/sphere_directions: unit, near-uniform, and the documented small cases.
#include "sg_test.hpp"

#include <cmath>

#include "softgrasp/geometry/sphere_directions.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;

static void directions_are_unit_and_near_uniform(void** /*state*/) {
  for (int n : {3, 10, 64, 500}) {
    const auto d = sphere_directions(n);
    assert_int_equal(static_cast<int>(d.size()), n);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double min_angle = kPi;
    for (size_t i = 0; i < d.size(); ++i) {
      SG_ASSERT_NEAR(d[i].norm(), 1.0, 1e-12);
      sum += d[i];
      for (size_t j = 0; j < i; ++j) min_angle = std::fmin(min_angle, std::acos(std::fmin(1.0, d[i].dot(d[j]))));
    }
    // A uniform set has a centroid near zero and no two points much closer than the mean
    // spacing sqrt(4 pi / n) (the Fibonacci lattice keeps > 0.5 of it for n >= 10).
    SG_ASSERT_TRUE_MSG(sum.norm() / n < 0.2, "n = %d: centroid %g", n, sum.norm() / n);
    if (n >= 10) SG_ASSERT_TRUE_MSG(min_angle > 0.5 * std::sqrt(4 * kPi / n), "n = %d: min angle %g", n, min_angle);
  }
  const auto one = sphere_directions(1);
  SG_ASSERT_NEAR(one[0].z(), -1.0, 0);
  const auto two = sphere_directions(2);
  SG_ASSERT_NEAR(two[0].z() + two[1].z(), 0.0, 0);
  assert_true(sphere_directions(0).empty());
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(directions_are_unit_and_near_uniform),
  };
  return cmocka_run_group_tests_name("sphere_directions", tests, nullptr, nullptr);
}

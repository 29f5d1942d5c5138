// Tests for mesh/superquadric_fit: from noisy samples of a known superquadric in an arbitrary
// pose, the fit recovers a, b, c, e1, e2, the position and the e1 axis; the residual it reports
// is the noise level; and bad clouds are refused.
#include "sg_test.hpp"

#include <Eigen/Geometry>

#include "softgrasp/mesh/superquadric_fit.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;

// n surface points of sq, uniform in (eta, omega) weighted towards area by rejection, posed by
// (R, t), with Gaussian noise sigma [m] along the normal.
static std::vector<Eigen::Vector3d> samples(const Superquadric& sq, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, int n,
                                            double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::normal_distribution<double> N(0, sigma);
  std::vector<Eigen::Vector3d> out;
  while (static_cast<int>(out.size()) < n) {
    const Eigen::Vector3d d = Eigen::Vector3d(U(rng), U(rng), U(rng));
    if (d.norm() > 1 || d.norm() < 1e-3) continue;
    const SurfacePoint sp = surface_point_at(sq, d.normalized());
    out.push_back(R * (sp.p_B_m + N(rng) * sp.n_B) + t);
  }
  return out;
}

static void recovers_known_parameters_from_noisy_samples(void** /*state*/) {
  struct Case { Eigen::Vector3d axes; double e1, e2; };
  const Case cases[] = {{{0.045, 0.035, 0.055}, 0.7, 0.9},   // a rounded-box pepper
                        {{0.040, 0.038, 0.034}, 1.0, 1.0},   // an apple-like ellipsoid
                        {{0.030, 0.050, 0.040}, 1.3, 0.6}};
  unsigned seed = 11;
  for (const Case& c : cases) {
    const Superquadric truth = make_superquadric(c.axes, c.e1, c.e2);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()).toRotationMatrix();
    const Eigen::Vector3d t(0.12, -0.05, 0.30);
    const double sigma = 0.2e-3;
    const ShapeFit f = fit_superquadric(samples(truth, R, t, 3000, sigma, seed++));
    // The e1 (z) axis is the fit's third column up to sign; a and b may swap (with e2 the same).
    const Eigen::Vector3d z_fit = f.R_scan_object.col(2);
    SG_ASSERT_TRUE_MSG(std::fabs(z_fit.dot(R.col(2))) > 0.999, "z axis off by %g rad", std::acos(std::min(1.0, std::fabs(z_fit.dot(R.col(2))))));
    const double a = f.shape.semi_axes_m.x(), b = f.shape.semi_axes_m.y();
    const bool swapped = std::fabs(f.R_scan_object.col(0).dot(R.col(0))) < 0.5;
    SG_ASSERT_REL(swapped ? b : a, c.axes.x(), 0.01);
    SG_ASSERT_REL(swapped ? a : b, c.axes.y(), 0.01);
    SG_ASSERT_REL(f.shape.semi_axes_m.z(), c.axes.z(), 0.01);
    SG_ASSERT_NEAR(f.shape.e1, c.e1, 0.05);
    SG_ASSERT_NEAR(f.shape.e2, c.e2, 0.05);
    SG_ASSERT_NEAR((f.t_scan_m - t).norm(), 0, 0.5e-3);
    // The residual of a good fit is the noise: rms ~ sigma.
    SG_ASSERT_REL(f.rms_residual_m, sigma, 0.15);
    assert_int_equal(f.points, 3000);
  }
}

static void a_partial_scan_still_fits(void** /*state*/) {
  // Only the upper 70 % of an ellipsoid (what a camera above a conveyor sees).
  const Superquadric truth = make_superquadric({0.04, 0.04, 0.045}, 1.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : samples(truth, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), 4000, 0.1e-3, 3))
    if (p.z() > -0.018) pts.push_back(p);
  const ShapeFit f = fit_superquadric(pts);
  SG_ASSERT_TRUE_MSG(f.rms_residual_m < 0.2e-3, "rms %g", f.rms_residual_m);
  SG_ASSERT_REL(f.shape.semi_axes_m.maxCoeff(), 0.045, 0.05);
}

static void bad_clouds_are_refused(void** /*state*/) {
  bool threw = false;
  try {
    fit_superquadric(std::vector<Eigen::Vector3d>(5, Eigen::Vector3d::Zero()));
  } catch (const std::invalid_argument& e) {
    threw = std::string(e.what()).find("at least 11") != std::string::npos;
  }
  assert_true(threw);
  threw = false;
  std::vector<Eigen::Vector3d> nan(20, Eigen::Vector3d(0.01, 0.02, 0.03));
  nan[4].x() = std::nan("");
  try {
    fit_superquadric(nan);
  } catch (const std::invalid_argument& e) {
    threw = std::string(e.what()).find("non-finite") != std::string::npos;
  }
  assert_true(threw);
  SG_ASSERT_NEAR(radial_distance_m(make_superquadric({0.04, 0.04, 0.04}, 1, 1), Eigen::Vector3d(0.05, 0, 0)), 0.01, 1e-15);
  (void)kPi;
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(recovers_known_parameters_from_noisy_samples),
      cmocka_unit_test(a_partial_scan_still_fits),
      cmocka_unit_test(bad_clouds_are_refused),
  };
  return cmocka_run_group_tests_name("mesh/superquadric_fit", tests, nullptr, nullptr);
}

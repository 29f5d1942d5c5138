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

// Issue 18: the fitted frame's sense was the eigen solver's (the pepper scan came out stem down).
// A superquadric posed so that its z points at (1, 2, -1)/sqrt(6) rotated: without --up the fitted
// z has its largest component positive, with up = the true axis it is the true axis, with up
// reversed it is reversed; the frame stays right-handed and the residual is the same (half-turns
// about the frame's axes map a superquadric onto itself).
static void the_frame_points_up(void** /*state*/) {
  const Superquadric truth = make_superquadric({0.045, 0.035, 0.055}, 0.7, 0.9);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, 0.3, 0.2).normalized()).toRotationMatrix();
  const std::vector<Eigen::Vector3d> pts = samples(truth, R, Eigen::Vector3d(0.01, 0.02, 0.2), 2000, 0.1e-3, 5);
  const ShapeFit plain = fit_superquadric(pts);
  Eigen::Index i = 0;
  plain.R_scan_object.col(2).cwiseAbs().maxCoeff(&i);
  SG_ASSERT_TRUE_MSG(plain.R_scan_object(i, 2) > 0, "z (%g %g %g)", plain.R_scan_object(0, 2), plain.R_scan_object(1, 2),
                     plain.R_scan_object(2, 2));
  plain.R_scan_object.col(0).cwiseAbs().maxCoeff(&i);
  assert_true(plain.R_scan_object(i, 0) > 0);
  for (const double sense : {1.0, -1.0}) {
    ShapeFitOptions o;
    o.up_scan = sense * R.col(2);
    const ShapeFit f = fit_superquadric(pts, o);
    SG_ASSERT_TRUE_MSG(f.R_scan_object.col(2).dot(R.col(2)) * sense > 0.999, "sense %g: z . true z = %g", sense,
                       f.R_scan_object.col(2).dot(R.col(2)));
    SG_ASSERT_NEAR(f.R_scan_object.determinant(), 1.0, 1e-9);
    SG_ASSERT_NEAR(f.up_angle_deg, 0.0, 2.6);  // acos(0.999)
    SG_ASSERT_REL(f.rms_residual_m, plain.rms_residual_m, 1e-6);
  }
}

static void orienting_keeps_the_shape(void** /*state*/) {
  // A frame with z = -ez and x = -ex (a half-turn about y of the identity, then of z): turned back
  // to the identity; every point's inside-outside value is the same in both frames.
  const Superquadric sq = make_superquadric({0.03, 0.04, 0.05}, 0.8, 1.2);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // half a turn about x: z down, y flipped
  const Eigen::Matrix3d R0 = R;
  orient_superquadric_frame(R, Eigen::Vector3d::Zero());
  SG_ASSERT_NEAR((R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-15);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.01, 0.02, 0.03), Eigen::Vector3d(-0.02, 0.01, -0.04)})
    SG_ASSERT_REL(inside_outside(sq, R.transpose() * p), inside_outside(sq, R0.transpose() * p), 1e-12);
  // up decides against the largest component.
  R << 0, 0, 1, 0, 1, 0, -1, 0, 0;  // z = +ex
  orient_superquadric_frame(R, Eigen::Vector3d(-1, 0, 0.1));
  assert_true(R(0, 2) < 0);
  SG_ASSERT_NEAR(R.determinant(), 1.0, 1e-12);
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
      cmocka_unit_test(the_frame_points_up),
      cmocka_unit_test(orienting_keeps_the_shape),
      cmocka_unit_test(a_partial_scan_still_fits),
      cmocka_unit_test(bad_clouds_are_refused),
  };
  return cmocka_run_group_tests_name("mesh/superquadric_fit", tests, nullptr, nullptr);
}

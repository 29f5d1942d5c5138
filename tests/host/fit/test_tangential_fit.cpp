// Tests for fit/tangential_fit: a preload-then-slide curve from Cattaneo-Mindlin's closed form
// with known G* and mu must give them back within the intervals; the slip row is where the
// force stops rising; the consistency check with the normal fit holds for the right nu and
// fails for a wrong E*.
#include "sg_test.hpp"
#include "fit_synth.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/fit/tangential_fit.hpp"

using namespace softgrasp;

static const double kE = 3.0e6, kNu = 0.35, kR = 0.04;
static const double kEs = kE / (1 - kNu * kNu);
static const double kGs = kE / (2 * (1 + kNu)) / (2 - kNu);   // G* = G / (2 - nu), rigid plate

struct Slide {
  Eigen::VectorXd P, x, Q, dn;
  double a = 0, xmax = 0;
};

// Preload P, Cattaneo-Mindlin to full slip at x_max, then a static->kinetic drop to mu_k.
static Slide make_slide(double P, double mu, double mu_k, int n, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  Slide s;
  const double dn = std::pow(3 * P / (4 * kEs * std::sqrt(kR)), 2.0 / 3.0);   // Hertz, circular
  s.a = std::sqrt(kR * dn);
  s.xmax = 3 * mu * P / (16 * kGs * s.a);
  s.P.resize(n); s.x.resize(n); s.Q.resize(n); s.dn.resize(n);
  for (int i = 0; i < n; ++i) {
    const double x = 2.0 * s.xmax * i / (n - 1);
    const double Q = x < s.xmax ? mu * P * (1 - std::pow(1 - x / s.xmax, 1.5))
                                : mu_k * P + (mu - mu_k) * P * std::exp(-(x - s.xmax) / (0.1 * s.xmax));
    s.P[i] = P + noise(rng);
    s.x[i] = x;
    s.Q[i] = Q + noise(rng);
    s.dn[i] = dn;
  }
  return s;
}

static IndentationGeometry plate() {
  IndentationGeometry g;
  g.object_radius1_m = g.object_radius2_m = kR;
  return g;
}

static void recovers_shear_modulus_and_friction(void** /*state*/) {
  const Slide s = make_slide(10.0, 0.45, 0.40, 200, 0.02, 1);
  const TangentialFit f = fit_tangential(s.P, s.x, s.Q, s.dn, plate());
  assert_true(f.contact_radius_known);
  SG_ASSERT_REL(f.contact_radius_m, s.a, 1e-9);
  SG_ASSERT_TRUE_MSG(f.G_star_Pa.contains(kGs), "G* %g not in [%g, %g]", kGs, f.G_star_Pa.ci_low, f.G_star_Pa.ci_high);
  SG_ASSERT_TRUE_MSG(f.mu.contains(0.45), "mu not in [%g, %g]", f.mu.ci_low, f.mu.ci_high);
  SG_ASSERT_REL(f.G_star_Pa.value, kGs, 0.05);
  SG_ASSERT_REL(f.G_Pa.value, kE / (2 * (1 + kNu)), 0.05);   // G = (2 - nu) G*
  assert_true(f.G_Pa.contains(kE / (2 * (1 + kNu))));
  SG_ASSERT_REL(f.kt_N_per_m.value, 8 * kGs * s.a, 0.05);    // Mindlin k_t = 8 G* a
  // Slip onset: where the force stops rising, near x_max (within a smoothing window, n/50 rows).
  const double x_slip = s.x[static_cast<Eigen::Index>(f.slip_row)];
  SG_ASSERT_TRUE_MSG(std::fabs(x_slip - s.xmax) < 0.15 * s.xmax, "slip at %g, x_max %g", x_slip, s.xmax);
  SG_ASSERT_NEAR(f.mu_slip, 0.45, 0.01);
  assert_true(f.mu_kinetic.has_value());
  SG_ASSERT_NEAR(*f.mu_kinetic, 0.40, 0.01);
  assert_true(f.warnings.empty());
}

static void noise_free_is_exact(void** /*state*/) {
  const Slide s = make_slide(8.0, 0.5, 0.5, 150, 0.0, 1);
  const TangentialFit f = fit_tangential(s.P, s.x, s.Q, s.dn, plate());
  SG_ASSERT_REL(f.G_star_Pa.value, kGs, 1e-6);
  SG_ASSERT_REL(f.mu.value, 0.5, 1e-8);
  assert_false(f.mu_kinetic.has_value() && std::fabs(*f.mu_kinetic - 0.5) > 1e-9);
}

static void consistency_with_the_normal_fit(void** /*state*/) {
  const Slide s = make_slide(10.0, 0.45, 0.40, 200, 0.02, 2);
  // a from E* (no normal_displacement_m column): the same contact radius.
  TangentialFitOptions o;
  o.nu = kNu;
  o.E_star_Pa = kEs;
  const TangentialFit f = fit_tangential(s.P, s.x, s.Q, Eigen::VectorXd(), plate(), o);
  SG_ASSERT_REL(f.contact_radius_m, s.a, 1e-3);
  assert_true(f.G_star_ratio.has_value());
  assert_true(f.G_star_ratio->contains(1.0));
  assert_true(f.implied_nu.has_value());
  SG_ASSERT_TRUE_MSG(f.implied_nu->contains(kNu), "nu %g [%g, %g]", f.implied_nu->value, f.implied_nu->ci_low,
                     f.implied_nu->ci_high);
  // E*/G* = 2 (2 - nu) / (1 - nu) is the identity behind implied_nu: check it on the truth.
  SG_ASSERT_REL(kEs / kGs, 2 * (2 - kNu) / (1 - kNu), 1e-12);
  // A wrong E* (twice the truth): inconsistent.
  o.E_star_Pa = 2 * kEs;
  const TangentialFit w = fit_tangential(s.P, s.x, s.Q, s.dn, plate(), o);
  assert_false(w.G_star_ratio->contains(1.0));
  bool warned = false;
  for (const auto& m : w.warnings) warned = warned || m.find("inconsistent") != std::string::npos;
  assert_true(warned);
}

static void stiffness_only_without_contact_radius(void** /*state*/) {
  const Slide s = make_slide(10.0, 0.45, 0.40, 200, 0.0, 1);
  const TangentialFit f = fit_tangential(s.P, s.x, s.Q, Eigen::VectorXd(), plate());
  assert_false(f.contact_radius_known);
  SG_ASSERT_REL(f.kt_N_per_m.value, 8 * kGs * s.a, 1e-5);
  SG_ASSERT_REL(f.mu.value, 0.45, 1e-6);
}

static void no_slip_and_bad_data(void** /*state*/) {
  // Stopped before slip: the force still rises at the end.
  const Slide s = make_slide(10.0, 0.45, 0.40, 200, 0.0, 1);
  const Eigen::Index m = 80;  // x < 0.8 x_max
  const TangentialFit f = fit_tangential(s.P.head(m), s.x.head(m), s.Q.head(m), s.dn.head(m), plate());
  bool warned = false;
  for (const auto& w : f.warnings) warned = warned || w.find("not reached") != std::string::npos;
  assert_true(warned);
  Eigen::VectorXd P = s.P;
  P[17] = -1;
  try {
    fit_tangential(P, s.x, s.Q, s.dn, plate());
    fail_msg("negative preload accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "column 'normal_force_N'");
    assert_true(std::string(e.what()).find("data row 18") != std::string::npos);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(recovers_shear_modulus_and_friction),
      cmocka_unit_test(noise_free_is_exact),
      cmocka_unit_test(consistency_with_the_normal_fit),
      cmocka_unit_test(stiffness_only_without_contact_radius),
      cmocka_unit_test(no_slip_and_bad_data),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

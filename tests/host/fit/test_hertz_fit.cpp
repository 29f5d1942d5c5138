// Tests for fit/hertz_fit: synthetic force-displacement curves from known constants, with noise
// and an onset that is not at zero, must be recovered within the fit's own intervals (and the
// intervals must cover the truth at their nominal rate); a yield knee and a non-3/2 exponent are
// flagged; bad data are InputErrors naming the column.
#include "sg_test.hpp"
#include "fit_synth.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/contact/hertz.hpp"
#include "softgrasp/fit/hertz_fit.hpp"

using namespace softgrasp;

// Apple: E = 3 MPa, nu = 0.35 (published 0.8-3.05 MPa: Selcuk J. Agric. Food Sci. 2(3), 1992),
// R = 40 mm, rigid plate.
static const double kE = 3.0e6, kNu = 0.35, kR = 0.04, kEs = kE / (1 - kNu * kNu), kD0 = 0.8e-3;

static IndentationGeometry plate_on_sphere(double R) {
  IndentationGeometry g;
  g.object_radius1_m = g.object_radius2_m = R;
  return g;
}

static bool has_warning(const NormalFit& f, const char* words) {
  for (const auto& w : f.warnings)
    if (w.find(words) != std::string::npos) return true;
  return false;
}

static void noise_free_curve_is_recovered_exactly(void** /*state*/) {
  const auto c = fit_synth::hertz_curve(kEs, kR, kD0, 1.7e-3, 120, 0.0, 1);
  const NormalFit f = fit_normal(c.x, c.y, plate_on_sphere(kR));
  SG_ASSERT_REL(f.kappa, 4.0 / 3.0 * std::sqrt(kR), 1e-9);
  SG_ASSERT_REL(f.E_star_Pa.value, kEs, 1e-7);
  SG_ASSERT_NEAR(f.onset_m.value, kD0, 1e-10);
  SG_ASSERT_REL(f.E_Pa.value, kE, 1e-7);                       // E = E* (1 - nu^2)
  SG_ASSERT_REL(f.G_Pa.value, kE / (2 * (1 + kNu)), 1e-7);     // G = E / (2 (1 + nu))
  SG_ASSERT_NEAR(f.exponent.value, 1.5, 1e-6);
  assert_false(f.knee.has_value());
  assert_true(f.warnings.empty());
}

static void noisy_curve_within_own_interval(void** /*state*/) {
  const auto c = fit_synth::hertz_curve(kEs, kR, kD0, 1.7e-3, 200, 0.05, 42);
  const NormalFit f = fit_normal(c.x, c.y, plate_on_sphere(kR));
  SG_ASSERT_TRUE_MSG(f.E_star_Pa.contains(kEs), "E* %g not in [%g, %g]", kEs, f.E_star_Pa.ci_low, f.E_star_Pa.ci_high);
  SG_ASSERT_TRUE_MSG(f.onset_m.contains(kD0), "d0 %g not in [%g, %g]", kD0, f.onset_m.ci_low, f.onset_m.ci_high);
  assert_true(f.E_Pa.contains(kE));
  assert_true(f.exponent.contains(1.5));
  SG_ASSERT_REL(f.E_star_Pa.value, kEs, 0.02);        // and tight: 0.05 N on a 25 N curve
  SG_ASSERT_NEAR(f.stats.rmse, 0.05, 0.01);           // the residuals are the noise
  assert_true(f.stats.r2 > 0.999);
  assert_true(f.warnings.empty());
}

static void intervals_have_nominal_coverage(void** /*state*/) {
  // 60 noisy curves: the 95 % interval of E* must contain the truth in >= 51 of them (the
  // binomial count has mean 57, sd 1.7; a too-narrow interval, e.g. without the onset's
  // correlation, falls below).
  // And the reported standard error must match the spread of E* over the repetitions (a
  // second, independent estimate): an interval made wide by a wrong s or t would pass the count.
  int hits_E = 0, hits_d0 = 0;
  double sum = 0, sum2 = 0, se_mean = 0;
  for (unsigned seed = 0; seed < 60; ++seed) {
    const auto c = fit_synth::hertz_curve(kEs, kR, kD0, 1.7e-3, 80, 0.2, 1000 + seed);
    const NormalFit f = fit_normal(c.x, c.y, plate_on_sphere(kR));
    hits_E += f.E_star_Pa.contains(kEs);
    hits_d0 += f.onset_m.contains(kD0);
    sum += f.E_star_Pa.value;
    sum2 += f.E_star_Pa.value * f.E_star_Pa.value;
    se_mean += f.E_star_Pa.std_error / 60;
  }
  SG_ASSERT_TRUE_MSG(hits_E >= 51, "E* coverage %d / 60", hits_E);
  SG_ASSERT_TRUE_MSG(hits_d0 >= 51, "d0 coverage %d / 60", hits_d0);
  const double sd = std::sqrt((sum2 - sum * sum / 60) / 59);
  SG_ASSERT_TRUE_MSG(se_mean / sd > 0.75 && se_mean / sd < 1.33, "reported se %g, spread %g", se_mean, sd);
}

static void hemisphere_and_elliptical_geometry(void** /*state*/) {
  // Hemisphere R_i = 5 mm on the apple: 1/R = 1/0.005 + 1/0.04.
  IndentationGeometry g = plate_on_sphere(kR);
  g.indenter_radius_m = 0.005;
  const double Re = 1 / (1 / 0.005 + 1 / kR);
  const auto c = fit_synth::hertz_curve(kEs, Re, 0.3e-3, 2.0e-3, 150, 0.02, 3);
  const NormalFit f = fit_normal(c.x, c.y, g);
  SG_ASSERT_REL(f.kappa, 4.0 / 3.0 * std::sqrt(Re), 1e-9);
  assert_true(f.E_star_Pa.contains(kEs));

  // Plate on a fruit with radii 40 and 60 mm: the exact elliptical contact. The data are made with
  // the core's elliptical Hertz (tested against Boussinesq in test_hertz), so this checks that the
  // fit inverts it; the Greenwood equivalent radius sqrt(R1 R2) is within 1 % (mild ellipticity).
  IndentationGeometry ge;
  ge.object_radius1_m = 0.04;
  ge.object_radius2_m = 0.06;
  const HertzModel hm = make_hertz(hertz_gap(1 / 0.04, 1 / 0.06, 0, 0, 0), kEs);
  Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(100, 0, 1.5e-3), F(100);
  for (int i = 0; i < 100; ++i) F[i] = hertz_at_penetration(hm, d[i] - 0.5e-3).P_N;
  const NormalFit fe = fit_normal(d, F, ge);
  SG_ASSERT_REL(fe.E_star_Pa.value, kEs, 1e-6);
  SG_ASSERT_REL(fe.kappa, 4.0 / 3.0 * std::sqrt(std::sqrt(0.04 * 0.06)), 0.01);
}

static void compliant_indenter_is_removed(void** /*state*/) {
  // A silicone hemisphere (E_i = 0.9 MPa, nu_i = 0.49) on the apple: 1/E* = (1-nu^2)/E + (1-nu_i^2)/E_i.
  IndentationGeometry g = plate_on_sphere(kR);
  g.indenter_radius_m = 0.0125;
  g.indenter = make_elastic(0.9e6, 0.49);
  const double Es = 1 / ((1 - kNu * kNu) / kE + (1 - 0.49 * 0.49) / 0.9e6);
  const double Re = 1 / (1 / 0.0125 + 1 / kR);
  const auto c = fit_synth::hertz_curve(Es, Re, 0.2e-3, 3.0e-3, 150, 0.0, 1);
  const NormalFit f = fit_normal(c.x, c.y, g);
  SG_ASSERT_REL(f.E_star_Pa.value, Es, 1e-7);
  SG_ASSERT_REL(f.E_Pa.value, kE, 1e-6);
}

static void yield_knee_is_flagged_and_trimmed(void** /*state*/) {
  // Hertz to 0.6 mm into contact, then a tangent 10 % of Hertz's (flesh failure).
  const double dy = 0.6e-3, Fy = fit_synth::hertz_N(kEs, kR, dy), ky = 0.1 * 1.5 * Fy / dy;
  const int n = 200;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.05);
  Eigen::VectorXd d(n), F(n);
  for (int i = 0; i < n; ++i) {
    d[i] = 1.8e-3 * i / (n - 1);
    const double x = d[i] - kD0;
    F[i] = (x <= dy ? fit_synth::hertz_N(kEs, kR, x) : Fy + ky * (x - dy)) + noise(rng);
  }
  const NormalFit f = fit_normal(d, F, plate_on_sphere(kR));
  assert_true(f.knee.has_value());
  // The flagged window starts at most one window (n_contact / 10 ~ 11 rows ~ 0.1 mm) before the knee.
  SG_ASSERT_TRUE_MSG(f.knee->displacement_m <= kD0 + dy + 1e-12 && f.knee->displacement_m >= kD0 + dy - 0.12e-3,
                     "knee at %g, yield at %g", f.knee->displacement_m, kD0 + dy);
  assert_true(has_warning(f, "yield knee"));
  assert_true(f.E_star_Pa.contains(kEs));                // the fit used the Hertz part only
  assert_true(f.exponent.contains(1.5));
  // Without trimming the same data give a biased modulus and a non-3/2 exponent.
  NormalFitOptions o;
  o.trim_at_knee = false;
  const NormalFit all = fit_normal(d, F, plate_on_sphere(kR), o);
  assert_true(all.knee.has_value());
  assert_false(all.E_star_Pa.contains(kEs));
  assert_true(has_warning(all, "not Hertzian"));
  // The rule alone: no knee on a clean Hertz curve.
  const auto c = fit_synth::hertz_curve(kEs, kR, kD0, 1.8e-3, 200, 0.05, 6);
  assert_false(find_yield_knee(c.x, c.y, std::vector<char>(200, 1), kD0, 1.0, 0.95).has_value());
}

static void linear_spring_is_not_hertzian(void** /*state*/) {
  // F = k (d - d0): a flat punch or a spring, exponent 1.
  const int n = 150;
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0, 0.05);
  Eigen::VectorXd d(n), F(n);
  for (int i = 0; i < n; ++i) {
    d[i] = 1.5e-3 * i / (n - 1);
    F[i] = (d[i] > 0.5e-3 ? 2.0e4 * (d[i] - 0.5e-3) : 0.0) + noise(rng);
  }
  const NormalFit f = fit_normal(d, F, plate_on_sphere(kR));
  assert_true(has_warning(f, "not Hertzian"));
  SG_ASSERT_TRUE_MSG(f.exponent.contains(1.0), "n = %g [%g, %g]", f.exponent.value, f.exponent.ci_low, f.exponent.ci_high);
}

static void force_offset_and_unloading_are_reported(void** /*state*/) {
  auto c = fit_synth::hertz_curve(kEs, kR, kD0, 1.7e-3, 200, 0.05, 11);
  c.y.array() += 0.5;  // untared sensor
  const NormalFit f = fit_normal(c.x, c.y, plate_on_sphere(kR));
  assert_true(has_warning(f, "force offset"));
  SG_ASSERT_NEAR(f.force_offset_N, 0.5, 0.05);
  // An unloading branch after the peak is not fitted.
  Eigen::VectorXd d(250), F(250);
  const auto l = fit_synth::hertz_curve(kEs, kR, kD0, 1.7e-3, 200, 0.0, 1);
  d.head(200) = l.x;
  F.head(200) = l.y;
  for (int i = 0; i < 50; ++i) { d[200 + i] = 1.7e-3 - 1e-5 * (i + 1); F[200 + i] = 0.5 * F[199]; }
  const NormalFit u = fit_normal(d, F, plate_on_sphere(kR));
  assert_int_equal(static_cast<int>(u.rows_unloading), 50);
  SG_ASSERT_REL(u.E_star_Pa.value, kEs, 1e-7);
}

static void bad_data_name_the_column(void** /*state*/) {
  const auto c = fit_synth::hertz_curve(kEs, kR, kD0, 1.7e-3, 50, 0.0, 1);
  try {
    fit_normal(c.x, (-c.y).eval(), plate_on_sphere(kR));
    fail_msg("negative forces accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "column 'force_N'");
  }
  try {
    fit_normal(c.x.head(5), c.y.head(5), plate_on_sphere(kR));
    fail_msg("5 rows accepted");
  } catch (const InputError& e) {
    assert_true(std::string(e.what()).find("at least 8") != std::string::npos);
  }
  // A flat plate on a flat sample.
  try {
    fit_normal(c.x, c.y, IndentationGeometry{});
    fail_msg("two flat bodies accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "--object-radius-m");
  }
  // All rows before the onset but one: too few in contact.
  const auto late = fit_synth::hertz_curve(kEs, kR, 1.68e-3, 1.7e-3, 50, 0.0, 1);
  try {
    fit_normal(late.x, late.y, plate_on_sphere(kR));
    fail_msg("a curve with 1 row in contact accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "column 'force_N'");
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(noise_free_curve_is_recovered_exactly),
      cmocka_unit_test(noisy_curve_within_own_interval),
      cmocka_unit_test(intervals_have_nominal_coverage),
      cmocka_unit_test(hemisphere_and_elliptical_geometry),
      cmocka_unit_test(compliant_indenter_is_removed),
      cmocka_unit_test(yield_knee_is_flagged_and_trimmed),
      cmocka_unit_test(linear_spring_is_not_hertzian),
      cmocka_unit_test(force_offset_and_unloading_are_reported),
      cmocka_unit_test(bad_data_name_the_column),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

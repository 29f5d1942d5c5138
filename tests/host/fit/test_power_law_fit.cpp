// Tests for fit/power_law_fit: the Xydas-Kao law a = c N^gamma recovered within its intervals
// from noisy radii; a Hertzian fingertip gives gamma = 1/3 and its modulus back; a human-finger
// exponent (0.17, an index finger: Xydas & Kao 1999) is recovered and warned about as non-Hertz.
#include "sg_test.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/fit/power_law_fit.hpp"

using namespace softgrasp;

static void data(double c, double gamma, double rel_noise, unsigned seed, Eigen::VectorXd& a, Eigen::VectorXd& N) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, rel_noise);
  a.resize(30);
  N.resize(30);
  for (int i = 0; i < 30; ++i) {
    N[i] = 0.2 * std::pow(50.0, i / 29.0);
    a[i] = c * std::pow(N[i], gamma) * (1 + noise(rng));
  }
}

static void hertzian_fingertip(void** /*state*/) {
  // Dragon Skin 30 hemisphere, R = 12.5 mm, E = 0.9 MPa, nu = 0.49, on a rigid plate:
  // a = (3 N R / (4 E*))^(1/3).
  const double R = 0.0125, E = 0.9e6, nu = 0.49, Es = E / (1 - nu * nu);
  const double c = std::cbrt(3 * R / (4 * Es));
  Eigen::VectorXd a, N;
  data(c, 1.0 / 3.0, 0.02, 1, a, N);
  PowerLawFitOptions o;
  o.fingertip_radius_m = R;
  const PowerLawFit f = fit_power_law(a, N, o);
  assert_true(f.gamma.contains(1.0 / 3.0));
  assert_true(f.c.contains(c));
  SG_ASSERT_NEAR(f.gamma.value, 1.0 / 3.0, 0.02);
  assert_true(f.E_star_Pa->contains(Es));
  assert_true(f.E_Pa->contains(E));
  SG_ASSERT_REL(f.E_Pa->value, E, 0.05);
  assert_true(f.warnings.empty());
  // Noise-free: exact.
  data(c, 1.0 / 3.0, 0.0, 1, a, N);
  const PowerLawFit e = fit_power_law(a, N, o);
  SG_ASSERT_REL(e.E_Pa->value, E, 1e-9);
  SG_ASSERT_NEAR(e.gamma.value, 1.0 / 3.0, 1e-12);
}

static void human_finger_exponent(void** /*state*/) {
  Eigen::VectorXd a, N;
  data(0.004, 0.17, 0.03, 2, a, N);
  PowerLawFitOptions o;
  o.fingertip_radius_m = 0.008;
  const PowerLawFit f = fit_power_law(a, N, o);
  assert_true(f.gamma.contains(0.17));
  assert_true(f.c.contains(0.004));
  assert_false(f.gamma.contains(1.0 / 3.0));
  bool warned = false;
  for (const auto& w : f.warnings) warned = warned || w.find("Hertz 1/3") != std::string::npos;
  assert_true(warned);
  // Coverage over repetitions: gamma's 95 % interval holds the truth in >= 51 of 60.
  int hits = 0;
  for (unsigned s = 0; s < 60; ++s) {
    data(0.004, 0.17, 0.03, 100 + s, a, N);
    hits += fit_power_law(a, N).gamma.contains(0.17);
  }
  SG_ASSERT_TRUE_MSG(hits >= 51, "gamma coverage %d / 60", hits);
}

static void bad_rows_named(void** /*state*/) {
  Eigen::VectorXd a, N;
  data(0.004, 0.17, 0.0, 2, a, N);
  a[4] = 0;
  try {
    fit_power_law(a, N);
    fail_msg("zero radius accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "data row 5, column 'contact_radius_m'");
  }
  a[4] = 0.003;
  N.setConstant(2.0);
  try {
    fit_power_law(a, N);
    fail_msg("constant force accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "column 'normal_force_N'");
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(hertzian_fingertip),
      cmocka_unit_test(human_finger_exponent),
      cmocka_unit_test(bad_rows_named),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

// Tests for contact/hertz: the worked example, circular closed forms, and the elliptical
// solution checked against a direct numerical integration of Boussinesq's solution.
#include "sg_test.hpp"

#include <cmath>
#include <stdexcept>

#include "softgrasp/contact/hertz.hpp"
#include "softgrasp/contact/material.hpp"

using namespace softgrasp;

static constexpr double kPi = 3.14159265358979323846;

// Fixture: the apple against a rigid flat finger (a hand-computed check of Johnson's circular
// Hertz formulas, 1985 section 4.2: E = 2 MPa, nu = 0.35, R = 40 mm, P = 10 N).
static HertzModel apple_on_flat() {
  const double E_star = effective_modulus_Pa(make_elastic(2.0e6, 0.35), rigid_material());
  return make_hertz(hertz_gap(1.0 / 0.040, 1.0 / 0.040, 0.0, 0.0, 0.0), E_star);
}

static void worked_example_to_three_figures(void** /*state*/) {
  const HertzState s = hertz_at_force(apple_on_flat(), 10.0);
  // a = 5.09 mm, p0 = 0.185 MPa, delta = 0.647 mm
  SG_ASSERT_NEAR(s.a_m, 5.09e-3, 0.005e-3);
  SG_ASSERT_NEAR(s.b_m, 5.09e-3, 0.005e-3);
  SG_ASSERT_NEAR(s.p0_Pa, 0.185e6, 0.0005e6);
  SG_ASSERT_NEAR(s.delta_m, 0.647e-3, 0.0005e-3);
}

static void circular_closed_forms(void** /*state*/) {
  // Sphere R1 = 40 mm (E1, nu1) against a hemispherical tip R2 = 12.5 mm (E2, nu2).
  const ElasticMaterial m1 = make_elastic(2.0e6, 0.38), m2 = make_elastic(0.9e6, 0.49);
  const double E_star = 1.0 / ((1 - 0.38 * 0.38) / 2.0e6 + (1 - 0.49 * 0.49) / 0.9e6);
  const double R = 1.0 / (1.0 / 0.040 + 1.0 / 0.0125);
  const HertzModel m = make_hertz(hertz_gap(25.0, 25.0, 80.0, 80.0, 0.3), effective_modulus_Pa(m1, m2));
  assert_true(m.e == 0.0);
  for (double P : {0.1, 1.0, 7.5, 30.0}) {
    const HertzState s = hertz_at_force(m, P);
    SG_ASSERT_REL(s.a_m, std::cbrt(3.0 * P * R / (4.0 * E_star)), 1e-12);
    SG_ASSERT_REL(s.p0_Pa, std::cbrt(6.0 * P * E_star * E_star / (kPi * kPi * kPi * R * R)), 1e-12);
    SG_ASSERT_REL(s.delta_m, s.a_m * s.a_m / R, 1e-12);
    // P = (4/3) E* sqrt(R) delta^(3/2)
    SG_ASSERT_REL(P, 4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(s.delta_m, 1.5), 1e-12);
    SG_ASSERT_REL(s.kn_N_per_m, 2.0 * E_star * s.a_m, 1e-12);
    // Inverse law round trip.
    SG_ASSERT_REL(hertz_at_penetration(m, s.delta_m).P_N, P, 1e-12);
  }
}

static void proposal_A5_law(void** /*state*/) {
  // Proposal A.5: f_n = 8 G sqrt(R) / (3 (1 - nu)) delta^(3/2), one elastic body (Table A.1).
  const double G = 0.6e6, nu = 0.4, R = 0.02, delta = 1e-3;
  const HertzModel m = make_hertz(hertz_gap(1.0 / R, 1.0 / R, 0.0, 0.0, 0.0),
                                  effective_modulus_Pa(make_elastic_from_shear(G, nu), rigid_material()));
  SG_ASSERT_REL(hertz_at_penetration(m, delta).P_N,
                8.0 * G * std::sqrt(R) / (3.0 * (1.0 - nu)) * std::pow(delta, 1.5), 1e-12);
}

static void max_force_for_pressure_circular(void** /*state*/) {
  const HertzModel m = apple_on_flat();
  const double p_max = 0.29e6, R = 0.040, E_star = m.E_star_Pa;
  const double expect = kPi * kPi * kPi * R * R * p_max * p_max * p_max / (6.0 * E_star * E_star);
  const double got = hertz_max_force_for_pressure_N(m, p_max);
  SG_ASSERT_REL(got, expect, 1e-12);
  SG_ASSERT_REL(hertz_at_force(m, got).p0_Pa, p_max, 1e-12);
}

static void gap_of_crossed_equal_cylinders_is_circular(void** /*state*/) {
  // Two cylinders of radius R crossed at 90 degrees touch like a sphere of radius R on a plane.
  const double k = 1.0 / 0.01;
  const HertzGap g = hertz_gap(k, 0.0, k, 0.0, kPi / 2.0);
  SG_ASSERT_REL(g.A_per_m, 0.5 * k, 1e-12);
  SG_ASSERT_REL(g.B_per_m, 0.5 * k, 1e-12);
  // Parallel cylinders: a line contact (A = 0), which Hertz' point-contact model rejects.
  const HertzGap line = hertz_gap(k, 0.0, k, 0.0, 0.0);
  SG_ASSERT_NEAR(line.A_per_m, 0.0, 1e-12);
  bool threw = false;
  try { (void)make_hertz(line, 1e6); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
}

static void gap_with_tip_sphere_adds_curvatures(void** /*state*/) {
  // Ellipsoid point with curvatures 40 and 10 1/m, spherical tip 80 1/m: A = (10+80)/2, B = (40+80)/2.
  const HertzGap g = hertz_gap(40.0, 10.0, 80.0, 80.0, 1.234);
  SG_ASSERT_REL(g.A_per_m, 45.0, 1e-12);
  SG_ASSERT_REL(g.B_per_m, 60.0, 1e-12);
  // The slow-growing (A) axis is body 1's second principal direction.
  SG_ASSERT_NEAR(std::fabs(g.psi_A_rad), kPi / 2.0, 1e-9);
}

// Boussinesq: the combined normal surface displacement under pressure p is
//   u(x0, y0) = 1/(pi E*) * integral p(x, y) / |(x, y) - (x0, y0)| dA   (Johnson eq. 3.36),
// and inside the contact Hertz requires u = delta - A x0^2 - B y0^2. Integrate in polar
// coordinates about (x0, y0) (the 1/r cancels the Jacobian); rho = rho_max (1 - s^2) removes the
// square-root edge behaviour of p so Gauss-Legendre converges fast.
static double boussinesq_displacement(const HertzState& s, double E_star, double x0, double y0) {
  // 20-point Gauss-Legendre on [0, 1] built from the nodes on [-1, 1] by Newton on P_20.
  const int n = 20;
  double nodes[n], weights[n];
  for (int i = 0; i < n; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) { const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k; p0 = p1; p1 = p2; }
      const double dp = n * (x * p1 - p0) / (x * x - 1);
      const double dx = p1 / dp;
      x -= dx;
      if (std::fabs(dx) < 1e-15) break;
    }
    double p0 = 1, p1 = x;
    for (int k = 2; k <= n; ++k) { const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k; p0 = p1; p1 = p2; }
    const double dp = n * (x * p1 - p0) / (x * x - 1);
    nodes[i] = 0.5 * (x + 1.0);
    weights[i] = 1.0 / ((1 - x * x) * dp * dp);  // = w_i/2 on [0, 1]
  }
  const int n_theta = 720;
  double sum = 0;
  for (int j = 0; j < n_theta; ++j) {
    const double th = 2.0 * kPi * (j + 0.5) / n_theta, c = std::cos(th), sn = std::sin(th);
    // Ray (x0 + r c, y0 + r s) meets x^2/a^2 + y^2/b^2 = 1.
    const double qa = c * c / (s.a_m * s.a_m) + sn * sn / (s.b_m * s.b_m);
    const double qb = 2.0 * (x0 * c / (s.a_m * s.a_m) + y0 * sn / (s.b_m * s.b_m));
    const double qc = x0 * x0 / (s.a_m * s.a_m) + y0 * y0 / (s.b_m * s.b_m) - 1.0;
    const double r_max = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
    double inner = 0;
    for (int i = 0; i < n; ++i) {
      const double t = nodes[i], r = r_max * (1.0 - t * t);
      const double x = x0 + r * c, y = y0 + r * sn;
      const double q = 1.0 - x * x / (s.a_m * s.a_m) - y * y / (s.b_m * s.b_m);
      inner += weights[i] * s.p0_Pa * std::sqrt(std::fmax(q, 0.0)) * 2.0 * r_max * t;
    }
    sum += inner;
  }
  return sum * (2.0 * kPi / n_theta) / (kPi * E_star);
}

static void elliptical_solution_satisfies_boussinesq(void** /*state*/) {
  // Fixture: a strongly elliptical contact, B/A = 4 (an elongated fruit against a small tip).
  const double E_star = 1.2e6;
  const HertzModel m = make_hertz(HertzGap{10.0, 40.0, 0.0}, E_star);
  assert_true(m.e > 0.5);
  const HertzState s = hertz_at_force(m, 5.0);
  // Force is the integral of the pressure: P = (2/3) pi a b p0.
  SG_ASSERT_REL(2.0 / 3.0 * kPi * s.a_m * s.b_m * s.p0_Pa, 5.0, 1e-12);
  const double delta = s.delta_m;
  const double probes[][2] = {{0, 0}, {0.5, 0}, {0, 0.5}, {0.3, -0.6}, {-0.7, 0.2}};
  for (const auto& pr : probes) {
    const double x0 = pr[0] * s.a_m, y0 = pr[1] * s.b_m;
    const double expect = delta - m.gap.A_per_m * x0 * x0 - m.gap.B_per_m * y0 * y0;
    SG_ASSERT_REL(boussinesq_displacement(s, E_star, x0, y0), expect, 2e-4);
  }
}

static void elliptical_greenwood_approximation_is_close_when_mild(void** /*state*/) {
  // Greenwood (1985): for mild ellipticity the circular formulas with R_e = (AB)^(-1/2)/2
  // give the force-penetration law to within a few per cent (here B/A = 1.5).
  const double E_star = 1.0e6;
  const HertzModel m = make_hertz(HertzGap{20.0, 30.0, 0.0}, E_star);
  const HertzState s = hertz_at_force(m, 3.0);
  const double delta_circ = std::cbrt(9.0 * 3.0 * 3.0 / (16.0 * m.R_e_m * E_star * E_star));
  SG_ASSERT_REL(s.delta_m, delta_circ, 0.01);
  // Contact axes ratio a/b ~ (B/A)^(2/3) (Johnson 4.2, Greenwood).
  SG_ASSERT_REL(s.a_m / s.b_m, std::pow(1.5, 2.0 / 3.0), 0.02);
}

static void scaling_laws(void** /*state*/) {
  const HertzModel m = make_hertz(HertzGap{10.0, 40.0, 0.0}, 1.2e6);
  const HertzState s1 = hertz_at_force(m, 1.0), s8 = hertz_at_force(m, 8.0);
  SG_ASSERT_REL(s8.delta_m, 4.0 * s1.delta_m, 1e-12);  // delta ~ P^(2/3)
  SG_ASSERT_REL(s8.a_m, 2.0 * s1.a_m, 1e-12);          // a ~ P^(1/3)
  SG_ASSERT_REL(s8.p0_Pa, 2.0 * s1.p0_Pa, 1e-12);      // p0 ~ P^(1/3)
  // Stiffness equals the finite-difference slope of P(delta).
  const double d = s8.delta_m, h = 1e-6 * d;
  const double slope = (hertz_at_penetration(m, d + h).P_N - hertz_at_penetration(m, d - h).P_N) / (2 * h);
  SG_ASSERT_REL(s8.kn_N_per_m, slope, 1e-6);
  const HertzState zero = hertz_at_force(m, 0.0);
  assert_true(zero.delta_m == 0.0 && zero.p0_Pa == 0.0);
}

static void bad_geometry_rejected(void** /*state*/) {
  bool threw = false;
  try { (void)hertz_gap(0, 0, 0, 0, 0); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
  threw = false;
  try { (void)hertz_gap(-1.0, 1.0, 1.0, 1.0, 0); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
  threw = false;
  try { (void)make_hertz(HertzGap{1.0, 1.0, 0.0}, std::numeric_limits<double>::infinity()); } catch (const std::invalid_argument&) { threw = true; }
  assert_true(threw);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(worked_example_to_three_figures),
      cmocka_unit_test(circular_closed_forms),
      cmocka_unit_test(proposal_A5_law),
      cmocka_unit_test(max_force_for_pressure_circular),
      cmocka_unit_test(gap_of_crossed_equal_cylinders_is_circular),
      cmocka_unit_test(gap_with_tip_sphere_adds_curvatures),
      cmocka_unit_test(elliptical_solution_satisfies_boussinesq),
      cmocka_unit_test(elliptical_greenwood_approximation_is_close_when_mild),
      cmocka_unit_test(scaling_laws),
      cmocka_unit_test(bad_geometry_rejected),
  };
  return cmocka_run_group_tests_name("contact/hertz", tests, nullptr, nullptr);
}

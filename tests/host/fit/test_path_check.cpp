// Tests for fit/path_check: the path model reduces to Walton's law on a proportional path and to
// Mindlin's linear law (capped by Coulomb) at constant normal displacement; a path measured from
// the model passes with per-segment residuals at the noise level, a wrong modulus fails, and the
// segments are found from the directions of motion or taken from a `segment` column.
#include "sg_test.hpp"
#include "fit_synth.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/contact/tangential.hpp"
#include "softgrasp/fit/path_check.hpp"

using namespace softgrasp;

static const double kE = 3.0e6, kNu = 0.35, kR = 0.04;
static const double kEs = kE / (1 - kNu * kNu), kGs = kE / (2 * (1 + kNu)) / (2 - kNu);

static IndentationGeometry plate() {
  IndentationGeometry g;
  g.object_radius1_m = g.object_radius2_m = kR;
  return g;
}

static void proportional_path_is_walton(void** /*state*/) {
  // delta_t = c delta_n, c = 0.1 < mu (2 - nu) / (2 (1 - nu)) = 1.27 mu: no slip (proposal A.7).
  const int n = 2001;
  Eigen::VectorXd dn = Eigen::VectorXd::LinSpaced(n, 0, 1e-3), dt = 0.1 * dn, P, Q;
  std::vector<char> sliding;
  predict_path(PathModel{kEs, kGs, 0.5}, indentation_gap(plate()), dn, dt, P, Q, sliding);
  SG_ASSERT_REL(P[n - 1], fit_synth::hertz_N(kEs, kR, 1e-3), 1e-9);
  // Walton: Q = (16/3) G* sqrt(R dn) dt (the rectangle rule of the increments converges as 1/n).
  SG_ASSERT_REL(Q[n - 1], walton_force_N(kGs, kR, 1e-3, 1e-4), 2e-3);
  SG_ASSERT_REL(Q[n - 1], 16.0 / 3.0 * kGs * std::sqrt(kR * 1e-3) * 1e-4, 2e-3);
  assert_false(sliding[n - 1]);
}

static void constant_normal_then_coulomb(void** /*state*/) {
  // Press to 0.5 mm, then slide: Q = k_t x with k_t = 8 G* sqrt(R dn), until mu P.
  Eigen::VectorXd dn(300), dt(300), P, Q;
  for (int i = 0; i < 300; ++i) {
    dn[i] = i < 100 ? 0.5e-3 * i / 99 : 0.5e-3;
    dt[i] = i < 100 ? 0.0 : 0.4e-3 * (i - 99) / 200;
  }
  std::vector<char> sliding;
  predict_path(PathModel{kEs, kGs, 0.3}, indentation_gap(plate()), dn, dt, P, Q, sliding);
  const double kt = 8 * kGs * std::sqrt(kR * 0.5e-3), Pn = fit_synth::hertz_N(kEs, kR, 0.5e-3);
  SG_ASSERT_REL(Q[120], kt * dt[120], 1e-9);
  SG_ASSERT_REL(Q[299], 0.3 * Pn, 1e-12);
  assert_true(sliding[299]);
  assert_false(sliding[120]);
}

// A measured path: the model's own forces plus noise, segments normal+, tangential+, oblique++,
// tangential-, normal-.
static void path_data(Eigen::VectorXd& dn, Eigen::VectorXd& dt, Eigen::VectorXd& P, Eigen::VectorXd& Q, double sigma) {
  const double pts[6][2] = {{0, 0}, {0.5e-3, 0}, {0.5e-3, 0.06e-3}, {0.8e-3, 0.12e-3}, {0.8e-3, 0}, {0.3e-3, 0}};
  std::vector<double> vn, vt;
  for (int k = 0; k < 5; ++k)
    for (int j = (k == 0 ? 0 : 1); j <= 40; ++j) {
      vn.push_back(pts[k][0] + j / 40.0 * (pts[k + 1][0] - pts[k][0]));
      vt.push_back(pts[k][1] + j / 40.0 * (pts[k + 1][1] - pts[k][1]));
    }
  dn = Eigen::Map<Eigen::VectorXd>(vn.data(), static_cast<Eigen::Index>(vn.size()));
  dt = Eigen::Map<Eigen::VectorXd>(vt.data(), static_cast<Eigen::Index>(vt.size()));
  std::vector<char> s;
  predict_path(PathModel{kEs, kGs, 0.45}, indentation_gap(plate()), dn, dt, P, Q, s);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, sigma);
  for (Eigen::Index i = 0; i < P.size(); ++i) { P[i] += noise(rng); Q[i] += noise(rng); }
}

static void model_data_pass_with_segments(void** /*state*/) {
  Eigen::VectorXd dn, dt, P, Q;
  path_data(dn, dt, P, Q, 0.03);
  const PathCheck c = check_path(PathModel{kEs, kGs, 0.45}, plate(), dn, dt, P, Q, Eigen::VectorXd(), 0.15);
  assert_true(c.pass);
  assert_int_equal(static_cast<int>(c.segments.size()), 5);
  const char* labels[] = {"normal+", "tangential+", "oblique++", "tangential-", "normal-"};
  for (int k = 0; k < 5; ++k) {
    SG_ASSERT_TRUE_MSG(c.segments[static_cast<size_t>(k)].label == labels[k], "segment %d is %s", k,
                       c.segments[static_cast<size_t>(k)].label.c_str());
    SG_ASSERT_NEAR(c.segments[static_cast<size_t>(k)].rms_normal_N, 0.03, 0.012);   // the noise
    SG_ASSERT_NEAR(c.segments[static_cast<size_t>(k)].rms_tangential_N, 0.03, 0.012);
  }
  assert_int_equal(static_cast<int>(c.segments[1].first_row), 41);
  assert_int_equal(static_cast<int>(c.segments[1].last_row), 80);
}

static void wrong_modulus_fails_where_it_matters(void** /*state*/) {
  Eigen::VectorXd dn, dt, P, Q;
  path_data(dn, dt, P, Q, 0.03);
  // Half the tangential modulus: the normal residuals stay at the noise, the tangential ones grow.
  const PathCheck c = check_path(PathModel{kEs, 0.5 * kGs, 0.45}, plate(), dn, dt, P, Q, Eigen::VectorXd(), 0.15);
  assert_false(c.pass);
  SG_ASSERT_NEAR(c.segments[0].rms_normal_N, 0.03, 0.012);
  double worst_t = 0;
  for (const PathSegment& sg : c.segments) {
    worst_t = std::max(worst_t, sg.rel_rms_tangential);
    SG_ASSERT_TRUE_MSG(sg.rel_rms_normal < 0.05, "%s: normal rel RMS %g", sg.label.c_str(), sg.rel_rms_normal);
  }
  SG_ASSERT_NEAR(worst_t, c.worst_rel_rms, 0);
  assert_true(worst_t > 0.15);
  // The normal segment is residual-free tangentially (Q = 0 whatever G*).
  assert_true(c.segments[0].rel_rms_tangential < 0.05);
}

static void segment_column_is_used(void** /*state*/) {
  Eigen::VectorXd dn, dt, P, Q;
  path_data(dn, dt, P, Q, 0.0);
  Eigen::VectorXd lab(dn.size());
  for (Eigen::Index i = 0; i < dn.size(); ++i) lab[i] = i < 100 ? 1 : 2;
  const PathCheck c = check_path(PathModel{kEs, kGs, 0.45}, plate(), dn, dt, P, Q, lab, 0.15);
  assert_int_equal(static_cast<int>(c.segments.size()), 2);
  assert_string_equal(c.segments[1].label.c_str(), "segment 2");
  assert_int_equal(static_cast<int>(c.segments[1].first_row), 100);
  SG_ASSERT_NEAR(c.worst_rel_rms, 0, 1e-12);
  lab[7] = 1.5;
  try {
    check_path(PathModel{kEs, kGs, 0.45}, plate(), dn, dt, P, Q, lab, 0.15);
    fail_msg("fractional segment label accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "data row 8, column 'segment'");
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(proportional_path_is_walton),
      cmocka_unit_test(constant_normal_then_coulomb),
      cmocka_unit_test(model_data_pass_with_segments),
      cmocka_unit_test(wrong_modulus_fails_where_it_matters),
      cmocka_unit_test(segment_column_is_used),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

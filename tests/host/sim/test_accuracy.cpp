// Tests for sim/accuracy: the tolerance's validation and settings, and what it means on the
// proposal's scenario (examples/sim_proposal_llr.yaml, the first 2 s: approach, the latch and
// touch-down events, the bouncing first touch, stick-slip and the start of the hold): against a
// reference converged in the test itself (the adaptive integrator at the smallest tolerance,
// 1e-9 m, confirmed at 1e-8 m), the end-point error falls by >= 5 x for a 10 x tighter
// tolerance (1e-3 -> 1e-4 m), and further at 1e-5 m. (Not 10 x per decade everywhere: README
// "softgrasp sim" says where it is less, and why.)
#include "sg_test.hpp"

#include "softgrasp/io/document.hpp"
#include "softgrasp/sim/accuracy.hpp"
#include "softgrasp/sim/scenario_input.hpp"

using namespace softgrasp;

namespace {

constexpr double kT_s = 2.0;

const Scenario& proposal() {
  static const Scenario sc = read_scenario(load_document(std::string(SOFTGRASP_EXAMPLES) + "/sim_proposal_llr.yaml"), "");
  return sc;
}

struct EndState {
  Eigen::Vector3d p_W_m;
  double slip0_m = 0, slip1_m = 0;  // the two contacts' slip distances
};

EndState run_to_end(const IntegratorSettings& s, IntegratorStats* stats = nullptr) {
  const Scenario& sc = proposal();
  SimData d = make_sim_data(sc.model, std::make_shared<GripController>(sc.grip));
  d.settings = s;
  set_state(sc.model, d, sc.initial_object, sc.q0, sc.qd0);
  assert_true(advance_to(sc.model, d, kT_s) == IntegrateStatus::kOk);
  if (stats) *stats = d.stats;
  return {object_state(sc.model, d).p_W_m, slip_distance_m(sc.model, d, 0), slip_distance_m(sc.model, d, 1)};
}

Eigen::Vector3d end_point(const IntegratorSettings& s, IntegratorStats* stats = nullptr) {
  return run_to_end(s, stats).p_W_m;
}

}  // namespace

static void bad_tolerances_are_named(void**) {
  for (double bad : {0.0, -1e-6, 1e-10, 2e-3, std::nan(""), HUGE_VAL}) {
    SG_ASSERT_TRUE_MSG(!tolerance_problem(bad).empty(), "tolerance %g accepted", bad);
    try {
      (void)tolerance_settings(proposal().model, bad);
      fail_msg("tolerance_settings accepted %g", bad);
    } catch (const std::invalid_argument& e) {
      assert_true(std::string(e.what()).find("tolerance") != std::string::npos);
    }
  }
  for (double good : {kMinTolerance_m, 1e-6, kMaxTolerance_m}) assert_true(tolerance_problem(good).empty());
}

static void settings_scale_with_the_tolerance(void**) {
  const SimModel& m = proposal().model;
  const IntegratorSettings a = tolerance_settings(m, 1e-5), b = tolerance_settings(m, 1e-6);
  assert_true(a.method == IntegratorMethod::kDormandPrince45);
  SG_ASSERT_NEAR(a.rtol, 0.0, 0);  // an absolute control: the tolerance is an error in metres
  SG_ASSERT_NEAR(a.atol[0], 1e-5, 1e-20);  // object x
  assert_int_equal(a.atol.size(), m.n_state);
  for (Eigen::Index i = 0; i < a.atol.size(); ++i) SG_ASSERT_REL(a.atol[i], 10.0 * b.atol[i], 1e-12);
}

// The meaning of the tolerance: 10 x tighter, >= 5 x less error at the end point.
static void error_falls_with_the_tolerance(void**) {
  const SimModel& m = proposal().model;
  IntegratorStats st;
  const Eigen::Vector3d ref = end_point(tolerance_settings(m, kMinTolerance_m), &st);
  assert_true(st.events >= 4);  // two latches, two touch-downs at least
  const double ref_gap = (end_point(tolerance_settings(m, 10 * kMinTolerance_m)) - ref).norm();
  std::vector<double> err;
  for (double tol : {1e-3, 1e-4, 1e-5}) {
    const Eigen::Vector3d p = end_point(tolerance_settings(m, tol), &st);
    err.push_back((p - ref).norm());
    std::printf("tolerance %.0e m: end-point error %.3e m (%ld steps, %ld events)\n", tol, err.back(), st.accepted,
                st.events);
  }
  std::printf("reference at %g m against %g m: %.3e m\n", kMinTolerance_m, 10 * kMinTolerance_m, ref_gap);
  // The reference is converged far below the errors the assertion compares.
  SG_ASSERT_TRUE_MSG(ref_gap < 0.2 * err[1], "references differ by %.3e m, error at 1e-4 m is %.3e m", ref_gap, err[1]);
  SG_ASSERT_TRUE_MSG(err[0] >= 5.0 * err[1], "10x tighter gave only %.2fx less error (%.3e -> %.3e m)", err[0] / err[1],
                     err[0], err[1]);
  SG_ASSERT_TRUE_MSG(err[2] < err[1], "1e-5 m: %.3e m, not below 1e-4 m's %.3e m", err[2], err[1]);
  // And it is an accuracy: the end point's error is below the tolerance per step.
  assert_true(err[0] < 1e-3 && err[1] < 1e-4);
}

// Between the decades too, and symmetric: the scenario is a mirror image about the object's
// y-z plane (the fingers along +-x, the object on the plane), so both contacts slide the same
// distance and the object stays on x = 0, at any tolerance. Until the contact onset was
// integrated on its regular solution (contact_model.cpp, onset_stick_rate) the fingers, which
// touch down within 1e-12 s of each other, landed on different branches of the onset at some
// tolerances (2e-6, 5e-6, 5e-7 m among them): one stuck outside its limit surface, the other slid,
// their slips differed by 10-20 % and the end point by 1.5-2.2e-4 m.
static void mirror_image_contacts_slide_alike_at_any_tolerance(void**) {
  const SimModel& m = proposal().model;
  const Eigen::Vector3d ref = end_point(tolerance_settings(m, kMinTolerance_m));
  for (double tol : {5e-4, 2e-5, 5e-6, 2e-6, 5e-7}) {
    const EndState e = run_to_end(tolerance_settings(m, tol));
    const double slip = std::max(e.slip0_m, e.slip1_m);
    std::printf("tolerance %.0e m: slips %.6e, %.6e m, x %.2e m, end-point error %.3e m\n", tol, e.slip0_m, e.slip1_m,
                e.p_W_m.x(), (e.p_W_m - ref).norm());
    assert_true(slip > 1e-4);  // the contacts did slide (the bouncing first touch)
    // The asymmetry is an error like any other: within the tolerance (the old law's was 100 x it).
    SG_ASSERT_TRUE_MSG(std::fabs(e.slip0_m - e.slip1_m) < tol, "tolerance %g m: slips %.6e and %.6e m", tol, e.slip0_m,
                       e.slip1_m);
    SG_ASSERT_TRUE_MSG(std::fabs(e.p_W_m.x()) < 0.1 * tol, "tolerance %g m: object off the mirror plane by %.3e m", tol,
                       e.p_W_m.x());
    // Below ~1e-6 m the error reaches the floor of a few 1e-7 m where tight runs stop converging
    // to one another (docs/sim.md, "Accuracy"): compared above it only.
    if (tol >= 2e-6)
      SG_ASSERT_TRUE_MSG((e.p_W_m - ref).norm() < tol, "tolerance %g m: end-point error %.3e m", tol,
                         (e.p_W_m - ref).norm());
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(bad_tolerances_are_named),
      cmocka_unit_test(settings_scale_with_the_tolerance),
      cmocka_unit_test(error_falls_with_the_tolerance),
      cmocka_unit_test(mirror_image_contacts_slide_alike_at_any_tolerance),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

// Object placement for the three-finger hand (host/softgrasp/hil/placement.hpp): the contacts'
// plane turned parallel to the palm, each contact at its finger's azimuth (120 f deg). Checked on
// the placed contacts themselves (their heights, azimuths and push directions in the hand frame),
// not on the algorithm's intermediate numbers; the least-squares azimuth error of an uneven
// triangle by hand.
#include "sg_test.hpp"

#include <algorithm>
#include <cmath>

#include "softgrasp/common/error.hpp"
#include "softgrasp/hil/chain.hpp"
#include "softgrasp/hil/placement.hpp"

using namespace softgrasp;
using namespace softgrasp::hil;

static const double kDeg = 3.14159265358979323846 / 180.0;

// Contacts in the object's x = 0 plane (as the apple demo plan has them) at the given in-plane
// angles, radius r, pushing toward the centre.
static void ring_x0(const double* deg, int k, const double* r, std::vector<Eigen::Vector3d>& p, std::vector<Eigen::Vector3d>& n) {
  p.clear();
  n.clear();
  for (int i = 0; i < k; ++i) {
    p.emplace_back(0.0, r[i] * std::cos(deg[i] * kDeg), r[i] * std::sin(deg[i] * kDeg));
    n.push_back(-p.back() / r[i]);
  }
}

static double azimuth_deg(const Eigen::Vector3d& v) { return std::atan2(v.y(), v.x()) / kDeg; }
static double wrap_deg(double a) { return std::remainder(a, 360.0); }

static void an_even_ring_in_the_x0_plane_lands_on_the_fingers(void** state) {
  (void)state;
  const double deg[3] = {90.0, 210.0, 330.0}, r[3] = {0.04, 0.04, 0.04};
  std::vector<Eigen::Vector3d> p, n;
  ring_x0(deg, 3, r, p, n);
  const double z = 0.09;
  const Placement pl = place_contacts(p, n, z);
  const Eigen::Matrix3d R = pl.R_HO.toRotationMatrix();
  SG_ASSERT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  SG_ASSERT_NEAR(R.determinant(), 1.0, 1e-12);
  for (int i = 0; i < 3; ++i) {
    const int f = pl.finger_of_contact[static_cast<size_t>(i)];
    const Eigen::Vector3d pH = pl.p_HO_m + R * p[static_cast<size_t>(i)];
    const Eigen::Vector3d nH = R * n[static_cast<size_t>(i)];
    SG_ASSERT_NEAR(pH.z(), z, 1e-12);                                  // the plane is parallel to the palm, at z
    SG_ASSERT_NEAR(std::hypot(pH.x(), pH.y()), 0.04, 1e-12);           // the centroid (the centre) is on the palm axis
    SG_ASSERT_NEAR(wrap_deg(azimuth_deg(pH) - 120.0 * f), 0.0, 1e-9);  // at its finger
    SG_ASSERT_NEAR(nH.x(), -std::cos(120.0 * f * kDeg), 1e-12);        // pushing toward the axis
    SG_ASSERT_NEAR(nH.y(), -std::sin(120.0 * f * kDeg), 1e-12);
    SG_ASSERT_NEAR(nH.z(), 0.0, 1e-12);
    SG_ASSERT_NEAR(pl.azimuth_error_rad[static_cast<size_t>(i)], 0.0, 1e-12);
  }
  SG_ASSERT_NEAR(pl.cost, 0.0, 1e-12);
  SG_ASSERT_NEAR(pl.plane_tilt_rad, 0.0, 1e-7);
  // Every finger used once.
  int used = 0;
  for (int f : pl.finger_of_contact) used |= 1 << f;
  assert_int_equal(used, 7);
}

// In-plane angles 0, 100, 250 deg about the centroid (radii 0.021283, 0.04, 0.041920 m put the
// centroid at the centre: r2 sin 250 = -r1 sin 100 and r0 = -r1 cos 100 - r2 cos 250). Whichever cyclic assignment wins, the spacings (100, 150, 110)
// differ from 120 by (-20, +30, -10); with the contact at 0 on its finger the residuals are
// (0, -20, +10) deg (or a cyclic shift of it), and the best common turn psi is the circular mean:
// sum exp(-j residual) = 1 + e^{j20} + e^{-j10} = 2.924500 + j0.168372 -> psi = 3.2951 deg, so the
// errors are 3.2951, -16.7049, 13.2951 deg in some order (hand calculation).
static void an_uneven_triangle_gets_the_least_squares_turn(void** state) {
  (void)state;
  const double deg[3] = {0.0, 100.0, 250.0}, r[3] = {0.021283, 0.04, 0.041920};
  std::vector<Eigen::Vector3d> p, n;
  ring_x0(deg, 3, r, p, n);
  const Placement pl = place_contacts(p, n, 0.09);
  // (The mirror image, the plane's other side up, costs the same and negates the errors.)
  std::vector<double> e;
  double sum = 0;
  for (double a : pl.azimuth_error_rad) {
    e.push_back(std::fabs(a) / kDeg);
    sum += a;
  }
  std::sort(e.begin(), e.end());
  SG_ASSERT_NEAR(e[0], 3.2951, 2e-3);
  SG_ASSERT_NEAR(e[1], 13.2951, 2e-3);
  SG_ASSERT_NEAR(e[2], 16.7049, 2e-3);
  SG_ASSERT_NEAR(std::fabs(sum) / kDeg, std::fabs(3 * 3.2951 - 10.0), 1e-2);  // 3 psi + (0 - 20 + 10)
  // The errors are what the placed contacts show: azimuth about the centroid minus the finger's.
  const Eigen::Matrix3d R = pl.R_HO.toRotationMatrix();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& q : p) c += pl.p_HO_m + R * q;
  c /= 3.0;
  SG_ASSERT_NEAR(c.x(), 0.0, 1e-12);
  SG_ASSERT_NEAR(c.y(), 0.0, 1e-12);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d pH = pl.p_HO_m + R * p[static_cast<size_t>(i)] - c;
    SG_ASSERT_NEAR(pH.z(), 0.0, 1e-12);
    SG_ASSERT_NEAR(wrap_deg(azimuth_deg(pH) - 120.0 * pl.finger_of_contact[static_cast<size_t>(i)]),
                   pl.azimuth_error_rad[static_cast<size_t>(i)] / kDeg, 1e-9);
  }
  // Cost of that turn against nearby turns: psi is a minimum.
  auto cost = [&](double dpsi) {
    double s = 0;
    for (double a : pl.azimuth_error_rad) s += 1 - std::cos(a + dpsi);
    return s;
  };
  assert_true(cost(0) < cost(0.01) && cost(0) < cost(-0.01));
}

// The demo's apple plan (contacts of build/demo/apple_plan.json, softgrasp plan
// examples/apple_plan.yaml): nearly in the x = 0 plane, spaced unevenly.
static void the_apple_plan_is_placed_flat_and_near_the_fingers(void** state) {
  (void)state;
  const std::vector<Eigen::Vector3d> p = {{0.006035257343883413, 0.03824047606623208, -0.009558796852453888},
                                          {-0.004690430316492848, -0.013558589832066092, 0.03547158674141539},
                                          {-0.0022961952125715585, -0.02714409808082648, -0.02782584585954437}};
  const std::vector<Eigen::Vector3d> n = {{-0.15036835626517966, -0.9527609513958685, 0.2638862007179378},
                                          {0.11210299817348011, 0.32405525050323786, -0.939372722843175},
                                          {0.05581112836927481, 0.6597621727294586, 0.7493990881936357}};
  const Placement pl = place_contacts(p, n, 0.09);
  const Eigen::Matrix3d R = pl.R_HO.toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d pH = pl.p_HO_m + R * p[static_cast<size_t>(i)];
    SG_ASSERT_NEAR(pH.z(), 0.09, 1e-12);
    const int f = pl.finger_of_contact[static_cast<size_t>(i)];
    assert_true(std::fabs(wrap_deg(azimuth_deg(pH) - 120.0 * f)) < 20.0);
    // It pushes inward: against the radial direction of its finger.
    const Eigen::Vector3d radial(std::cos(120.0 * f * kDeg), std::sin(120.0 * f * kDeg), 0.0);
    assert_true((R * n[static_cast<size_t>(i)]).dot(radial) < -0.8);
  }
}

static void two_contacts_use_fingers_0_and_1(void** state) {
  (void)state;
  const std::vector<Eigen::Vector3d> p = {{0.04, 0, 0}, {-0.04, 0, 0}};
  const std::vector<Eigen::Vector3d> n = {{-1, 0, 0}, {1, 0, 0}};
  const Placement pl = place_contacts(p, n, 0.08);
  assert_int_equal(static_cast<int>(pl.finger_of_contact.size()), 2);
  assert_int_equal(pl.finger_of_contact[0] + pl.finger_of_contact[1], 1);
  // Antipodal contacts, fingers 120 deg apart: 30 deg off each (hand calculation).
  for (double a : pl.azimuth_error_rad) SG_ASSERT_NEAR(std::fabs(a) / kDeg, 30.0, 1e-9);
  for (int i = 0; i < 2; ++i) SG_ASSERT_NEAR((pl.p_HO_m + pl.R_HO * p[static_cast<size_t>(i)]).z(), 0.08, 1e-12);
}

static void bad_contact_sets_are_refused(void** state) {
  (void)state;
  auto field = [](const std::vector<Eigen::Vector3d>& p) -> std::string {
    try {
      place_contacts(p, std::vector<Eigen::Vector3d>(p.size(), Eigen::Vector3d::UnitX()), 0.09);
    } catch (const InputError& e) {
      return e.field() + ": " + e.what();
    }
    return "(accepted)";
  };
  assert_true(field({{0, 0, 0}, {0.01, 0, 0}, {0.02, 0, 0}}).find("collinear") != std::string::npos);
  assert_true(field({{0, 0, 0}}).find("contacts") == 0);
  assert_true(field({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}).find("contacts") == 0);
  assert_true(field({{0, 0, 0}, {0, 0, 0}, {0, 1, 0}}).find("coincide") != std::string::npos);
}

static void the_plan_is_reordered_by_finger(void** state) {
  (void)state;
  grasp_plan_t plan{};
  plan.num_contacts = 3;
  plan.contacts.resize(3);
  for (int i = 0; i < 3; ++i) plan.contacts[static_cast<size_t>(i)].planned_normal_force_N = 10.0 + i;
  Placement pl;
  pl.finger_of_contact = {2, 0, 1};
  const grasp_plan_t out = plan_in_finger_order(plan, pl);
  SG_ASSERT_NEAR(out.contacts[2].planned_normal_force_N, 10.0, 0);
  SG_ASSERT_NEAR(out.contacts[0].planned_normal_force_N, 11.0, 0);
  SG_ASSERT_NEAR(out.contacts[1].planned_normal_force_N, 12.0, 0);
}

// Loads into the hand frame: a quarter turn about z maps (fx, fy, fz) to (-fy, fx, fz), the
// torque alike; the most demanding loads are chosen by the plan's value, kept in plan order.
static void loads_are_rotated_and_selected(void** state) {
  (void)state;
  Vector6d w;
  w << 1, 2, 3, 0.1, 0.2, 0.3;
  const Vector6d h = wrench_to_hand(w, Eigen::Quaterniond(Eigen::AngleAxisd(90 * kDeg, Eigen::Vector3d::UnitZ())));
  const double expect[6] = {-2, 1, 3, -0.2, 0.1, 0.3};
  for (int i = 0; i < 6; ++i) SG_ASSERT_NEAR(h[i], expect[i], 1e-12);
  std::vector<HilLoad> loads(5);
  const double v[5] = {1.0, 3.0, 2.0, 3.0, 0.5};
  for (int i = 0; i < 5; ++i) {
    loads[static_cast<size_t>(i)].label = "l" + std::to_string(i);
    loads[static_cast<size_t>(i)].value = v[i];
  }
  const std::vector<HilLoad> s = select_loads(loads, 3);
  assert_int_equal(static_cast<int>(s.size()), 3);
  assert_string_equal(s[0].label.c_str(), "l1");
  assert_string_equal(s[1].label.c_str(), "l2");
  assert_string_equal(s[2].label.c_str(), "l3");
  assert_int_equal(static_cast<int>(select_loads(loads, 0).size()), 5);
  assert_int_equal(static_cast<int>(select_loads(loads, 9).size()), 5);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(an_even_ring_in_the_x0_plane_lands_on_the_fingers),
      cmocka_unit_test(an_uneven_triangle_gets_the_least_squares_turn),
      cmocka_unit_test(the_apple_plan_is_placed_flat_and_near_the_fingers),
      cmocka_unit_test(two_contacts_use_fingers_0_and_1),
      cmocka_unit_test(bad_contact_sets_are_refused),
      cmocka_unit_test(the_plan_is_reordered_by_finger),
      cmocka_unit_test(loads_are_rotated_and_selected),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

// Tests for sim/timeseries: the CSV columns in the order issue 4 specifies (t_s, object_x_m,
// object_y_m, object_z_m first, then orientation, velocities, joints, contacts, controller,
// diagnostics), a unit on every dimensional column, and the values of a row equal to the state
// they came from, checked against independently derived numbers (the Hertz force of a tip
// pressed into a sphere, kinetic energies by hand).
#include "sg_test.hpp"

#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/sim/timeseries.hpp"

using namespace softgrasp;

namespace {

constexpr double kR = 0.0125, kRs = 0.05;  // tip radius, object sphere radius [m]
const ElasticMaterial kObj{1.0e6, 0.4}, kTip{0.9e6, 0.49};
constexpr double kMx = 0.02, kMy = 0.03, kMz = 0.05;  // carriage masses [kg]

// One fingertip on three prismatic joints (world x, y, z) from a base 0.2 m above the origin.
FingerModel cartesian_tip() {
  FingerModel f;
  f.name = "tip";
  f.X_world_base = Eigen::Isometry3d::Identity();
  f.X_world_base.translation() = Eigen::Vector3d(0, 0, 0.2);
  const double m[3] = {kMx, kMy, kMz};
  for (int a = 0; a < 3; ++a) {
    JointModel j;
    j.name = std::string("slide_") + "xyz"[a];
    j.type = JointType::kPrismatic;
    j.axis = Eigen::Vector3d::Unit(a);
    j.q_min = -1;
    j.q_max = 1;
    j.mass_kg = m[a];
    j.inertia_kg_m2 = Eigen::Matrix3d::Identity() * 1e-6;
    f.joints.push_back(j);
  }
  f.tip.radius_m = kR;
  f.tip.material = kTip;
  return f;
}

struct Fixture {
  SimModel m;
  SimData d;
  std::shared_ptr<GripController> ctl;
  double delta = 1e-3;
  Fixture() {
    HandModel h;
    h.name = "one";
    h.fingers.push_back(cartesian_tip());
    SimObject o;
    o.shape = make_superquadric({kRs, kRs, kRs}, 1, 1);
    o.material = kObj;
    o.body = make_rigid_body(0.3, inertia_kg_m2(o.shape, 0.3));
    ContactParams cp;
    cp.mu = 0.5;
    cp.relaxation_time_s = 0.0;  // no viscous part: the normal force is the Hertz force
    m = make_sim_model(h, o, cp, Eigen::Vector3d::Zero());
    GripControllerParams gp;
    gp.r_B_m = {Eigen::Vector3d(0, 0, kRs)};
    gp.n_in_B = {Eigen::Vector3d(0, 0, -1)};
    gp.tip_radius_m = {kR};
    ctl = std::make_shared<GripController>(gp);
    d = make_sim_data(m, ctl);
    RigidBodyState s;
    s.p_W_m = Eigen::Vector3d(0.001, -0.002, 0.003);
    // A tiny object velocity, so the penetration rate (and with beta = 0 nothing else) moves.
    s.v_W_m_s = Eigen::Vector3d(0.1, 0.2, 0.0);
    // Tip centre straight above the sphere's top, pressed in by delta: z = 0.003 + Rs + R - delta.
    const Eigen::Vector3d q(0.001, -0.002, 0.003 + kRs + kR - delta - 0.2);
    set_state(m, d, s, {q}, {Eigen::Vector3d(0.1, 0.2, 0.0)});
    d.t_s = 0.25;
  }
};

int column(const std::vector<std::string>& c, const std::string& name) {
  const auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) fail_msg("no column '%s'", name.c_str());
  return static_cast<int>(it - c.begin());
}

bool ends_with(const std::string& s, const std::string& t) {
  return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

}  // namespace

static void columns_in_the_specified_order_with_units(void**) {
  Fixture f;
  const std::vector<std::string> c = timeseries_columns(f.m, f.d);
  const std::vector<std::string> head = {"t_s",           "object_x_m",    "object_y_m",      "object_z_m",
                                         "object_qw",     "object_qx",     "object_qy",       "object_qz",
                                         "object_vx_m_s", "object_vy_m_s", "object_vz_m_s",   "object_wx_rad_s",
                                         "object_wy_rad_s", "object_wz_rad_s"};
  assert_true(c.size() > head.size());
  for (size_t i = 0; i < head.size(); ++i) SG_ASSERT_TRUE_MSG(c[i] == head[i], "column %zu is '%s', expected '%s'", i, c[i].c_str(), head[i].c_str());
  // Joints: q then qd per joint, named finger_joint, prismatic in m and m/s.
  const std::vector<std::string> joints = {"tip_slide_x_q_m", "tip_slide_x_qd_m_s", "tip_slide_y_q_m",
                                           "tip_slide_y_qd_m_s", "tip_slide_z_q_m", "tip_slide_z_qd_m_s"};
  for (size_t i = 0; i < joints.size(); ++i) assert_true(c[head.size() + i] == joints[i]);
  // Per contact, then the controller's channels, then the diagnostics (last three).
  const std::vector<std::string> contact = {"contact0_penetration_m", "contact0_fn_N", "contact0_ft_N",
                                            "contact0_fx_N", "contact0_fy_N", "contact0_fz_N",
                                            "contact0_torsion_Nm", "contact0_slipping", "contact0_slip_m"};
  const size_t c0 = head.size() + joints.size();
  for (size_t i = 0; i < contact.size(); ++i) assert_true(c[c0 + i] == contact[i]);
  const std::vector<std::string> ch = f.ctl->channel_names();
  assert_int_equal(ch.size(), 7);
  for (size_t i = 0; i < ch.size(); ++i) assert_true(c[c0 + contact.size() + i] == ch[i]);
  assert_true(c[c.size() - 3] == "energy_J");
  assert_true(c[c.size() - 2] == "max_penetration_m");
  assert_true(c[c.size() - 1] == "slip_events");
  assert_int_equal(c.size(), head.size() + joints.size() + contact.size() + ch.size() + 3);
  // Every column carries a unit, except the dimensionless ones (quaternion, flags, counts).
  const char* units[] = {"_s", "_m", "_m_s", "_rad_s", "_N", "_Nm", "_J", "_rad"};
  for (const std::string& n : c) {
    bool unit = false;
    for (const char* u : units) unit = unit || ends_with(n, u);
    const bool dimensionless = n.rfind("object_q", 0) == 0 || ends_with(n, "_slipping") || ends_with(n, "_engage") ||
                               n == "slip_events";
    SG_ASSERT_TRUE_MSG(unit || dimensionless, "column '%s' has no unit", n.c_str());
  }
  // Unique names (a plot selects columns by name).
  std::vector<std::string> s = c;
  std::sort(s.begin(), s.end());
  assert_true(std::adjacent_find(s.begin(), s.end()) == s.end());
}

static void row_values_are_the_state(void**) {
  Fixture f;
  const std::vector<std::string> c = timeseries_columns(f.m, f.d);
  const std::vector<double> r = timeseries_row(f.m, f.d);
  assert_int_equal(r.size(), c.size());
  SG_ASSERT_NEAR(r[column(c, "t_s")], 0.25, 0);
  SG_ASSERT_NEAR(r[column(c, "object_x_m")], 0.001, 0);
  SG_ASSERT_NEAR(r[column(c, "object_y_m")], -0.002, 0);
  SG_ASSERT_NEAR(r[column(c, "object_z_m")], 0.003, 0);
  SG_ASSERT_NEAR(r[column(c, "object_qw")], 1.0, 0);
  SG_ASSERT_NEAR(r[column(c, "object_vy_m_s")], 0.2, 0);
  SG_ASSERT_NEAR(r[column(c, "tip_slide_z_q_m")], 0.003 + kRs + kR - f.delta - 0.2, 1e-15);
  SG_ASSERT_NEAR(r[column(c, "tip_slide_x_qd_m_s")], 0.1, 0);
  SG_ASSERT_NEAR(r[column(c, "tip_slide_y_qd_m_s")], 0.2, 0);
  // Contact: tip and object move together (same velocity), so the force is the static Hertz
  // force of two spheres, P = 4/3 E* sqrt(R_e) delta^(3/2) (Johnson 1985, eq. 4.22).
  const double E_star = 1.0 / ((1 - 0.4 * 0.4) / 1.0e6 + (1 - 0.49 * 0.49) / 0.9e6);
  const double Re = kRs * kR / (kRs + kR);
  const double P = 4.0 / 3.0 * E_star * std::sqrt(Re) * std::pow(f.delta, 1.5);
  SG_ASSERT_REL(r[column(c, "contact0_penetration_m")], f.delta, 1e-9);
  SG_ASSERT_REL(r[column(c, "contact0_fn_N")], P, 1e-6);
  SG_ASSERT_REL(r[column(c, "contact0_fz_N")], -P, 1e-6);  // the tip pushes the object down
  SG_ASSERT_NEAR(r[column(c, "contact0_fx_N")], 0.0, 1e-9 * P);
  SG_ASSERT_NEAR(r[column(c, "contact0_ft_N")], 0.0, 1e-9 * P);  // no stick displacement yet
  SG_ASSERT_NEAR(r[column(c, "contact0_slipping")], 0.0, 0);
  SG_ASSERT_NEAR(r[column(c, "contact0_slip_m")], 0.0, 0);
  // Controller channels: the values grip_terms gives for this state.
  const GripTerms g = grip_terms(f.ctl->params(), 0, object_state(f.m, f.d), f.d.ctl_in.fingers[0]);
  SG_ASSERT_NEAR(r[column(c, "finger0_grasp_fz_N")], g.grasp_N.z(), 1e-12);
  SG_ASSERT_NEAR(r[column(c, "finger0_pos_fx_N")], g.engage * g.pos_N.x(), 1e-12);
  SG_ASSERT_NEAR(r[column(c, "finger0_engage")], g.engage, 1e-12);
  // Energy: kinetic of the object and of the three carriages (each moves with the joints
  // before it: x with qd_x; y with (qd_x, qd_y); z with both), plus the Hertz elastic energy
  // integral of P d delta = (2/5) P delta.
  const double v2 = 0.1 * 0.1 + 0.2 * 0.2;
  const double E = 0.5 * 0.3 * v2 + 0.5 * kMx * 0.01 + 0.5 * kMy * v2 + 0.5 * kMz * v2 + 0.4 * P * f.delta;
  SG_ASSERT_REL(r[column(c, "energy_J")], E, 1e-9);
  SG_ASSERT_NEAR(r[column(c, "slip_events")], 0.0, 0);
}

static void csv_text_round_trips(void**) {
  Fixture f;
  const std::vector<std::string> c = timeseries_columns(f.m, f.d);
  const std::vector<double> r = timeseries_row(f.m, f.d);
  const std::string h = csv_header(c), line = csv_row(r);
  assert_true(h.rfind("t_s,object_x_m,object_y_m,object_z_m,", 0) == 0);
  assert_true(h.back() == '\n' && line.back() == '\n');
  std::stringstream ss(line);
  std::string cell;
  size_t i = 0;
  while (std::getline(ss, cell, ',')) {
    assert_true(i < r.size());
    SG_ASSERT_NEAR(std::stod(cell), r[i], 1e-8 * std::fabs(r[i]) + 1e-300);  // %.9g
    ++i;
  }
  assert_int_equal(i, r.size());
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(columns_in_the_specified_order_with_units),
      cmocka_unit_test(row_values_are_the_state),
      cmocka_unit_test(csv_text_round_trips),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

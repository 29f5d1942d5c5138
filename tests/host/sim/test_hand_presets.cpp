// Tests for sim/hand_presets: each preset against its source — the proposal's A.5 / Table A.1
// hand by its stated geometry and reach of the A.5 ellipsoid, the three-finger hand against
// the firmware's own kinematics (firmware/core/kinematics.c, hand_config.c) and the apple.
#include <cstring>

#include "sg_test.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/sim/chain_dynamics.hpp"
#include "softgrasp/sim/hand_presets.hpp"

#ifdef SOFTGRASP_WITH_FIRMWARE_CORE
extern "C" {
#include "softgrasp_fw/hand.h"
#include "softgrasp_fw/kinematics.h"
}
#endif

using namespace softgrasp;
using Eigen::Vector3d;
using Eigen::VectorXd;

static constexpr double kPi = 3.14159265358979323846;

/// Damped least squares on the tip position within the joint limits: a joint at a limit that
/// the step would push further is frozen (its Jacobian column dropped) and the step recomputed.
/// Returns the final position error [m]; q holds the solution.
static double reach(const FingerModel& f, const Vector3d& target, VectorXd& q) {
  FingerData d = make_finger_data(f);
  const int n = f.dofs();
  for (int it = 0; it < 2000; ++it) {
    tip_jacobian(f, d, q);
    const Vector3d e = target - d.p_world_tip_m;
    if (e.norm() < 1e-11) break;
    Eigen::MatrixXd J = d.J_world_tip.topRows<3>();
    VectorXd dq;
    for (int pass = 0; pass <= n; ++pass) {
      dq = J.transpose() * (J * J.transpose() + 1e-8 * Eigen::Matrix3d::Identity()).ldlt().solve(e);
      bool frozen = false;
      for (int i = 0; i < n; ++i) {
        const JointModel& j = f.joints[static_cast<size_t>(i)];
        if (J.col(i).norm() > 0 && ((q[i] <= j.q_min && dq[i] < 0) || (q[i] >= j.q_max && dq[i] > 0))) {
          J.col(i).setZero();
          frozen = true;
        }
      }
      if (!frozen) break;
    }
    if (dq.norm() > 0.1) dq *= 0.1 / dq.norm();  // trust region: the chains are far from linear
    q += dq;
    for (int i = 0; i < n; ++i)
      q[i] = std::clamp(q[i], f.joints[static_cast<size_t>(i)].q_min, f.joints[static_cast<size_t>(i)].q_max);
  }
  forward_kinematics(f, d, q);
  return (target - d.p_world_tip_m).norm();
}

static void presets_are_listed_and_valid(void** /*state*/) {
  const std::vector<std::string> names = hand_preset_names();
  assert_int_equal(static_cast<int>(names.size()), 2);
  for (const std::string& n : names) {
    const HandModel h = hand_preset(n);
    assert_string_equal(h.name.c_str(), n.c_str());
    validate(h);
  }
  try {
    (void)hand_preset("barrett");
    fail_msg("accepted an unknown preset");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "hand.preset");
    assert_non_null(std::strstr(e.what(), "'barrett'"));
    assert_non_null(std::strstr(e.what(), "proposal_llr_2f, three_finger_3j"));
  }
}

static void llr_hand_is_the_proposals(void** /*state*/) {
  const HandModel h = hand_preset("proposal_llr_2f");
  assert_int_equal(static_cast<int>(h.fingers.size()), 2);  // A.5: "two fingers"
  // "located on both sides of the ellipsoid along the x_0 axis"
  const Vector3d b0 = h.fingers[0].X_world_base.translation(), b1 = h.fingers[1].X_world_base.translation();
  SG_ASSERT_NEAR(b0.tail<2>().norm() + b1.tail<2>().norm(), 0, 0);
  assert_true(b0.x() > 0.05 && b1.x() < -0.05);
  for (const FingerModel& f : h.fingers) {
    FingerData d = make_finger_data(f);
    forward_kinematics(f, d, VectorXd::Zero(3));
    // LLR: Linear, Linear, Rotational (3.6 footnote 3); three rod links of 0.2 m, 0.1 kg;
    // fric 0.001 (Table A.1).
    assert_true(f.joints[0].type == JointType::kPrismatic);
    assert_true(f.joints[1].type == JointType::kPrismatic);
    assert_true(f.joints[2].type == JointType::kRevolute);
    for (const JointModel& j : f.joints) {
      SG_ASSERT_NEAR(j.mass_kg, 0.1, 0);
      SG_ASSERT_NEAR(j.damping, 0.001, 0);
    }
    // The linear joints move parallel to the (y0, z0) plane and span it; the revolving
    // joint's axis is parallel to y0.
    const Vector3d a0 = d.X_world_joint[0].linear() * f.joints[0].axis, a1 = d.X_world_joint[1].linear() * f.joints[1].axis;
    SG_ASSERT_NEAR(a0.x(), 0, 1e-15);
    SG_ASSERT_NEAR(a1.x(), 0, 1e-15);
    SG_ASSERT_NEAR(a0.cross(a1).norm(), 1, 1e-15);
    SG_ASSERT_NEAR(std::fabs((d.X_world_joint[2].linear() * f.joints[2].axis).y()), 1, 1e-15);
    // The swing rod is 0.2 m from its joint to the tip centre; "folded down" at home.
    const Vector3d rod = d.p_world_tip_m - d.X_world_joint[2].translation();
    SG_ASSERT_NEAR(rod.norm(), 0.2, 1e-15);
    SG_ASSERT_NEAR(rod.z(), -0.2, 1e-15);
    // Table A.1: G = 0.0006e9 Pa, nu = 0.4 -> E = 2 G (1 + nu) = 1.68 MPa.
    SG_ASSERT_REL(f.tip.material.E_Pa, 1.68e6, 1e-12);
    SG_ASSERT_NEAR(f.tip.material.nu, 0.4, 0);
  }
}

/// Ellipsoid (x/a)^2 + (y/b)^2 + (z/c)^2 = 1 about `c0`; outward normal at p.
static double ellipsoid_f(const Vector3d& p, const Vector3d& c0, const Vector3d& axes) {
  return (p - c0).cwiseQuotient(axes).squaredNorm();
}

static void llr_hand_reaches_the_a5_ellipsoid(void** /*state*/) {
  // A.5: ellipsoid radii {50, 70, 100} mm (semi-axes), desired at the origin, starting at
  // (0, 0.2, 0.1) m with the tips folded down and not touching it.
  const HandModel h = hand_preset("proposal_llr_2f");
  const Vector3d axes(0.05, 0.07, 0.10);
  for (const Vector3d& c0 : {Vector3d(0, 0.2, 0.1), Vector3d(0, 0, 0)}) {
    for (size_t i = 0; i < 2; ++i) {
      const FingerModel& f = h.fingers[i];
      FingerData d = make_finger_data(f);
      // Folded: every point of the tip sphere is outside the ellipsoid (sampled surface).
      forward_kinematics(f, d, h.q_home().segment(h.joint_offset(static_cast<int>(i)), 3));
      for (int k = 0; k < 200; ++k) {
        const double th = kPi * (k % 20) / 19.0, ph = 2 * kPi * (k / 20) / 10.0;
        const Vector3d p = d.p_world_tip_m + f.tip.radius_m * Vector3d(std::sin(th) * std::cos(ph),
                                                                       std::sin(th) * std::sin(ph), std::cos(th));
        assert_true(ellipsoid_f(p, c0, axes) > 1.0);
      }
      // Reach the contact on the x face (the finger's side) and 30 mm up/down it: tip centre
      // one tip radius out along the outward normal.
      for (double dz : {0.0, 0.03, -0.03}) {
        const double sx = i == 0 ? 1.0 : -1.0;
        const double zc = dz;  // point on the ellipsoid with y = 0 and height dz: x = a sqrt(1 - (dz/c)^2)
        const Vector3d p(sx * axes.x() * std::sqrt(1 - (zc / axes.z()) * (zc / axes.z())), 0, zc);
        const Vector3d n = p.cwiseQuotient(axes.cwiseProduct(axes)).normalized();
        const Vector3d target = c0 + p + f.tip.radius_m * n;
        VectorXd q = h.q_home().segment(h.joint_offset(static_cast<int>(i)), 3);
        const double err = reach(f, target, q);
        SG_ASSERT_TRUE_MSG(err < 1e-9, "finger %s cannot reach (%g, %g, %g): error %.3g m", f.name.c_str(), target.x(),
                           target.y(), target.z(), err);
      }
    }
  }
}

static void three_finger_hand_is_inside_the_servo_range(void** /*state*/) {
  // AX-12A: goal 0..1023 at 0.29 deg/unit, 300 deg span centred at 512 -> +-150 deg.
  const double ax_half_span = 150.0 * kPi / 180.0;
  const HandModel h = hand_preset("three_finger_3j");
  assert_int_equal(static_cast<int>(h.fingers.size()), 3);
  for (const FingerModel& f : h.fingers) {
    assert_int_equal(f.dofs(), 3);
    for (const JointModel& j : f.joints) {
      assert_true(j.type == JointType::kRevolute);
      assert_true(j.q_min >= -ax_half_span && j.q_max <= ax_half_span);
    }
  }
  // 120 deg apart around the palm.
  for (int a = 0; a < 3; ++a) {
    const Vector3d pa = h.fingers[static_cast<size_t>(a)].X_world_base.translation();
    const Vector3d pb = h.fingers[static_cast<size_t>((a + 1) % 3)].X_world_base.translation();
    SG_ASSERT_NEAR(std::acos(pa.normalized().dot(pb.normalized())), 2 * kPi / 3, 1e-12);
  }
}

static void three_finger_hand_reaches_an_apple(void** /*state*/) {
  // An apple of 40 mm radius centred 120 mm out of the palm: each finger reaches the point at
  // its own azimuth, 20 deg beyond the apple's equator (away from the palm), with the tip
  // sphere touching the apple (tip centre 40 + 12.5 mm from the apple's centre).
  const HandModel h = hand_preset("three_finger_3j");
  const Vector3d c(0, 0, 0.12);
  const double R = 0.04, el = 20.0 * kPi / 180.0;
  for (const FingerModel& f : h.fingers) {
    const Vector3d radial = Vector3d(f.X_world_base.translation().x(), f.X_world_base.translation().y(), 0).normalized();
    const Vector3d n = std::cos(el) * radial + std::sin(el) * Vector3d::UnitZ();
    const Vector3d target = c + (R + f.tip.radius_m) * n;
    // Straight up (q = 0) is singular for the tip's height; seed with the fingers bent.
    VectorXd q = (VectorXd(3) << 0.0, 0.3, 0.6).finished();
    const double err = reach(f, target, q);
    SG_ASSERT_TRUE_MSG(err < 1e-9, "finger %s cannot reach the apple: error %.3g m", f.name.c_str(), err);
    // At home the tips are clear of the apple by more than 20 mm; the firmware's open pose
    // (q = 0, straight up) would not be (why home differs from it).
    FingerData d = make_finger_data(f);
    forward_kinematics(f, d, Eigen::Vector3d(f.joints[0].q_home, f.joints[1].q_home, f.joints[2].q_home));
    SG_ASSERT_TRUE_MSG((d.p_world_tip_m - c).norm() > R + f.tip.radius_m + 0.02, "home tip %.4f m from the centre",
                       (d.p_world_tip_m - c).norm());
    forward_kinematics(f, d, VectorXd::Zero(3));
    assert_true((d.p_world_tip_m - c).norm() < R + f.tip.radius_m);
  }
}

static void three_finger_hand_matches_the_firmware(void** /*state*/) {
#ifdef SOFTGRASP_WITH_FIRMWARE_CORE
  // The firmware's own default configuration and forward kinematics (float): same tip
  // positions and position Jacobians over random joint angles, same limits.
  sg_hand_config_t cfg;
  sg_hand_default_config(&cfg);
  const HandModel h = hand_preset("three_finger_3j");
  assert_int_equal(static_cast<int>(h.fingers.size()), SG_NUM_FINGERS);
  std::mt19937 rng(11);
  for (size_t fi = 0; fi < h.fingers.size(); ++fi) {
    const FingerModel& f = h.fingers[fi];
    const sg_chain_cfg_t& chain = cfg.finger[fi].chain;
    assert_int_equal(f.dofs(), chain.n_joints);
    FingerData d = make_finger_data(f);
    for (int k = 0; k < f.dofs(); ++k) {
      SG_ASSERT_NEAR(f.joints[static_cast<size_t>(k)].q_min, chain.joint[k].q_min, 1e-7);
      SG_ASSERT_NEAR(f.joints[static_cast<size_t>(k)].q_max, chain.joint[k].q_max, 1e-7);
    }
    for (int trial = 0; trial < 50; ++trial) {
      VectorXd q(f.dofs());
      float qf[SG_MAX_JOINTS] = {0};
      for (int k = 0; k < f.dofs(); ++k) {
        qf[k] = std::uniform_real_distribution<float>(chain.joint[k].q_min, chain.joint[k].q_max)(rng);
        q[k] = qf[k];
      }
      sg_fk_out_t out;
      assert_int_equal(sg_fk(&chain, qf, &out), 0);
      tip_jacobian(f, d, q);
      for (int r = 0; r < 3; ++r) {
        SG_ASSERT_NEAR(d.p_world_tip_m[r], out.p_HT_m[r], 1e-6);  // float rounding on ~0.1 m
        for (int k = 0; k < f.dofs(); ++k) SG_ASSERT_NEAR(d.J_world_tip(r, k), out.J[r][k], 1e-6);
        for (int c = 0; c < 3; ++c) SG_ASSERT_NEAR(d.X_world_joint.back().linear()(r, c), out.R_HT[r][c], 1e-6);
      }
    }
  }
#else
  skip();
#endif
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(presets_are_listed_and_valid),
      cmocka_unit_test(llr_hand_is_the_proposals),
      cmocka_unit_test(llr_hand_reaches_the_a5_ellipsoid),
      cmocka_unit_test(three_finger_hand_is_inside_the_servo_range),
      cmocka_unit_test(three_finger_hand_reaches_an_apple),
      cmocka_unit_test(three_finger_hand_matches_the_firmware),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

#include "softgrasp/sim/hand_presets.hpp"

#include <cmath>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/presets.hpp"

namespace softgrasp {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Inertia of a solid cylinder of mass m, radius r, length L about its centre, long axis `axis`
/// (0 = x, 1 = y, 2 = z): m r^2 / 2 about the long axis, m (3 r^2 + L^2) / 12 across it.
Eigen::Matrix3d rod_inertia(double m_kg, double r_m, double L_m, int axis) {
  const double across = m_kg * (3 * r_m * r_m + L_m * L_m) / 12.0;
  Eigen::Matrix3d I = Eigen::Vector3d::Constant(across).asDiagonal();
  I(axis, axis) = 0.5 * m_kg * r_m * r_m;
  return I;
}

/// Inertia of a solid box of mass m and edges (a, b, c) along (x, y, z) about its centre.
Eigen::Matrix3d box_inertia(double m_kg, double a_m, double b_m, double c_m) {
  return Eigen::Vector3d(m_kg * (b_m * b_m + c_m * c_m) / 12.0, m_kg * (a_m * a_m + c_m * c_m) / 12.0,
                         m_kg * (a_m * a_m + b_m * b_m) / 12.0)
      .asDiagonal();
}

JointModel joint(const char* name, JointType type, const Eigen::Vector3d& offset_m, const Eigen::Vector3d& axis,
                 double q_min, double q_max, double damping, double mass_kg, const Eigen::Vector3d& com_m,
                 const Eigen::Matrix3d& inertia, double q_home) {
  JointModel j;
  j.name = name;
  j.type = type;
  j.X_parent_joint = Eigen::Isometry3d::Identity();
  j.X_parent_joint.translation() = offset_m;
  j.axis = axis;
  j.q_min = q_min;
  j.q_max = q_max;
  j.damping = damping;
  j.mass_kg = mass_kg;
  j.com_m = com_m;
  j.inertia_kg_m2 = inertia;
  j.q_home = q_home;
  return j;
}

/// Proposal appendix A.5 (Figure A.3, Table A.1): two LLR fingers ("LLR = Linear, Linear,
/// Rotational joints", footnote 3 of 3.6) "located on both sides of the ellipsoid along the x_0
/// axis, constructed of two linear joints that enable movement parallel to the (y_0, z_0)
/// plane, and a revolving joint whose axis is parallel to (y_0)"; "three rod shape links";
/// Table A.1: link length 0.2 m, link mass 0.1 kg, joint friction 0.001 N*s/m and N*m*s/rad,
/// G = 0.0006e9 Pa, nu = 0.4 for both contacting bodies (A.2: "identical material properties").
/// The object is an ellipsoid of radii {50, 70, 100} mm (semi-axes, A.5 "major radii"),
/// desired at the world origin, starting at (0, 0.2, 0.1) m with the fingertips "folded down".
///
/// The proposal does not give the base poses, joint ranges, link radius or tip radius; chosen:
///  - bases at x = +-0.25 m = link length + the ellipsoid's 50 mm x semi-axis, so the swinging
///    rod reaches the object's x = +-0.05 m faces at 90 deg, and the left base turned by yaw pi
///    so both fingers close with positive q;
///  - slides y and z (+-0.3 m) cover the start (0, 0.2, 0.1) and the goal (origin) of A.5;
///  - the swing rod hangs straight down at q = 0 ("folded down"), q in [-pi/2, pi/2]: positive q
///    swings the tip toward the object (about +y of the base frame: tip (-L sin q, 0, -L cos q));
///  - rods 10 mm in diameter (solid cylinder inertia); the z slide carries a 0.2 m rod standing
///    above the swing joint, the y slide a 0.2 m rod along y centred on its frame;
///  - tip: 12.5 mm hemisphere (the Nano25-mounted tip of 3.5.2, as the io fingertip presets),
///    centred at the rod's end.
FingerModel llr_finger(const char* name, double x_m, double yaw_rad) {
  const double L = 0.2, m = 0.1, fric = 0.001, r = 0.005;
  FingerModel f;
  f.name = name;
  f.X_world_base = make_pose(Eigen::Vector3d(x_m, 0, 0), Eigen::Vector3d(0, 0, yaw_rad));
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  f.joints.push_back(joint("slide_y", JointType::kPrismatic, o, Eigen::Vector3d::UnitY(), -0.3, 0.3, fric, m, o,
                           rod_inertia(m, r, L, 1), 0.0));
  f.joints.push_back(joint("slide_z", JointType::kPrismatic, o, Eigen::Vector3d::UnitZ(), -0.3, 0.3, fric, m,
                           Eigen::Vector3d(0, 0, L / 2), rod_inertia(m, r, L, 2), 0.0));
  f.joints.push_back(joint("swing", JointType::kRevolute, o, Eigen::Vector3d::UnitY(), -kPi / 2, kPi / 2, fric, m,
                           Eigen::Vector3d(0, 0, -L / 2), rod_inertia(m, r, L, 2), 0.0));
  f.tip.center_m = Eigen::Vector3d(0, 0, -L);
  f.tip.radius_m = 0.0125;
  f.tip.material = make_elastic_from_shear(0.0006e9, 0.4);  // Table A.1
  return f;
}

HandModel proposal_llr_2f() {
  HandModel h;
  h.name = "proposal_llr_2f";
  h.fingers.push_back(llr_finger("right", 0.25, 0.0));
  h.fingers.push_back(llr_finger("left", -0.25, kPi));
  return h;
}

/// The firmware's default hand (firmware/core/hand_config.c, sg_hand_default_config; the
/// proposal's Barrett-like experimental hand of 3.5.2: three fingers of three AX-12A joints,
/// a Nano25 F/T sensor and hemispherical tip on each). Same geometry as the firmware so the
/// simulated plant matches firmware/core/kinematics.c (its joint k: offset o_k and axis a_k in
/// frame k-1, no fixed rotation = our X_parent_joint = translation(o_k)):
///  - hand frame H = world, palm centre at the origin, z out of the palm;
///  - finger f base at radius 40 mm, angle 120 f deg, base x pointing radially out (R_HB = Rz);
///  - joint 1 "spread" about base z at the base origin, limits [-1, 1] rad;
///  - joint 2 "flex1" about -y, 20 mm up, limits [-0.5, 2] rad (positive curls toward the palm axis);
///  - joint 3 "flex2" about -y, 70 mm further, limits [-0.2, 2] rad;
///  - tip centre 55 mm beyond joint 3.
/// Home is NOT the firmware's q_open (0, 0, 0): straight up, the tips stand at 40 mm from the
/// palm axis, inside the silhouette of a 40 mm apple at its grasp height (tip centres must be
/// 52.5 mm from the apple's centre). Home leans flex1 out by 0.3 rad (tips at 77 mm radius), so
/// a grasp starts clear of the apple.
/// The firmware limits lie inside the AX-12A's 300 deg span (+-150 deg = +-2.618 rad, goal
/// position 0-1023 at 0.29 deg/unit, AX-12A e-manual) and are the ones its servo mapping
/// clamps to (servo_map.c sg_servo_from_torque).
/// Sized for an apple of about 40 mm radius held above the palm (test_hand_presets checks the reach).
/// Not in the firmware nor the proposal, chosen (plausible values):
///  - masses: an AX-12A is 54.6 g (Robotis e-manual); link 1 carries the flex1 servo + bracket
///    (60 g), link 2 the flex2 servo + bracket (65 g), link 3 the Nano25 (about 63 g per the ATI
///    datasheet) + tip + bracket (80 g); COMs mid-link; box inertias 32 x 50 mm in section;
///  - damping 0.01 N*m*s/rad per joint (back-driven geared servo, order of magnitude);
///  - tip: 12.5 mm Dragon Skin 30 hemisphere (io preset dragon_skin_30, the default fingertip).
FingerModel barrett_finger(int f) {
  const double phi = 2.0 * kPi / 3.0 * f;
  const double b = 0.01;
  FingerModel fm;
  fm.name = "f" + std::to_string(f);
  fm.X_world_base = make_pose(Eigen::Vector3d(0.040 * std::cos(phi), 0.040 * std::sin(phi), 0.0),
                              Eigen::Vector3d(0, 0, phi));
  const Eigen::Vector3d minus_y(0, -1, 0);
  fm.joints.push_back(joint("spread", JointType::kRevolute, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), -1.0,
                            1.0, b, 0.060, Eigen::Vector3d(0, 0, 0.010), box_inertia(0.060, 0.032, 0.050, 0.020), 0.0));
  fm.joints.push_back(joint("flex1", JointType::kRevolute, Eigen::Vector3d(0, 0, 0.020), minus_y, -0.5, 2.0, b, 0.065,
                            Eigen::Vector3d(0, 0, 0.035), box_inertia(0.065, 0.032, 0.050, 0.070), -0.3));
  fm.joints.push_back(joint("flex2", JointType::kRevolute, Eigen::Vector3d(0, 0, 0.070), minus_y, -0.2, 2.0, b, 0.080,
                            Eigen::Vector3d(0, 0, 0.0275), box_inertia(0.080, 0.032, 0.050, 0.055), 0.0));
  fm.tip.center_m = Eigen::Vector3d(0, 0, 0.055);
  const FingertipPreset* tip = find_fingertip_preset(kDefaultFingertip);
  fm.tip.radius_m = tip->tip.radius_m;
  fm.tip.material = tip->tip.material;
  return fm;
}

HandModel three_finger_3j() {
  HandModel h;
  h.name = "three_finger_3j";
  for (int f = 0; f < 3; ++f) h.fingers.push_back(barrett_finger(f));
  return h;
}

}  // namespace

std::vector<std::string> hand_preset_names() { return {"proposal_llr_2f", "three_finger_3j"}; }

HandModel hand_preset(const std::string& name) {
  if (name == "proposal_llr_2f") return proposal_llr_2f();
  if (name == "three_finger_3j") return three_finger_3j();
  std::string list;
  for (const std::string& n : hand_preset_names()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("hand.preset", "unknown hand preset '" + name + "' (known: " + list + ")");
}

}  // namespace softgrasp

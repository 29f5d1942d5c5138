#pragma once
// Hand controllers of the simulator: joint torques from what the hand can sense. A controller
// is a replaceable component (proposal A.5.2: "the gripper's controller can be easily
// replaced"); in hardware-in-the-loop tests the firmware's controller stands in its place.
//
// GripController is the proposal's (A.9-A.13):
//   ft_err   = cp + delta_pen cp_n - ft                                   (A.9)
//   tau_grasp = Kp_grasp ft_err + Kd_grasp d(ft_err)/dt                    (A.10)
//   cp_err   = cp_des - cp                                                (A.11)
//   tau_pos  = Kp_pos cp_err + Kd_pos d(cp_err)/dt                         (A.12)
//   tau_grip = tau_grasp + s(x) tau_pos                                   (A.13 with A.19's
//   s(x) = (1/2)(1 + tanh(a x)) for the contact switch; x = rho - |ft - cp|: "the relative
//   position of the fingertip and the nominal contact point is considered" (A.5.1), in contact
//   when the tip's leading point is within rho of the nominal point)
// cp = R0 r_i + d0 is the nominal contact point (r_i in the object frame), cp_n = R0 n_i the
// inward normal there, ft = c_tip + R_tip cp_n the tip's leading point, cp_des = R_des r_i + d_des
// (the desired object pose). The Cartesian forces act at the tip centre: tau_i = J_i^T tau_grip
// (A.17, linear rows of the tip Jacobian). Gains are diagonal 3x3 (Table A.1).

#include <Eigen/Core>
#include <cmath>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/geometry/surface.hpp"
#include "softgrasp/sim/rigid_body.hpp"

namespace softgrasp {

/// What one finger senses (joint encoders and the kinematics computed from them).
struct FingerSensing {
  Eigen::VectorXd q, qd;
  Eigen::Vector3d tip_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d tip_v_W_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d tip_w_W_rad_s = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, Eigen::Dynamic> J_W;  ///< tip Jacobian (chain_dynamics.hpp)
};

struct ControlInput {
  double t_s = 0;
  RigidBodyState object;  ///< the object's pose and twist (the proposal's controller knows it)
  std::vector<FingerSensing> fingers;
};

struct ControlOutput {
  std::vector<Eigen::VectorXd> tau;  ///< joint torques/forces per finger
  std::vector<double> channels;      ///< logged quantities, named by channel_names()
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// Fills out.tau (one vector per finger, sized as its q) and out.channels.
  virtual void compute(const ControlInput& in, ControlOutput& out) = 0;
  /// Names of the logged channels (CSV column names with units).
  virtual std::vector<std::string> channel_names() const { return {}; }
  /// Discrete switches (integrator.hpp's events, HNW II.6): switching functions g_j of what the
  /// controller senses; when g_j reaches 0 from below the integrator locates that time and calls
  /// on_event there, which must make g_j negative again. compute() then changes no state, so
  /// that every stage of a step sees the same controller.
  virtual int event_count() const { return 0; }
  virtual bool events_armed() const { return false; }
  virtual void event_values(const ControlInput& /*in*/, double* /*g*/) const {}
  virtual void on_event(int /*j*/, const ControlInput& /*in*/) {}
};

/// A.19: the smooth step (1/2)(1 + tanh(a x)).
inline double smooth_step(double x, double a) { return 0.5 * (1.0 + std::tanh(a * x)); }

struct GripControllerParams {
  std::vector<Eigen::Vector3d> r_B_m;      ///< nominal contact point per finger, object frame
  std::vector<Eigen::Vector3d> n_in_B;     ///< inward unit normal there
  std::vector<double> tip_radius_m;        ///< per finger
  double penetration_m = 0.005;            ///< delta_pen (A.9)
  Eigen::Vector3d kp_grasp{5, 5, 5}, kd_grasp{1, 1, 1};  ///< Table A.1 [N/m], [N s/m]
  Eigen::Vector3d kp_pos{10, 10, 10}, kd_pos{2, 2, 2};   ///< Table A.1
  Eigen::Vector3d target_p_W_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond target_q_WB = Eigen::Quaterniond::Identity();
  double engage_gain_per_m = 2e3;          ///< A.19's a
  double engage_radius_m = 5e-3;           ///< rho: x = rho - |ft - cp|
  /// When set, "in contact" is judged by the tip's gap to this surface (object frame) instead:
  /// x = rho - gap, the proximity of the fingertip to the object wherever it touches (gap
  /// measured along the ray from the object's centre, exact at the surface).
  bool engage_on_surface = false;
  Superquadric shape;
  /// Any other object surface (mesh, composite), used instead of `shape` when set: the gap is
  /// then its signed distance (Surface::closest) and the latch its closest point.
  std::shared_ptr<const Surface> surface;
  /// Contact latch: when a finger first engages (s reaches 1/2: a located event), its nominal point r_i and normal
  /// are re-anchored at the surface point it touches (object frame), so that A.9 presses along
  /// the normal there and A.11 moves the object by the points actually held. Without it a tip
  /// that lands off its nominal point keeps pulling toward it tangentially and A.9 and A.12
  /// balance with the object off target. Needs engage_on_surface (the shape).
  bool latch_contact = false;
  /// Deviation from A.9 (off when negative, the default): the nominal penetration before
  /// contact. delta_pen is then engaged through A.19's s like tau_pos,
  /// e = cp + (d0 + s (delta_pen - d0)) cp_n - ft with d0 this value, so that a large delta_pen
  /// (a grip that friction can carry A.12's force with) does not aim the approach through the
  /// object. The term ds/dt delta_pen cp_n is left out of d(ft_err)/dt.
  double penetration_approach_m = -1;
  /// With latch_contact: whether the normal is re-anchored too (the surface normal where the tip
  /// lands). Off keeps the nominal normals: with antipodal nominal points the fingers' delta_pen
  /// pushes then cancel on the object (deviation from the latch's own rule, not from A.9: cp_n
  /// stays the nominal point's normal); latched normals that are not antipodal leave a net
  /// push that A.12 balances with the object off target.
  bool latch_normal = true;
  /// With latch_contact: whether A.11-A.12 move the latched points too (true) or keep the
  /// nominal points r_B_m given at construction (false). Nominal points on the grip axis make
  /// A.12 independent of the roll about that axis, which two point contacts cannot control
  /// (only A.18's torsional friction damps it); latched points off the axis couple that roll
  /// into the object's position error.
  bool latch_position = true;
  /// A.11-A.12's points when set (object frame), else r_B_m. Filled by GripController when
  /// latch_position is off.
  std::vector<Eigen::Vector3d> r_pos_B_m;
};

class GripController final : public Controller {
 public:
  explicit GripController(GripControllerParams p);
  void compute(const ControlInput& in, ControlOutput& out) override;
  std::vector<std::string> channel_names() const override;
  const GripControllerParams& params() const { return p_; }
  /// Which fingers have latched their contact point.
  const std::vector<bool>& latched() const { return latched_; }
  /// The latch as events: g_i = s_i - 1/2 for a finger not latched yet (A.19's s reaching 1/2),
  /// -1 once latched; on_event latches finger j at the sensed state.
  int event_count() const override { return p_.latch_contact ? static_cast<int>(latched_.size()) : 0; }
  bool events_armed() const override;
  void event_values(const ControlInput& in, double* g) const override;
  void on_event(int j, const ControlInput& in) override;

 private:
  GripControllerParams p_;
  std::vector<bool> latched_;
};

/// Per-finger Cartesian forces of A.10 and A.12 and the engagement s (exposed for tests).
struct GripTerms {
  Eigen::Vector3d grasp_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d pos_N = Eigen::Vector3d::Zero();
  double engage = 0;
};
GripTerms grip_terms(const GripControllerParams& p, int finger, const RigidBodyState& obj, const FingerSensing& f);

/// Joint-space PD about fixed references (a position-controlled hand, e.g. servos holding the
/// planned fingertip positions in the hold test): tau = kp (q_ref - q) - kd qd + tau_ff.
class JointPdController final : public Controller {
 public:
  JointPdController(std::vector<Eigen::VectorXd> q_ref, std::vector<Eigen::VectorXd> kp,
                    std::vector<Eigen::VectorXd> kd, std::vector<Eigen::VectorXd> tau_ff = {});
  void compute(const ControlInput& in, ControlOutput& out) override;

 private:
  std::vector<Eigen::VectorXd> q_ref_, kp_, kd_, ff_;
};

/// No actuation (passive hand): energy tests, free motions.
class ZeroController final : public Controller {
 public:
  void compute(const ControlInput& in, ControlOutput& out) override;
};

}  // namespace softgrasp

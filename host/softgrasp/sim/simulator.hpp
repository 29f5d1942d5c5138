#pragma once
// The dynamic grasp simulator (proposal appendix A): a hand of k serial-chain fingers
// (hand_model.hpp, chain_dynamics.hpp) holding a compliant object (a superquadric, or any
// Surface: mesh, composite), a free rigid body
// (rigid_body.hpp), through stateful fingertip contacts (contact_model.hpp), driven by a
// replaceable controller (controller.hpp), integrated by integrator.hpp.
//
// Equations of motion (A.14-A.17), one block per body:
//   object   (i = 0): m dv/dt = sum_i f_obj,i + F_ext + m g,  I dw/dt + w x I w = sum_i T_obj,i + T_ext
//            (A.16: the contact reactions, zero without contact)
//   finger i:        M_i(q) qdd + C_i qd + G_i + fric(qd) = tau_grip,i + J_i^T (f_tip,i, T_tip,i)
//            (A.17: controller torques plus the reaction on the tip; M, C, G from CRBA/RNEA;
//            plus the joint-limit springs of joint_limits.hpp beyond each joint's limits)
// plus, per contact, the stick state u_i (A.3's tangential integral) and its accumulated slip.
//
// Pinocchio-style split: SimModel is const; SimData holds the state, the workspaces, the
// controller and the diagnostics. The stepping API (step, advance_to) is what a real-time plant
// process calls; the CLI (`softgrasp sim`) is a thin layer over it.
//
// State vector y: [object p(3) q(4) v(3) w(3)] [q_1 .. q_k] [qd_1 .. qd_k] [u_1 s_1 th_1 .. ]
// with u_i the stick state (object frame, 3), s_i the accumulated slip distance [m] and th_i
// the torsional twist state [rad] (contact_model.hpp).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "softgrasp/contact/material.hpp"
#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/sim/chain_dynamics.hpp"
#include "softgrasp/sim/contact_model.hpp"
#include "softgrasp/sim/controller.hpp"
#include "softgrasp/sim/hand_model.hpp"
#include "softgrasp/sim/integrator.hpp"
#include "softgrasp/sim/joint_limits.hpp"
#include "softgrasp/sim/rigid_body.hpp"
#include "softgrasp/geometry/surface.hpp"

namespace softgrasp {

struct SimObject {
  std::string name = "object";
  Superquadric shape;
  /// Any other surface (mesh, composite: geometry/surface.hpp), used instead of `shape` when
  /// set; the contact model then asks it for closest points and curvatures.
  std::shared_ptr<const Surface> surface;
  RigidBodyModel body;
  ElasticMaterial material;
};

struct SimModel {
  HandModel hand;
  SimObject object;
  ContactParams contact;
  Eigen::Vector3d g_W_m_s2 = Eigen::Vector3d::Zero();  ///< gravity (Table A.1: 0)
  JointLimitParams joint_limits;   ///< the limit springs (joint_limits.hpp)
  // Derived by make_sim_model:
  std::vector<JointLimitModel> limits;  ///< per finger: limit stiffness and damping
  std::vector<ContactPair> pairs;  ///< one per finger (its tip against the object)
  std::vector<int> q_offset, qd_offset, c_offset;
  int n_state = 0;
};

/// Validates (hand, materials) and derives the contact pairs and the state layout. Throws
/// std::invalid_argument / InputError naming what is wrong.
SimModel make_sim_model(HandModel hand, SimObject object, ContactParams contact, const Eigen::Vector3d& g_W_m_s2,
                        const JointLimitParams& joint_limits = {});

/// An external wrench on the object (force at its COM, torque), world frame, ramped linearly
/// from 0 at t_start_s to full at t_start_s + ramp_s (the hold test's loads).
struct ExternalLoad {
  Eigen::Vector3d force_W_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_W_Nm = Eigen::Vector3d::Zero();
  double t_start_s = 0;
  double ramp_s = 0;
  double scale(double t_s) const;
};

/// A state-dependent wrench on the object (world frame, force at its COM, torque about it),
/// added to the contact reactions and the ExternalLoad at every right-hand-side evaluation:
/// the supports of a test rig (a fixture spring-damper holding the object until the grasp
/// takes it, a load profile that is no single ramp). Must be smooth in (t, state) within a
/// step for the error-controlled integrator; null when there is none.
class ObjectWrench {
 public:
  virtual ~ObjectWrench() = default;
  virtual void compute(double t_s, const RigidBodyState& object, Eigen::Vector3d& F_W_N, Eigen::Vector3d& T_W_Nm) = 0;
};

struct SimDiagnostics {
  double max_penetration_m = 0;        ///< over all contacts and accepted steps
  long slip_events = 0;                ///< stick -> slip transitions (at accepted steps)
  double first_contact_s = -1;         ///< time of the first active contact (-1: none yet)
  std::vector<bool> slipping, active;  ///< per contact at the last accepted step
  std::vector<double> peak_fn_N, peak_p0_Pa;  ///< per contact, since set_state / reset_peaks
};

/// Restarts the peak-force and peak-pressure records (e.g. before each load of a hold test).
void reset_peaks(SimDiagnostics& diag);

struct SimData {
  double t_s = 0;
  Eigen::VectorXd y;
  std::shared_ptr<Controller> controller;
  ExternalLoad load;
  std::shared_ptr<ObjectWrench> object_wrench;  ///< optional (see ObjectWrench)
  IntegratorSettings settings;
  IntegratorWorkspace ws;
  IntegratorStats stats;
  SimDiagnostics diag;
  // Workspaces, and the quantities of the last evaluation (after evaluate(): at (t_s, y)).
  std::vector<FingerData> fingers;
  std::vector<ContactCache> caches;
  std::vector<ContactEval> contacts;
  ControlInput ctl_in;
  ControlOutput ctl_out;
  std::vector<Eigen::VectorXd> qdd, tau_total;
  Eigen::VectorXd dy;
};

/// Workspaces sized for the model; state: object at rest at the origin, fingers at q_home.
/// The default tolerances: rtol 1e-6, atol 1e-8 m on positions, 1e-9 on quaternions...
SimData make_sim_data(const SimModel& m, std::shared_ptr<Controller> controller);

/// Default absolute tolerances per state component for the model's layout.
Eigen::VectorXd default_atol(const SimModel& m);

/// Sets the state (stick states and slip reset, caches invalidated, integrator restarted).
void set_state(const SimModel& m, SimData& d, const RigidBodyState& object, const std::vector<Eigen::VectorXd>& q,
               const std::vector<Eigen::VectorXd>& qd);

/// Advances to t_end_s (exactly) with the data's integrator settings.
IntegrateStatus advance_to(const SimModel& m, SimData& d, double t_end_s);
/// The same, delivering (t, y) at the sampler's times from the steps' interpolants
/// (integrator.hpp's dense output): output sampling that does not shorten the steps.
IntegrateStatus advance_sampled(const SimModel& m, SimData& d, double t_end_s, DenseSampler& sampler);
/// One increment dt_s (fixed-step use by a real-time plant: step(dt) each tick).
inline IntegrateStatus step(const SimModel& m, SimData& d, double dt_s) { return advance_to(m, d, d.t_s + dt_s); }

/// Evaluates contacts, controller and accelerations at the current state (for outputs).
void evaluate(const SimModel& m, SimData& d);

RigidBodyState object_state(const SimModel& m, const SimData& d);
Eigen::VectorXd finger_q(const SimModel& m, const SimData& d, int finger);
Eigen::VectorXd finger_qd(const SimModel& m, const SimData& d, int finger);
Eigen::Vector3d stick_state_B(const SimModel& m, const SimData& d, int contact);
double slip_distance_m(const SimModel& m, const SimData& d, int contact);

/// Mechanical energy: kinetic + gravitational of every body + elastic energy stored in the
/// contacts [J]. Conserved when there is no damping, friction, controller or load.
/// evaluated: d already holds the evaluation at its state (evaluate()), so none is repeated.
double total_energy(const SimModel& m, SimData& d, bool evaluated = false);

}  // namespace softgrasp

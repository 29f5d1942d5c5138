#include "softgrasp/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace softgrasp {

SimModel make_sim_model(HandModel hand, SimObject object, ContactParams contact, const Eigen::Vector3d& g,
                        const JointLimitParams& joint_limits) {
  validate(hand);
  if (!g.allFinite()) throw std::invalid_argument("gravity must be finite");
  if (!(contact.mu >= 0.0) || !std::isfinite(contact.mu)) throw std::invalid_argument("friction coefficient mu must be >= 0");
  if (!(contact.relaxation_time_s >= 0.0)) throw std::invalid_argument("contact relaxation time must be >= 0 s");
  if (!(contact.torsion_viscosity >= 0.0)) throw std::invalid_argument("torsion viscosity must be >= 0");
  object.body = make_rigid_body(object.body.mass_kg, object.body.inertia_B_kg_m2);
  SimModel m;
  m.hand = std::move(hand);
  m.object = std::move(object);
  m.contact = contact;
  m.g_W_m_s2 = g;
  m.joint_limits = joint_limits;
  const int k = static_cast<int>(m.hand.fingers.size());
  int off = kRigidBodyStateSize;
  for (int i = 0; i < k; ++i) {
    const FingerModel& f = m.hand.fingers[i];
    m.pairs.push_back(make_contact_pair(m.object.material, f.tip.material, f.tip.radius_m));
    m.limits.push_back(make_joint_limit_model(f, joint_limits));
    m.q_offset.push_back(off);
    off += f.dofs();
  }
  for (int i = 0; i < k; ++i) {
    m.qd_offset.push_back(off);
    off += m.hand.fingers[i].dofs();
  }
  for (int i = 0; i < k; ++i) {
    m.c_offset.push_back(off);
    off += 5;
  }
  m.n_state = off;
  return m;
}

double ExternalLoad::scale(double t) const {
  if (!(ramp_s > 0.0)) return t >= t_start_s ? 1.0 : 0.0;  // a step, on from t_start_s itself
  if (t <= t_start_s) return 0.0;
  if (t >= t_start_s + ramp_s) return 1.0;
  return (t - t_start_s) / ramp_s;
}

Eigen::VectorXd default_atol(const SimModel& m) {
  Eigen::VectorXd a(m.n_state);
  a.segment<3>(0).setConstant(1e-8);   // m
  a.segment<4>(3).setConstant(1e-8);   // quaternion
  a.segment<3>(7).setConstant(1e-6);   // m/s
  a.segment<3>(10).setConstant(1e-5);  // rad/s
  for (size_t i = 0; i < m.hand.fingers.size(); ++i) {
    const FingerModel& f = m.hand.fingers[i];
    for (int j = 0; j < f.dofs(); ++j) {
      const bool rev = f.joints[j].type == JointType::kRevolute;
      a[m.q_offset[i] + j] = rev ? 1e-7 : 1e-8;
      a[m.qd_offset[i] + j] = rev ? 1e-5 : 1e-6;
    }
    a.segment<3>(m.c_offset[i]).setConstant(1e-9);  // stick state, m
    a[m.c_offset[i] + 3] = 1e-7;                    // slip distance, m
    a[m.c_offset[i] + 4] = 1e-7;                    // twist, rad
  }
  return a;
}

SimData make_sim_data(const SimModel& m, std::shared_ptr<Controller> controller) {
  if (!controller) throw std::invalid_argument("simulator needs a controller (ZeroController for a passive hand)");
  SimData d;
  d.controller = std::move(controller);
  const size_t k = m.hand.fingers.size();
  for (const FingerModel& f : m.hand.fingers) d.fingers.push_back(make_finger_data(f));
  d.caches.assign(k, ContactCache{});
  d.contacts.assign(k, ContactEval{});
  d.ctl_in.fingers.resize(k);
  d.qdd.resize(k);
  d.tau_total.resize(k);
  for (size_t i = 0; i < k; ++i) {
    const int n = m.hand.fingers[i].dofs();
    d.ctl_in.fingers[i].q = Eigen::VectorXd::Zero(n);
    d.ctl_in.fingers[i].qd = Eigen::VectorXd::Zero(n);
    d.qdd[i] = Eigen::VectorXd::Zero(n);
    d.tau_total[i] = Eigen::VectorXd::Zero(n);
  }
  d.settings.atol = default_atol(m);
  d.y = Eigen::VectorXd::Zero(m.n_state);
  d.dy = Eigen::VectorXd::Zero(m.n_state);
  std::vector<Eigen::VectorXd> q, qd;
  for (size_t i = 0; i < k; ++i) {
    const FingerModel& f = m.hand.fingers[i];
    Eigen::VectorXd qh(f.dofs());
    for (int j = 0; j < f.dofs(); ++j) qh[j] = f.joints[j].q_home;
    q.push_back(qh);
    qd.push_back(Eigen::VectorXd::Zero(f.dofs()));
  }
  set_state(m, d, RigidBodyState{}, q, qd);
  return d;
}

void set_state(const SimModel& m, SimData& d, const RigidBodyState& object, const std::vector<Eigen::VectorXd>& q,
               const std::vector<Eigen::VectorXd>& qd) {
  const size_t k = m.hand.fingers.size();
  if (q.size() != k || qd.size() != k) throw std::invalid_argument("set_state: one q and qd per finger");
  d.y.setZero(m.n_state);
  pack(object, d.y.data());
  for (size_t i = 0; i < k; ++i) {
    const int n = m.hand.fingers[i].dofs();
    if (q[i].size() != n || qd[i].size() != n)
      throw std::invalid_argument("set_state: finger '" + m.hand.fingers[i].name + "' needs " + std::to_string(n) + " joint values");
    d.y.segment(m.q_offset[i], n) = q[i];
    d.y.segment(m.qd_offset[i], n) = qd[i];
  }
  for (auto& c : d.caches) c = ContactCache{};
  d.ws.fsal_valid = false;
  d.ws.g_valid = false;
  d.ws.h = 0.0;
  d.diag = SimDiagnostics{};
  d.diag.slipping.assign(k, false);
  d.diag.active.assign(k, false);
  reset_peaks(d.diag);
}

void reset_peaks(SimDiagnostics& diag) {
  diag.peak_fn_N.assign(diag.active.size(), 0.0);
  diag.peak_p0_Pa.assign(diag.active.size(), 0.0);
}

namespace {

// y -> everything the right-hand side needs; fills d.contacts, d.ctl_out, d.qdd; writes dy.
void eval_rhs(const SimModel& m, SimData& d, double t, const Eigen::VectorXd& y, Eigen::VectorXd* dy) {
  const RigidBodyState obj = unpack_rigid_body(y.data());
  const size_t k = m.hand.fingers.size();
  d.ctl_in.t_s = t;
  d.ctl_in.object = obj;
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), T = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < k; ++i) {
    const FingerModel& f = m.hand.fingers[i];
    const int n = f.dofs();
    FingerSensing& s = d.ctl_in.fingers[i];
    s.q = y.segment(m.q_offset[i], n);
    s.qd = y.segment(m.qd_offset[i], n);
    tip_jacobian(f, d.fingers[i], s.q);
    s.J_W = d.fingers[i].J_world_tip;
    s.tip_W_m = d.fingers[i].p_world_tip_m;
    const Eigen::Matrix<double, 6, 1> tw = s.J_W * s.qd;
    s.tip_v_W_m_s = tw.head<3>();
    s.tip_w_W_rad_s = tw.tail<3>();
    const TipMotion tm{s.tip_W_m, s.tip_v_W_m_s, s.tip_w_W_rad_s};
    const Eigen::Vector3d u_B = y.segment<3>(m.c_offset[i]);
    if (m.object.surface)
      evaluate_contact(*m.object.surface, m.pairs[i], m.contact, obj, tm, u_B, y[m.c_offset[i] + 4], d.caches[i],
                       d.contacts[i]);
    else
      evaluate_contact(m.object.shape, m.pairs[i], m.contact, obj, tm, u_B, y[m.c_offset[i] + 4], d.caches[i],
                       d.contacts[i]);
    F += d.contacts[i].f_obj_W_N;  // A.16
    T += d.contacts[i].T_obj_W_Nm;
  }
  d.controller->compute(d.ctl_in, d.ctl_out);
  if (d.ctl_out.tau.size() != k) throw std::invalid_argument("controller returned torques for the wrong number of fingers");
  const double ls = d.load.scale(t);
  F += ls * d.load.force_W_N;
  T += ls * d.load.torque_W_Nm;
  if (d.object_wrench) {
    Eigen::Vector3d Fe = Eigen::Vector3d::Zero(), Te = Eigen::Vector3d::Zero();
    d.object_wrench->compute(t, obj, Fe, Te);
    F += Fe;
    T += Te;
  }
  for (size_t i = 0; i < k; ++i) {
    const FingerModel& f = m.hand.fingers[i];
    const ContactEval& c = d.contacts[i];
    Eigen::Matrix<double, 6, 1> w;
    w << c.f_tip_W_N, c.T_tip_W_Nm;
    const FingerSensing& s = d.ctl_in.fingers[i];
    if (d.ctl_out.tau[i].size() != f.dofs()) throw std::invalid_argument("controller torque vector has the wrong size for finger '" + f.name + "'");
    d.tau_total[i].noalias() = s.J_W.transpose() * w;  // A.17 (no temporary: no heap per evaluation)
    d.tau_total[i] += d.ctl_out.tau[i];
    add_joint_limit_torques(f, m.limits[i], s.q, s.qd, d.tau_total[i]);
    // The kinematics at s.q are in d.fingers[i] since tip_jacobian above.
    forward_dynamics_at_kinematics(f, d.fingers[i], s.qd, d.tau_total[i], m.g_W_m_s2, d.qdd[i]);
  }
  if (!dy) return;
  dy->resize(y.size());
  rigid_body_derivative(m.object.body, obj, F, T, m.g_W_m_s2, dy->data());
  for (size_t i = 0; i < k; ++i) {
    const int n = m.hand.fingers[i].dofs();
    dy->segment(m.q_offset[i], n) = d.ctl_in.fingers[i].qd;
    dy->segment(m.qd_offset[i], n) = d.qdd[i];
    const ContactEval& c = d.contacts[i];
    dy->segment<3>(m.c_offset[i]) = c.active ? c.du_B_m_s : Eigen::Vector3d::Zero();
    (*dy)[m.c_offset[i] + 3] = c.active ? c.slip_rate_m_s : 0.0;
    (*dy)[m.c_offset[i] + 4] = c.active ? c.dtheta_rad_s : 0.0;
  }
}

constexpr double kHertzRefresh_m = 1e-4;  // re-take the curvature when the contact moved this far
// The first step of a contact's onset: short against the motion (ms) so that the onset law's
// assumption (the tip's approach velocity constant over the step) holds to ~1e-3, long against
// kOnsetDepth_m / v_n (~1e-11 s at 0.1 m/s) so that the onset ends with that step.
constexpr double kOnsetStep_s = 1e-6;

class SimOde final : public OdeSystem {
 public:
  SimOde(const SimModel& m, SimData& d) : m_(m), d_(d) {}
  void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& dy) override {
    eval_rhs(m_, d_, t, y, &dy);
    last_t_ = t;
    last_y_ = y;
  }

  // Located events (integrator.hpp): the controller's switches (its contact latch) first, then
  // per contact its touch-down, g = delta_n (A.3's penetration, < 0 while apart): the step ends
  // where the tip meets the surface and the next one begins the contact there (cache.onset).
  int event_count() override { return d_.controller->event_count() + static_cast<int>(m_.hand.fingers.size()); }
  bool events_armed() override { return true; }
  void event_values(double t, const Eigen::VectorXd& y, double* g) override {
    evaluate_at(t, y);
    const int kc = d_.controller->event_count();
    d_.controller->event_values(d_.ctl_in, g);
    // A contact begun at a touch-down stays begun (no second event) until seen apart.
    for (size_t i = 0; i < d_.contacts.size(); ++i)
      g[kc + static_cast<int>(i)] = d_.caches[i].begun ? -1.0 : d_.contacts[i].delta_n_m;
  }
  void apply_event(int j, double t, Eigen::VectorXd& y) override {
    const int kc = d_.controller->event_count();
    if (j >= kc) {
      const size_t i = static_cast<size_t>(j - kc);
      d_.caches.at(i).onset = true;
      d_.caches.at(i).begun = true;
      // The contact begins here, from rest: its stick state and twist start at exactly 0. The
      // steps that locate a touch-down end within round-off of it, where the tip may already
      // be active by 1e-17 m and have gathered a stick state of the same size; the slip law is
      // scale-free at the onset (z = k_t u / (mu P) ~ u / delta, contact_model.cpp), so the
      // ratio of those two round-offs, not the approach velocities, would set whether the
      // contact sticks or slides as it loads (measured: 1.6e-4 m of end-point error at
      // tolerances between the ones the accuracy test used, and mirror-image fingers that
      // landed differently).
      y.segment<3>(m_.c_offset[i]).setZero();
      y[m_.c_offset[i] + 4] = 0.0;
      last_t_ = std::numeric_limits<double>::quiet_NaN();  // the evaluation changes with the flag
      return;
    }
    evaluate_at(t, y);
    d_.controller->on_event(j, d_.ctl_in);
  }
  // After a touch-down the contact's onset law (contact_model.cpp, onset_stick_rate) holds for
  // the next step, which the error estimate cannot judge against the law it stands in for:
  // keep that step short (kOnsetStep_s), then the step size grows by the controller's factors.
  double step_cap_after_events_s() override {
    for (const ContactCache& c : d_.caches)
      if (c.onset) return kOnsetStep_s;
    return std::numeric_limits<double>::infinity();
  }
  // A switch condition that already holds where an integration starts (a finger engaged from
  // the start) fires there.
  void start_events() {
    if (!d_.controller->events_armed()) return;
    const int kc = d_.controller->event_count();
    std::vector<double> g(static_cast<size_t>(kc));
    evaluate_at(d_.t_s, d_.y);
    d_.controller->event_values(d_.ctl_in, g.data());
    for (int j = 0; j < kc; ++j)
      if (g[static_cast<size_t>(j)] >= 0.0) d_.controller->on_event(j, d_.ctl_in);
  }

  // After an accepted step (integrator.hpp): unit quaternion, the stick state onto the tangent
  // plane, contacts seen apart released, the Hertz curvature re-taken; diagnostics.
  bool post_step(double t, Eigen::VectorXd& y) override {
    bool changed = false;
    const double qn = y.segment<4>(3).norm();
    if (std::fabs(qn - 1.0) > 1e-9) {
      y.segment<4>(3) /= qn;
      changed = true;
    }
    // d_.contacts must be those at (t, y). Dormand-Prince's last stage was evaluated exactly
    // there (FSAL) unless the quaternion was just renormalised or t was rounded onto t_end:
    // evaluate again only then (and always after an RK4 step, whose last stage is elsewhere).
    if (changed) last_t_ = std::numeric_limits<double>::quiet_NaN();
    evaluate_at(t, y);
    // A touch-down's onset ends once the contact is kOnsetDepth_m deep (the law takes over) or
    // as far apart (released below); within it, a round-off either side of delta = 0 (the
    // located step, or a second touch-down located a round-off later) neither releases the
    // contact nor hands a 0/0 z to the law.
    bool onset_ended = false;
    for (size_t i = 0; i < d_.caches.size(); ++i) {
      ContactCache& c = d_.caches[i];
      if (c.onset && std::fabs(d_.contacts[i].delta_n_m) >= kOnsetDepth_m) {
        c.onset = false;
        onset_ended = true;
      }
    }
    if (onset_ended) {
      last_t_ = std::numeric_limits<double>::quiet_NaN();
      evaluate_at(t, y);
      changed = true;  // the right-hand side changed with the flags: no FSAL
    }
    const RigidBodyState obj = unpack_rigid_body(y.data());
    const Eigen::Matrix3d R0 = obj.q_WB.toRotationMatrix();
    for (size_t i = 0; i < m_.hand.fingers.size(); ++i) {
      const ContactEval& c = d_.contacts[i];
      auto u = y.segment<3>(m_.c_offset[i]);
      double& theta = y[m_.c_offset[i] + 4];
      if (!c.active) {
        d_.caches[i].begun = false;
        if (u.squaredNorm() > 0.0 || theta != 0.0) {
          u.setZero();
          theta = 0.0;
          changed = true;
        }
        d_.caches[i].hertz_valid = false;
        d_.diag.active[i] = false;
        d_.diag.slipping[i] = false;
        continue;
      }
      if (d_.diag.first_contact_s < 0.0) d_.diag.first_contact_s = t;
      d_.diag.active[i] = true;
      d_.diag.max_penetration_m = std::max(d_.diag.max_penetration_m, c.delta_n_m);
      d_.diag.peak_fn_N[i] = std::max(d_.diag.peak_fn_N[i], c.fn_N);
      d_.diag.peak_p0_Pa[i] = std::max(d_.diag.peak_p0_Pa[i], c.p0_Pa);
      const Eigen::Vector3d n_B = R0.transpose() * c.n_in_W;
      Eigen::Vector3d ut = u - u.dot(n_B) * n_B;
      // No projection onto the limit surface here (until issue 22 the states were returned
      // radially onto |z| <= 1 after each step, outside the error control): the stick-slip law
      // keeps |z| <= 1 in the ODE itself (contact_model.cpp), so its error is estimated.
      const double un = ut.norm();
      if (std::fabs(u.dot(n_B)) > 1e-3 * un + 1e-12) {
        // Keep u tangential. Its normal part never enters the forces (contact_model.cpp uses
        // u - (u.n) n), so the round-off-sized part the turning normal leaves each step is left
        // alone: removing it would change y, and the next step would lose FSAL's free stage.
        u = ut;
        changed = true;
      }
      if (c.slipping && !d_.diag.slipping[i]) ++d_.diag.slip_events;
      d_.diag.slipping[i] = c.slipping;
      if ((c.p_B_m - d_.caches[i].hertz_point_B).norm() > kHertzRefresh_m) {
        if (m_.object.surface) refresh_hertz(*m_.object.surface, m_.pairs[i], c.p_B_m, d_.caches[i]);
        else refresh_hertz(m_.object.shape, m_.pairs[i], c.p_B_m, d_.caches[i]);
        changed = true;
      }
    }
    return changed;
  }

 private:
  // d_ (contacts, controller input) at (t, y): evaluated unless the last evaluation was there.
  void evaluate_at(double t, const Eigen::VectorXd& y) {
    if (t == last_t_ && y.size() == last_y_.size() && y == last_y_) return;
    eval_rhs(m_, d_, t, y, nullptr);
    last_t_ = t;
    last_y_ = y;
  }

  const SimModel& m_;
  SimData& d_;
  double last_t_ = std::numeric_limits<double>::quiet_NaN();  ///< where d_ was last evaluated
  Eigen::VectorXd last_y_;
};

}  // namespace

IntegrateStatus advance_to(const SimModel& m, SimData& d, double t_end) {
  if (d.y.size() != m.n_state) throw std::invalid_argument("simulator data does not match the model (make_sim_data)");
  if (!(t_end >= d.t_s)) return IntegrateStatus::kOk;
  SimOde ode(m, d);
  if (!d.ws.g_valid) ode.start_events();
  return integrate(ode, d.t_s, d.y, t_end, d.settings, d.ws, d.stats);
}

IntegrateStatus advance_sampled(const SimModel& m, SimData& d, double t_end, DenseSampler& sampler) {
  if (d.y.size() != m.n_state) throw std::invalid_argument("simulator data does not match the model (make_sim_data)");
  if (!(t_end >= d.t_s)) return IntegrateStatus::kOk;
  SimOde ode(m, d);
  if (!d.ws.g_valid) ode.start_events();
  return integrate(ode, d.t_s, d.y, t_end, d.settings, d.ws, d.stats, &sampler);
}

void evaluate(const SimModel& m, SimData& d) { eval_rhs(m, d, d.t_s, d.y, &d.dy); }

RigidBodyState object_state(const SimModel&, const SimData& d) { return unpack_rigid_body(d.y.data()); }

Eigen::VectorXd finger_q(const SimModel& m, const SimData& d, int i) {
  return d.y.segment(m.q_offset.at(i), m.hand.fingers.at(i).dofs());
}
Eigen::VectorXd finger_qd(const SimModel& m, const SimData& d, int i) {
  return d.y.segment(m.qd_offset.at(i), m.hand.fingers.at(i).dofs());
}
Eigen::Vector3d stick_state_B(const SimModel& m, const SimData& d, int i) { return d.y.segment<3>(m.c_offset.at(i)); }
double slip_distance_m(const SimModel& m, const SimData& d, int i) { return d.y[m.c_offset.at(i) + 3]; }

double total_energy(const SimModel& m, SimData& d, bool evaluated) {
  if (!evaluated) eval_rhs(m, d, d.t_s, d.y, nullptr);
  const RigidBodyState obj = unpack_rigid_body(d.y.data());
  double E = kinetic_energy(m.object.body, obj) - m.object.body.mass_kg * m.g_W_m_s2.dot(obj.p_W_m);
  for (size_t i = 0; i < m.hand.fingers.size(); ++i) {
    const FingerModel& f = m.hand.fingers[i];
    const Eigen::VectorXd q = finger_q(m, d, static_cast<int>(i)), qd = finger_qd(m, d, static_cast<int>(i));
    E += kinetic_energy(f, d.fingers[i], q, qd) + potential_energy(f, d.fingers[i], q, m.g_W_m_s2) +
         joint_limit_energy(f, m.limits[i], q);
    if (d.contacts[i].active) E += d.contacts[i].elastic_energy_J;
  }
  return E;
}

}  // namespace softgrasp

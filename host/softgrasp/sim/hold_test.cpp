#include "softgrasp/sim/hold_test.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/io/hand_input.hpp"
#include "softgrasp/io/json_reader.hpp"
#include "softgrasp/io/plan_report.hpp"
#include "softgrasp/contact/hertz.hpp"
#include "softgrasp/sim/scenario_input.hpp"
#include "softgrasp/sim/tip_servo.hpp"

namespace softgrasp {

namespace {

JointModel slide(const std::string& name, const Eigen::Vector3d& axis, double q, double m_kg) {
  JointModel j;
  j.name = name;
  j.type = JointType::kPrismatic;
  j.axis = axis;
  j.q_min = q - 0.5;
  j.q_max = q + 0.5;
  j.mass_kg = m_kg;
  j.inertia_kg_m2 = Eigen::Matrix3d::Identity() * (0.4 * m_kg * 1e-4);  // a 1 cm ball
  j.q_home = q;
  return j;
}

// A unit tangent t perpendicular to n (the frame's second axis; o = n x t the third).
Eigen::Vector3d tangent_of(const Eigen::Vector3d& n) {
  const Eigen::Vector3d a = std::fabs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return (a - a.dot(n) * n).normalized();
}

}  // namespace

HoldRig make_hold_rig(const nlohmann::json& doc, const HoldOptions& opt) {
  const JsonReader r(doc, "");
  if (!doc.is_object() || !doc.contains("format") || !doc["format"].is_string() || doc["format"] != kPlanFormat)
    throw InputError("format", std::string("not a plan document (expected format: ") + kPlanFormat +
                                   ", as `softgrasp plan --out` writes)");
  const EvalSetup setup = read_eval_input(eval_input_of(doc));
  if (!setup.object) throw InputError("input.object", "the hold test needs the object (shape, mass, material)");
  HoldRig rig;
  rig.options = opt;
  SimObject so = sim_object_of(*setup.object, "input.object");
  rig.damage = setup.object->damage;
  rig.loads = setup.model.loads;
  if (rig.loads.empty()) throw InputError("input.loads", "the plan has no loads to test");
  rig.hand = setup.hand;
  rig.preload_given = !setup.preload_N.empty();

  const JsonReader cs = r.child("contacts");
  const size_t k = cs.array_size();
  if (k != setup.model.contacts.size()) cs.fail("differs in length from input.contacts");
  try {
    check_hand(rig.hand, k);
  } catch (const std::invalid_argument& e) {
    throw InputError("input.hand", e.what());
  }
  HandModel hand;
  hand.name = "cartesian_tips";
  std::vector<TipServoFinger> servos;
  std::vector<Eigen::VectorXd> q0, qd0;
  const double R = setup.fingertip.radius_m;
  if (!std::isfinite(R)) throw InputError("input.fingertip.radius_m", "the simulator needs a hemispherical tip");
  const double zeta = opt.servo_damping_ratio, m = opt.link_mass_kg;
  auto servo_kp = [&](double k_N_per_m) { return std::isfinite(k_N_per_m) ? k_N_per_m : opt.stiff_servo_N_per_m; };
  for (size_t i = 0; i < k; ++i) {
    const JsonReader c = cs.element(i);
    HoldContact hc;
    hc.p_B_m = c.child("point_m").vector(3);
    hc.n_in_B = c.child("push_dir").unit3();
    hc.mu = c.child("mu").nonnegative();
    hc.penetration_m = c.child("penetration_setpoint_m").nonnegative();
    const double planned = c.child("planned_normal_force_N").nonnegative();
    hc.fn_limit_N = setup.model.contacts[i].frame.fn_max_N;
    hc.finger = rig.hand.finger(i);
    if (rig.preload_given) {
      // The setpoint of the input; its penetration from the same Hertz law the plan's
      // penetration_setpoint_m came from (planner.cpp: hertz_at_force at the planned force).
      hc.setpoint_N = setup.preload_N[i];
      const GraspContact& g = setup.model.contacts[i];
      if (!g.has_hertz)
        throw InputError("input.object.material", "the hold test needs the Hertz law (object and fingertip materials)");
      hc.penetration_m = hertz_at_force(g.hertz, hc.setpoint_N).delta_m;
    } else {
      hc.setpoint_N = planned;
    }
    if (hc.penetration_m >= R) c.child("penetration_setpoint_m").fail("is not below the fingertip radius");
    if (!(hc.penetration_m > 0.0) && hc.setpoint_N > 0.0)
      c.child("penetration_setpoint_m").fail("is 0 for a setpoint force > 0 (a rigid contact? the simulator needs one elastic body)");
    rig.contacts.push_back(hc);
    rig.setpoint_N.push_back(hc.setpoint_N);

    // The contact frame (n, t, o); the tip centre so that the tip penetrates by the setpoint
    // (A.3: delta = R - distance), the base standoff_m behind it along n.
    const Eigen::Vector3d& n = hc.n_in_B;
    const Eigen::Vector3d t = tangent_of(n), o = n.cross(t);
    const Eigen::Vector3d centre = hc.p_B_m - n * (R - hc.penetration_m);
    const Eigen::Vector3d base = centre - n * opt.standoff_m;
    FingerModel f;
    f.name = "tip" + std::to_string(i);
    f.X_world_base = Eigen::Isometry3d::Identity();
    f.X_world_base.translation() = base;
    const Eigen::Vector3d axes[3] = {n, t, o};
    const char* names[3] = {"slide_n", "slide_t", "slide_o"};
    const Eigen::Vector3d q(opt.standoff_m, 0.0, 0.0);
    for (int a = 0; a < 3; ++a) f.joints.push_back(slide(names[a], axes[a], q[a], m));
    f.tip.center_m.setZero();
    f.tip.radius_m = R;
    f.tip.material = setup.fingertip.material;
    hand.fingers.push_back(f);

    TipServoFinger sf;
    sf.r_B_m = hc.p_B_m;
    for (int a = 0; a < 3; ++a) {
      TipServoAxis ax;
      ax.axis_W = axes[a];
      ax.q_ref_m = q[a];
      const double M_a = (3 - a) * m;  // the carriages this joint moves (serial prismatic chain)
      if (a == 0 && hc.finger.control == FingerControl::kForce) {
        // Force source of P0 along n; damping scaled on the contact's normal stiffness 3 P / (2 delta).
        const double kc = hc.penetration_m > 0.0 ? 1.5 * hc.setpoint_N / hc.penetration_m : 0.0;
        ax.f_ff_N = hc.setpoint_N;
        ax.kd_N_s_per_m = 2.0 * zeta * std::sqrt(kc * M_a);
        ax.damp_relative = true;
      } else {
        const double kp = servo_kp(a == 0 ? hc.finger.normal_N_per_m : hc.finger.tangential_N_per_m);
        ax.kp_N_per_m = kp;
        ax.kd_N_s_per_m = 2.0 * zeta * std::sqrt(kp * M_a);
        if (a == 0) ax.q_ref_m += hc.setpoint_N / kp;  // servo deflection under the setpoint force
      }
      sf.axes.push_back(ax);
    }
    servos.push_back(sf);
    q0.push_back(q);
    qd0.push_back(Eigen::VectorXd::Zero(3));
  }
  ContactParams cp;
  cp.relaxation_time_s = opt.relaxation_time_s;
  try {
    rig.model = make_sim_model(hand, so, cp, Eigen::Vector3d::Zero());
  } catch (const std::invalid_argument& e) {
    throw InputError("input.fingertip", e.what());
  }
  for (size_t i = 0; i < k; ++i) rig.model.pairs[i].mu = rig.contacts[i].mu;
  if (opt.predict) {
    try {
      rig.response = make_response_model(setup.model, rig.hand);
    } catch (const std::invalid_argument& e) {
      throw InputError("input.object.material", e.what());
    }
  }
  auto ctl = std::make_shared<TipServoController>(servos);
  rig.settled = make_sim_data(rig.model, ctl);
  rig.settled.settings = tolerance_settings(rig.model, opt.tolerance_m);
  rig.settled.settings.h_max_s = 2e-3;
  set_state(rig.model, rig.settled, RigidBodyState{}, q0, qd0);
  advance_to(rig.model, rig.settled, opt.settle_s);
  rig.held_pose = object_state(rig.model, rig.settled);
  evaluate(rig.model, rig.settled);
  for (size_t i = 0; i < k; ++i) rig.held_points_B.push_back(rig.settled.contacts[i].p_B_m);
  return rig;
}

HoldLoadResult run_hold_load(const HoldRig& rig, const LoadCase& load) {
  const SimModel& m = rig.model;
  const HoldOptions& o = rig.options;
  SimData d = rig.settled;
  reset_peaks(d.diag);
  const size_t k = m.hand.fingers.size();
  std::vector<double> s0(k);
  for (size_t i = 0; i < k; ++i) s0[i] = slip_distance_m(m, d, static_cast<int>(i));
  // The plan's wrench is in the object frame; the rig starts with B = W (identity pose).
  const Eigen::Matrix3d R0 = rig.held_pose.q_WB.toRotationMatrix();
  d.load.force_W_N = R0 * load.w_B.head<3>();
  d.load.torque_W_Nm = R0 * load.w_B.tail<3>();
  d.load.t_start_s = d.t_s;
  d.load.ramp_s = o.ramp_s;
  const double t_end = d.t_s + o.ramp_s + o.hold_s;
  HoldLoadResult res;
  res.label = load.label;
  res.w_B = load.w_B;
  auto measure = [&]() {
    const RigidBodyState s = object_state(m, d);
    res.displacement_m = (s.p_W_m - rig.held_pose.p_W_m).norm();
    res.rotation_rad = rotation_angle_rad(s.q_WB, rig.held_pose.q_WB);
  };
  while (d.t_s < t_end) {
    res.status = advance_to(m, d, std::min(t_end, d.t_s + 0.01));
    if (res.status != IntegrateStatus::kOk) break;
    measure();
    // Far beyond the tolerance the object is gone: stop early.
    if (res.displacement_m > 10.0 * o.held.max_displacement_m + 0.01) break;
    if (res.rotation_rad > 10.0 * o.held.max_rotation_rad + 0.1) break;  // spun away (issue 17, item 7): gone as well
  }
  measure();
  res.steps = d.stats.accepted - rig.settled.stats.accepted;
  evaluate(m, d);
  res.contacts.resize(k);
  bool lost = false;
  for (size_t i = 0; i < k; ++i) {
    HoldContactResult& c = res.contacts[i];
    c.peak_fn_N = d.diag.peak_fn_N[i];
    c.peak_p0_Pa = d.diag.peak_p0_Pa[i];
    c.fn_limit_N = rig.contacts[i].fn_limit_N;
    c.slip_m = slip_distance_m(m, d, static_cast<int>(i)) - s0[i];
    c.lost = !d.contacts[i].active;
    c.within_damage = c.peak_fn_N <= c.fn_limit_N * (1.0 + 1e-9) && c.peak_p0_Pa <= rig.damage.max_pressure_Pa * (1.0 + 1e-9);
    res.within_damage = res.within_damage && c.within_damage;
    res.max_slip_m = std::max(res.max_slip_m, c.slip_m);
    lost = lost || c.lost;
  }
  std::ostringstream why;
  if (res.status != IntegrateStatus::kOk) why << "integration failed: " << to_string(res.status) << "; ";
  if (res.displacement_m > o.held.max_displacement_m) why << "object moved " << res.displacement_m * 1e3 << " mm; ";
  if (res.rotation_rad > o.held.max_rotation_rad) why << "object turned " << res.rotation_rad << " rad; ";
  if (lost) why << "a contact was lost; ";
  if (res.max_slip_m > o.held.max_slip_m) why << "a contact slid " << res.max_slip_m * 1e3 << " mm; ";
  res.reason = why.str();
  if (res.reason.size() >= 2) res.reason.resize(res.reason.size() - 2);
  res.held = res.reason.empty();
  return res;
}

HoldPrediction predict_rig(const HoldRig& rig) {
  HoldPredictionOptions po;
  po.response.held = rig.options.held;
  return predict_hold(rig.response, rig.setpoint_N, rig.loads, po);
}

HoldReport run_hold_test(const HoldRig& rig) {
  HoldReport rep;
  rep.settle_displacement_m = rig.held_pose.p_W_m.norm();
  for (const ContactEval& c : rig.settled.contacts) rep.settled_fn_N.push_back(c.fn_N);
  rep.all_held = true;
  for (const LoadCase& l : rig.loads) {
    rep.loads.push_back(run_hold_load(rig, l));
    rep.steps += rep.loads.back().steps;
    rep.all_held = rep.all_held && rep.loads.back().held;
    rep.all_within_damage = rep.all_within_damage && rep.loads.back().within_damage;
  }
  if (rig.options.predict) {
    rep.predicted = true;
    rep.prediction = predict_rig(rig);
    for (size_t j = 0; j < rep.loads.size() && j < rep.prediction.loads.size(); ++j)
      rep.agree += rep.loads[j].held == rep.prediction.loads[j].response.held ? 1 : 0;
  }
  return rep;
}

nlohmann::json hold_report_json(const HoldRig& rig, const HoldReport& r) {
  using nlohmann::json;
  json j;
  j["format"] = "softgrasp-hold/1";
  j["all_held"] = r.all_held;
  j["all_within_damage"] = r.all_within_damage;
  const HoldOptions& o = rig.options;
  j["options"] = {{"settle_s", o.settle_s}, {"ramp_s", o.ramp_s}, {"hold_s", o.hold_s},
                  {"stiff_servo_N_per_m", o.stiff_servo_N_per_m}, {"max_displacement_m", o.held.max_displacement_m},
                  {"max_rotation_rad", o.held.max_rotation_rad}, {"max_slip_m", o.held.max_slip_m}};
  j["hand"] = hand_schema_json(rig.hand);
  j["setpoints_N"] = rig.setpoint_N;
  j["setpoints_from"] = rig.preload_given ? "input.contacts[].preload_N" : "contacts[].planned_normal_force_N";
  j["settle_displacement_m"] = r.settle_displacement_m;
  j["settled_normal_force_N"] = r.settled_fn_N;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  if (r.predicted) {
    const HoldPrediction& p = r.prediction;
    j["prediction"] = {{"held", p.held},
                       {"all_held", p.all_held},
                       {"agree", r.agree},
                       {"loads", r.loads.size()},
                       {"slip_margin", num(p.slip_margin)},
                       {"slip_margin_load", p.slip_margin_load},
                       {"settled_normal_force_N", [&] {
                          std::vector<double> f;
                          for (const ContactResponse& c : p.unloaded.contacts) f.push_back(c.fn_N);
                          return f;
                        }()},
                       {"peak_normal_force_N", p.peak_fn_N}};
  }
  json loads = json::array();
  for (size_t li = 0; li < r.loads.size(); ++li) {
    const HoldLoadResult& l = r.loads[li];
    json lj;
    lj["label"] = l.label;
    lj["wrench"] = std::vector<double>(l.w_B.data(), l.w_B.data() + 6);
    lj["held"] = l.held;
    lj["within_damage"] = l.within_damage;
    lj["displacement_m"] = l.displacement_m;
    lj["rotation_rad"] = l.rotation_rad;
    lj["max_slip_m"] = l.max_slip_m;
    if (!l.held) lj["reason"] = l.reason;
    json cj = json::array();
    for (const HoldContactResult& c : l.contacts)
      cj.push_back({{"peak_normal_force_N", c.peak_fn_N}, {"peak_pressure_Pa", c.peak_p0_Pa},
                    {"normal_force_limit_N", num(c.fn_limit_N)}, {"slip_m", c.slip_m}, {"lost", c.lost},
                    {"within_damage", c.within_damage}});
    lj["contacts"] = cj;
    if (r.predicted && li < r.prediction.loads.size()) {
      const LoadHoldPrediction& pl = r.prediction.loads[li];
      const LoadResponse& pr = pl.response;
      json pj = {{"held", pr.held},
                 {"stuck", pr.stuck},
                 {"status", to_string(pr.status)},
                 {"displacement_m", pr.displacement_m},
                 {"rotation_rad", pr.rotation_rad},
                 {"max_slip_m", pr.max_slip_m},
                 {"max_friction_use", pr.max_friction_use},
                 {"slip_scale", num(pl.slip_scale)},
                 {"within_damage", pr.within_damage}};
      if (!pr.held) pj["reason"] = pr.reason;
      json pc = json::array();
      for (const ContactResponse& c : pr.contacts)
        pc.push_back({{"normal_force_N", c.fn_N}, {"friction_use", c.friction_use}, {"slip_m", c.slip_m}, {"lost", c.lost}});
      pj["contacts"] = pc;
      lj["predicted"] = pj;
      lj["agree"] = pr.held == l.held;
    }
    loads.push_back(lj);
  }
  j["loads"] = loads;
  return j;
}

std::string hold_report_table(const HoldRig& rig, const HoldReport& r) {
  std::ostringstream s;
  char buf[640];
  const size_t k = rig.contacts.size();
  std::snprintf(buf, sizeof buf, "hold test: %zu loads, %zu Cartesian fingertips, hand %s, setpoints from %s\n",
                r.loads.size(), k, rig.hand.name.c_str(),
                rig.preload_given ? "input.contacts[].preload_N" : "planned_normal_force_N");
  s << buf;
  for (size_t i = 0; i < k; ++i) {
    const HoldContact& c = rig.contacts[i];
    auto stiff = [](double v) {
      char b[32];
      if (std::isfinite(v)) std::snprintf(b, sizeof b, "%.3g", v);
      else std::snprintf(b, sizeof b, "stiff");
      return std::string(b);
    };
    if (c.finger.control == FingerControl::kForce)
      std::snprintf(buf, sizeof buf, "finger %zu   force loop at %.3f N, tangential %s N/m; penetration %.4g mm\n", i,
                    c.setpoint_N, stiff(c.finger.tangential_N_per_m).c_str(), c.penetration_m * 1e3);
    else
      std::snprintf(buf, sizeof buf, "finger %zu   position, setpoint %.3f N, normal %s N/m, tangential %s N/m; penetration %.4g mm\n",
                    i, c.setpoint_N, stiff(c.finger.normal_N_per_m).c_str(), stiff(c.finger.tangential_N_per_m).c_str(),
                    c.penetration_m * 1e3);
    s << buf;
  }
  s << "settled    object moved ";
  std::snprintf(buf, sizeof buf, "%.3f mm; normal forces", r.settle_displacement_m * 1e3);
  s << buf;
  for (double f : r.settled_fn_N) {
    std::snprintf(buf, sizeof buf, " %.3f", f);
    s << buf;
  }
  s << " N\n\n";
  std::snprintf(buf, sizeof buf, "%-22s %-6s %9s %9s %9s %12s %12s  %-8s %-9s %7s %6s  %s\n", "load", "held", "disp_mm",
                "rot_mrad", "slip_mm", "peak_fn_N", "peak_p_kPa", "damage", "predicted", "use", "agree", "reason");
  s << buf;
  for (size_t li = 0; li < r.loads.size(); ++li) {
    const HoldLoadResult& l = r.loads[li];
    double fn = 0, p = 0;
    for (const HoldContactResult& c : l.contacts) {
      fn = std::max(fn, c.peak_fn_N);
      p = std::max(p, c.peak_p0_Pa);
    }
    std::string pred = "-", use = "-", agree = "-";
    if (r.predicted && li < r.prediction.loads.size()) {
      const LoadResponse& pr = r.prediction.loads[li].response;
      pred = pr.held ? "yes" : "NO";
      std::snprintf(buf, sizeof buf, "%.2f", pr.max_friction_use);
      use = buf;
      agree = pr.held == l.held ? "yes" : "NO";
    }
    std::snprintf(buf, sizeof buf, "%-22s %-6s %9.3f %9.2f %9.3f %12.3f %12.1f  %-8s %-9s %7s %6s  %s\n", l.label.c_str(),
                  l.held ? "yes" : "NO", l.displacement_m * 1e3, l.rotation_rad * 1e3, l.max_slip_m * 1e3, fn, p * 1e-3,
                  l.within_damage ? "ok" : "EXCEEDED", pred.c_str(), use.c_str(), agree.c_str(), l.reason.c_str());
    s << buf;
  }
  long held = 0;
  for (const HoldLoadResult& l : r.loads) held += l.held ? 1 : 0;
  std::snprintf(buf, sizeof buf, "\nverdict    %ld of %zu loads held%s; damage limit %s\n", held, r.loads.size(),
                r.all_held ? "" : " (NOT all)", r.all_within_damage ? "respected" : "EXCEEDED");
  s << buf;
  if (r.predicted) {
    std::snprintf(buf, sizeof buf, "predicted  %d of %zu loads held by the compliant response (slip margin %.3g); agrees on %d of %zu\n",
                  r.prediction.held, r.prediction.loads.size(), r.prediction.slip_margin, r.agree, r.loads.size());
    s << buf;
  }
  return s.str();
}

}  // namespace softgrasp

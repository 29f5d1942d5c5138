#include "softgrasp/plant/plant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/io/plan_report.hpp"
#include "softgrasp/sim/hand_presets.hpp"
#include "softgrasp/sim/scenario_input.hpp"
extern "C" {
#include "softgrasp_fw/hand.h"
}

namespace softgrasp::plant {

namespace {

constexpr size_t kMaxLog = 1000;

nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Vector6d wrench_of(const double w[6]) {
  Vector6d v;
  for (int i = 0; i < 6; ++i) v[i] = w[i];
  return v;
}

std::vector<Eigen::VectorXd> home_q(const SimModel& m) {
  std::vector<Eigen::VectorXd> q;
  for (const FingerModel& f : m.hand.fingers) {
    Eigen::VectorXd v(f.dofs());
    for (int j = 0; j < f.dofs(); ++j) v[j] = f.joints[static_cast<size_t>(j)].q_home;
    q.push_back(v);
  }
  return q;
}

/// The wrench on finger f's tip in its sensor frame from the last evaluation (see true_tip_wrench_S).
Vector6d tip_wrench_of_evaluation(const PlantData& d, int finger) {
  const ContactEval& c = d.sim.contacts[static_cast<size_t>(finger)];
  const FingerData& fd = d.sim.fingers[static_cast<size_t>(finger)];
  const Eigen::Matrix3d R_HT = fd.X_world_joint.back().linear();  // sensor frame = tip frame = last link
  Vector6d w;
  w.head<3>() = R_HT.transpose() * c.f_tip_W_N;
  w.tail<3>() = R_HT.transpose() * c.T_tip_W_Nm;
  return w;
}

/// Sets every sensor's wrench from the present state (one simulator evaluation), once per step.
void refresh_wrenches(const PlantModel& m, PlantData& d) {
  if (d.wrench_fresh) return;
  evaluate(m.sim, d.sim);
  for (int f = 0; f < kFingers; ++f) d.ft[static_cast<size_t>(f)]->set_wrench(tip_wrench_of_evaluation(d, f));
  d.wrench_fresh = true;
}

void note(PlantData& d, const std::string& s) {
  if (d.log.size() >= kMaxLog) d.log.erase(d.log.begin());
  d.log.push_back(s);
}

bool all_finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Model
// ---------------------------------------------------------------------------------------------

PlantModel make_plant_model(const nlohmann::json& doc, const PlantOptions& opt) {
  if (!doc.is_object() || !doc.contains("format") || !doc["format"].is_string() || doc["format"] != kPlanFormat)
    throw InputError("format", std::string("not a plan document (expected format: ") + kPlanFormat +
                                   ", as `softgrasp plan --out` writes)");
  const EvalSetup setup = read_eval_input(eval_input_of(doc));
  if (!setup.object) throw InputError("input.object", "the plant needs the object (shape, mass, material)");
  if (!opt.object_p_H_m.allFinite()) throw InputError("--object-position", "must be three finite numbers [m]");
  const Eigen::Vector4d qc = opt.object_q_HO.coeffs();
  if (!qc.allFinite() || !(qc.norm() > 1e-6))
    throw InputError("--object-quat", "must be a non-zero quaternion W X Y Z of finite numbers");
  if (!(opt.fixture.k_N_per_m >= 0) || !(opt.fixture.k_Nm_per_rad >= 0) || !(opt.fixture.damping_ratio >= 0))
    throw InputError("fixture", "stiffnesses and damping ratio must be >= 0");

  PlantModel pm;
  pm.options = opt;
  pm.servo = opt.servo;
  pm.object_name = setup.object->name;
  SimObject so = sim_object_of(*setup.object, "input.object");
  pm.damage_pressure_Pa = setup.object->damage.max_pressure_Pa;
  pm.damage_force_N = setup.object->damage.max_normal_force_N;

  // The hand: the firmware's geometry (hand_presets.cpp checks it against hand_config.c), the
  // plan's fingertip when it names a hemispherical one (the plan's penetrations assume it), and
  // each joint's servo rotor reflected through its gearbox.
  HandModel hand = hand_preset("three_finger_3j");
  const bool plan_tip = std::isfinite(setup.fingertip.radius_m) && setup.fingertip.radius_m > 0;
  for (FingerModel& f : hand.fingers) {
    if (plan_tip) {
      f.tip.radius_m = setup.fingertip.radius_m;
      f.tip.material = setup.fingertip.material;
    }
    for (JointModel& j : f.joints) j.armature = opt.servo.reflected_inertia_kg_m2;
  }
  ContactParams cp;
  cp.relaxation_time_s = opt.contact_relaxation_time_s;
  cp.mu = setup.object->mu.value_or(0.5);
  try {
    pm.sim = make_sim_model(hand, so, cp, Eigen::Vector3d::Zero());
  } catch (const std::invalid_argument& e) {
    throw InputError("input.fingertip", e.what());
  }
  pm.object_start.p_W_m = opt.object_p_H_m;
  pm.object_start.q_WB = opt.object_q_HO.normalized();

  // Servos and sensors exactly as the firmware is configured (hand_config.c): bus IDs, the
  // servo mapping of servo_map.h, the sensors' base IDs.
  sg_hand_config_t cfg;
  sg_hand_default_config(&cfg);
  for (int f = 0; f < kFingers; ++f) {
    for (int j = 0; j < kJoints; ++j) {
      pm.servo_id[f][j] = cfg.finger[f].bus.ids[j];
      pm.joint_map[f][j].sign = cfg.finger[f].servo[j].sign;
      pm.joint_map[f][j].zero_units = cfg.finger[f].servo[j].zero_units;
    }
    pm.ft[f] = default_ft_params(cfg.finger[f].ft.base_id, opt.seed + static_cast<uint64_t>(f));
  }

  // Fixture: critically damped (by default) on the object's mass and its smallest principal
  // inertia (the axis that rings fastest).
  const double mass = pm.sim.object.body.mass_kg;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(pm.sim.object.body.inertia_B_kg_m2);
  const double I_min = es.eigenvalues().minCoeff();
  pm.fixture_k_N_per_m = opt.fixture.k_N_per_m;
  pm.fixture_k_Nm_per_rad = opt.fixture.k_Nm_per_rad;
  pm.fixture_c_N_s_per_m = 2.0 * opt.fixture.damping_ratio * std::sqrt(opt.fixture.k_N_per_m * mass);
  pm.fixture_c_Nm_s_per_rad = 2.0 * opt.fixture.damping_ratio * std::sqrt(opt.fixture.k_Nm_per_rad * I_min);
  return pm;
}

// ---------------------------------------------------------------------------------------------
// Rig wrench
// ---------------------------------------------------------------------------------------------

Vector6d RigWrench::external(double t_s) const {
  double s = 1.0;
  if (load_ramp_s > 0.0) s = std::clamp((t_s - load_t0_s) / load_ramp_s, 0.0, 1.0);
  Vector6d w = load_from + s * (load_to - load_from);
  if (t_s >= push_t0_s && t_s < push_t1_s) w += push;
  return w;
}

Vector6d RigWrench::fixture_wrench(const RigidBodyState& o) const {
  Vector6d w = Vector6d::Zero();
  if (!fixture_on) return w;
  w.head<3>() = -k * (o.p_W_m - anchor.p_W_m) - c * o.v_W_m_s;
  // Rotation error as the rotation vector taking the anchor to the object (small angles: the
  // spring k_rot theta about that axis pulls it back).
  Eigen::Quaterniond dq = o.q_WB * anchor.q_WB.conjugate();
  if (dq.w() < 0) dq.coeffs() *= -1.0;
  const Eigen::AngleAxisd aa(dq);
  w.tail<3>() = -k_rot * aa.angle() * aa.axis() - c_rot * o.w_W_rad_s;
  return w;
}

void RigWrench::compute(double t_s, const RigidBodyState& o, Eigen::Vector3d& F, Eigen::Vector3d& T) {
  const Vector6d w = external(t_s) + fixture_wrench(o);
  F = w.head<3>();
  T = w.tail<3>();
}

// ---------------------------------------------------------------------------------------------
// Data
// ---------------------------------------------------------------------------------------------

PlantData make_plant_data(const PlantModel& m) {
  PlantData d;
  std::vector<std::vector<Ax12Servo*>> servos(kFingers);
  std::vector<std::vector<ServoJointMap>> maps(kFingers);
  for (int f = 0; f < kFingers; ++f) {
    d.bus[f] = std::make_unique<DynamixelBusDevice>(1e6);  // AX-12A factory 1 Mbps (e-manual)
    for (int j = 0; j < kJoints; ++j) {
      servos[f].push_back(&d.bus[f]->add_servo(m.servo_id[f][j], m.servo));
      maps[f].push_back(m.joint_map[f][j]);
    }
    d.ft[f] = std::make_unique<FtSensorDevice>(m.ft[f]);
  }
  d.servos = std::make_shared<ServoController>(servos, maps);
  d.sim = make_sim_data(m.sim, d.servos);
  d.sim.settings.rtol = m.options.rtol;
  d.sim.settings.h_max_s = m.options.h_max_s;
  const std::vector<Eigen::VectorXd> q = home_q(m.sim);
  std::vector<Eigen::VectorXd> qd;
  for (const auto& v : q) qd.push_back(Eigen::VectorXd::Zero(v.size()));
  set_state(m.sim, d.sim, m.object_start, q, qd);
  d.rig = std::make_shared<RigWrench>();
  d.rig->anchor = m.object_start;
  d.rig->k = m.fixture_k_N_per_m;
  d.rig->c = m.fixture_c_N_s_per_m;
  d.rig->k_rot = m.fixture_k_Nm_per_rad;
  d.rig->c_rot = m.fixture_c_Nm_s_per_rad;
  d.sim.object_wrench = d.rig;
  // Power-on: present position where the joint is, goal = present (the servo holds still once
  // its torque is enabled, as the real one does).
  d.servos->update_servos(q, qd, 0.0);
  for (int f = 0; f < kFingers; ++f)
    for (int j = 0; j < kJoints; ++j) {
      Ax12Servo& s = *servos[f][j];
      const uint8_t pos[2] = {s.byte(SG_AX_ADDR_PRESENT_POSITION), s.byte(SG_AX_ADDR_PRESENT_POSITION + 1)};
      s.write(SG_AX_ADDR_GOAL_POSITION, pos, 2);
    }
  d.mark_pose = m.object_start;
  return d;
}

IntegrateStatus plant_step_to(const PlantModel& m, PlantData& d, double t_s) {
  if (!(t_s > d.sim.t_s)) return IntegrateStatus::kOk;
  const double t_prev = d.sim.t_s;
  // The servo registers, the load or the fixture may have changed since the last step: the
  // integrator's first-same-as-last stage was evaluated with the old ones.
  d.sim.ws.fsal_valid = false;
  const IntegrateStatus st = advance_to(m.sim, d.sim, t_s);
  if (st != IntegrateStatus::kOk) {
    ++d.counters.integrator_failures;
    d.sim.ws.h = 0.0;  // restart the step-size control from h_init
  }
  const double dt = d.sim.t_s - t_prev;
  if (!(dt > 0.0)) return st;
  ++d.counters.steps;
  std::vector<Eigen::VectorXd> q, qd;
  for (int f = 0; f < kFingers; ++f) {
    q.push_back(finger_q(m.sim, d.sim, f));
    qd.push_back(finger_qd(m.sim, d.sim, f));
  }
  d.servos->update_servos(q, qd, dt);
  d.wrench_fresh = false;
  const RigidBodyState o = object_state(m.sim, d.sim);
  d.max_displacement_since_mark_m = std::max(d.max_displacement_since_mark_m, (o.p_W_m - d.mark_pose.p_W_m).norm());
  d.max_rotation_since_mark_rad = std::max(d.max_rotation_since_mark_rad, rotation_angle_rad(d.mark_pose.q_WB, o.q_WB));
  d.max_displacement_m = std::max(d.max_displacement_m, (o.p_W_m - m.object_start.p_W_m).norm());
  for (int f = 0; f < kFingers; ++f) {
    d.peak_fn_run_N[f] = std::max(d.peak_fn_run_N[f], d.sim.diag.peak_fn_N[static_cast<size_t>(f)]);
    d.peak_p0_run_Pa[f] = std::max(d.peak_p0_run_Pa[f], d.sim.diag.peak_p0_Pa[static_cast<size_t>(f)]);
  }
  return st;
}

std::vector<TimedReply> plant_servo_bytes(const PlantModel&, PlantData& d, int bus, const uint8_t* bytes, size_t n,
                                          double t_s, int64_t wall_us, int64_t mono_us) {
  if (bus < 0 || bus >= kFingers) throw std::invalid_argument("plant_servo_bytes: no servo bus " + std::to_string(bus));
  DynamixelBusDevice& b = *d.bus[static_cast<size_t>(bus)];
  b.feed(bytes, n, t_s);
  const uint64_t sw = b.counters().sync_writes;
  for (uint64_t k = d.sync_writes_seen[bus]; k < sw; ++k) {
    d.latency.on_sync_write(bus, wall_us);
    d.loop.on_sync_write(bus, mono_us);
  }
  d.sync_writes_seen[bus] = sw;
  return b.take_replies();
}

void plant_can_frame(const PlantModel& m, PlantData& d, const CanFrame& f, int64_t wall_us, int64_t mono_us,
                     std::vector<CanFrame>& out) {
  ++d.counters.can_rx;
  d.bus_load.on_frame(mono_us, f.dlc);
  if (f.id == SG_ID_COMMAND && f.dlc == SG_DLC_COMMAND) d.latency.on_command_frame(wall_us);
  // A data request (opcode 0, DLC 0) of one of our sensors: its answer reads the wrench now.
  for (int s = 0; s < kFingers; ++s)
    if (f.id == sg_ft_id(d.ft[static_cast<size_t>(s)]->base_id(), SG_FT_OP_DATA_A) && f.dlc == 0) refresh_wrenches(m, d);
  const size_t before = out.size();
  for (int s = 0; s < kFingers; ++s) d.ft[static_cast<size_t>(s)]->on_frame(f, out);
  for (size_t i = before; i < out.size(); ++i) {
    d.bus_load.on_frame(mono_us, out[i].dlc);
    ++d.counters.can_tx;
  }
}

void plant_setpoints(PlantData& d, int64_t utime_us, int64_t wall_us) {
  ++d.counters.setpoints;
  d.latency.on_setpoints(utime_us, wall_us);
}

CommandResult plant_command(const PlantModel& m, PlantData& d, const softgrasp::plant_command_t& c, double t_s,
                            std::string* why) {
  auto refuse = [&](const std::string& s) {
    ++d.counters.bad_commands;
    if (why) *why = s;
    note(d, "refused " + c.kind + ": " + s);
    return CommandResult::kRefused;
  };
  const std::string& k = c.kind;
  RigWrench& rig = *d.rig;
  if (k == "load" || k == "clear_load") {
    if (!std::isfinite(c.ramp_s) || c.ramp_s < 0) return refuse("ramp_s must be a finite number >= 0");
    if (k == "load" && !all_finite(c.wrench, 6)) return refuse("wrench must be six finite numbers");
    // From the load in force now (mid-ramp included) to the new one.
    Vector6d now = rig.load_from + (rig.load_ramp_s > 0 ? std::clamp((t_s - rig.load_t0_s) / rig.load_ramp_s, 0.0, 1.0) : 1.0) *
                                       (rig.load_to - rig.load_from);
    rig.load_from = now;
    rig.load_to = k == "load" ? wrench_of(c.wrench) : Vector6d::Zero();
    rig.load_t0_s = t_s;
    rig.load_ramp_s = c.ramp_s;
  } else if (k == "push") {
    if (!all_finite(c.wrench, 6)) return refuse("wrench must be six finite numbers");
    if (!std::isfinite(c.duration_s) || c.duration_s <= 0) return refuse("duration_s must be a finite number > 0");
    rig.push = wrench_of(c.wrench);
    rig.push_t0_s = t_s;
    rig.push_t1_s = t_s + c.duration_s;
  } else if (k == "fixture") {
    if (!std::isfinite(c.value)) return refuse("value must be 0 or 1");
    rig.fixture_on = c.value != 0.0;
    rig.anchor = m.object_start;
  } else if (k == "mark") {
    d.mark_pose = object_state(m.sim, d.sim);
    d.mark_pose.v_W_m_s.setZero();
    d.mark_pose.w_W_rad_s.setZero();
    reset_peaks(d.sim.diag);
    d.max_displacement_since_mark_m = 0;
    d.max_rotation_since_mark_rad = 0;
  } else if (k == "ft_silent") {
    if (c.target < 0 || c.target >= kFingers) return refuse("target must be a finger index 0..2");
    if (!std::isfinite(c.value)) return refuse("value must be 0 or 1");
    d.ft_silent[static_cast<size_t>(c.target)] = c.value != 0.0;
    d.ft[static_cast<size_t>(c.target)]->set_silent(c.value != 0.0);
  } else if (k == "servo_overload") {
    if (!std::isfinite(c.value)) return refuse("value must be 0 or 1");
    Ax12Servo* s = nullptr;
    for (int f = 0; f < kFingers && !s; ++f)
      if (c.target >= 0 && c.target <= 253) s = d.bus[static_cast<size_t>(f)]->servo(static_cast<uint8_t>(c.target));
    if (!s) return refuse("no servo with Dynamixel ID " + std::to_string(c.target) + " (IDs 1..9)");
    s->force_overload(c.value != 0.0);
  } else if (k == "quit") {
    note(d, "quit at t = " + std::to_string(t_s) + " s" + (c.note.empty() ? "" : ": " + c.note));
    ++d.counters.commands;
    return CommandResult::kQuit;
  } else {
    return refuse("unknown kind '" + k +
                  "' (known: load, clear_load, push, fixture, mark, ft_silent, servo_overload, quit)");
  }
  ++d.counters.commands;
  note(d, k + " at t = " + std::to_string(t_s) + " s" + (c.note.empty() ? "" : ": " + c.note));
  return CommandResult::kDone;
}

// ---------------------------------------------------------------------------------------------
// Outputs
// ---------------------------------------------------------------------------------------------

Vector6d true_tip_wrench_S(const PlantModel& m, PlantData& d, int finger) {
  if (finger < 0 || finger >= kFingers) throw std::invalid_argument("true_tip_wrench_S: no finger " + std::to_string(finger));
  evaluate(m.sim, d.sim);
  return tip_wrench_of_evaluation(d, finger);
}

Eigen::Vector3d tip_position_H(const PlantModel& m, PlantData& d, int finger) {
  if (finger < 0 || finger >= kFingers) throw std::invalid_argument("tip_position_H: no finger " + std::to_string(finger));
  FingerData& fd = d.sim.fingers[static_cast<size_t>(finger)];
  forward_kinematics(m.sim.hand.fingers[static_cast<size_t>(finger)], fd, finger_q(m.sim, d.sim, finger));
  return fd.p_world_tip_m;
}

void fill_plant_state(const PlantModel& m, PlantData& d, softgrasp::plant_state_t& s, int64_t utime_us) {
  evaluate(m.sim, d.sim);
  const RigidBodyState o = object_state(m.sim, d.sim);
  s.utime = utime_us;
  s.t_s = d.sim.t_s;
  for (int i = 0; i < 3; ++i) {
    s.object_p_H_m[i] = o.p_W_m[i];
    s.displacement_m[i] = o.p_W_m[i] - d.mark_pose.p_W_m[i];
  }
  s.object_q_HO[0] = o.q_WB.w();
  s.object_q_HO[1] = o.q_WB.x();
  s.object_q_HO[2] = o.q_WB.y();
  s.object_q_HO[3] = o.q_WB.z();
  s.rotation_rad = rotation_angle_rad(d.mark_pose.q_WB, o.q_WB);
  s.fixture = d.rig->fixture_on;
  const Vector6d load = d.rig->external(d.sim.t_s);
  for (int i = 0; i < 6; ++i) s.load[i] = load[i];
  for (int f = 0; f < kFingers; ++f) {
    const ContactEval& c = d.sim.contacts[static_cast<size_t>(f)];
    s.contact_active[f] = c.active;
    s.contact_slipping[f] = c.active && c.slipping;
    s.normal_force_N[f] = c.active ? c.fn_N : 0.0;
    s.tangential_force_N[f] = c.active ? c.ft_tip_W_N.norm() : 0.0;
    s.peak_normal_force_N[f] = d.sim.diag.peak_fn_N[static_cast<size_t>(f)];
    s.peak_pressure_Pa[f] = d.sim.diag.peak_p0_Pa[static_cast<size_t>(f)];
    const Eigen::VectorXd q = finger_q(m.sim, d.sim, f);
    for (int j = 0; j < kJoints; ++j) {
      s.q_rad[f][j] = q[j];
      s.servo_error[f][j] = static_cast<int16_t>(d.servos->servos()[static_cast<size_t>(f)][static_cast<size_t>(j)]->status_error());
    }
    s.ft_silent[f] = d.ft_silent[static_cast<size_t>(f)];
  }
  s.damage_pressure_Pa = m.damage_pressure_Pa;
}

nlohmann::json plant_report_json(const PlantModel& m, PlantData& d, int64_t mono_now_us) {
  using nlohmann::json;
  d.bus_load.advance(mono_now_us);
  evaluate(m.sim, d.sim);
  const RigidBodyState o = object_state(m.sim, d.sim);
  json j;
  j["format"] = "softgrasp-plant-report/1";
  j["t_s"] = d.sim.t_s;
  j["object_name"] = m.object_name;

  json lat = histogram_json(d.latency.latency_us());
  lat["messages"] = d.latency.messages();
  lat["dropped"] = d.latency.dropped();
  json per_bus = json::array();
  for (int b = 0; b < kFingers; ++b) {
    json pb = histogram_json(d.loop.period_us(b));
    pb["jitter"] = d.loop.period_us(b).percentile(99) - d.loop.period_us(b).percentile(1);
    pb["sync_writes"] = d.loop.sync_writes(b);
    per_bus.push_back(pb);
  }
  json all = histogram_json(d.loop.all_us());
  all["jitter"] = d.loop.all_us().percentile(99) - d.loop.all_us().percentile(1);
  json load{{"mean_percent", d.bus_load.mean_percent()},
            {"max_percent", d.bus_load.max_percent()},
            {"windows", d.bus_load.windows_percent().size()},
            {"frames", d.bus_load.frames()},
            {"bits", d.bus_load.bits()}};
  j["timing"] = {{"latency_us", lat}, {"loop_period_us", {{"all", all}, {"per_bus", per_bus}}}, {"can_bus_load", load}};

  uint64_t packets = 0, bad = 0, bytes = 0, sync = 0, replies = 0, ft_req = 0, ft_data = 0, ft_ignored = 0;
  for (int f = 0; f < kFingers; ++f) {
    const DynamixelBusCounters& c = d.bus[static_cast<size_t>(f)]->counters();
    packets += c.packets;
    bad += c.bad_packets;
    bytes += c.bytes;
    sync += c.sync_writes;
    replies += c.replies;
    const FtSensorCounters& fc = d.ft[static_cast<size_t>(f)]->counters();
    ft_req += fc.requests;
    ft_data += fc.data_requests;
    ft_ignored += fc.ignored;
  }
  j["counters"] = {{"servo_packets", packets},       {"servo_bad_packets", bad},
                   {"servo_bytes", bytes},           {"servo_sync_writes", sync},
                   {"servo_replies", replies},       {"can_frames_rx", d.counters.can_rx},
                   {"can_frames_tx", d.counters.can_tx}, {"ft_requests", ft_req},
                   {"ft_data_requests", ft_data},    {"ft_ignored", ft_ignored},
                   {"setpoints", d.counters.setpoints}, {"plant_commands", d.counters.commands},
                   {"plant_commands_refused", d.counters.bad_commands}, {"steps", d.counters.steps},
                   {"integrator_failures", d.counters.integrator_failures}};
  j["integrator"] = {{"accepted", d.sim.stats.accepted}, {"rejected", d.sim.stats.rejected},
                     {"rhs_evals", d.sim.stats.rhs_evals}, {"h_min_used_s", d.sim.stats.h_min_used_s}};

  json contacts = json::array();
  for (int f = 0; f < kFingers; ++f) {
    const ContactEval& c = d.sim.contacts[static_cast<size_t>(f)];
    contacts.push_back({{"peak_normal_force_N", d.peak_fn_run_N[f]},
                        {"peak_pressure_Pa", d.peak_p0_run_Pa[f]},
                        {"peak_normal_force_since_mark_N", d.sim.diag.peak_fn_N[static_cast<size_t>(f)]},
                        {"peak_pressure_since_mark_Pa", d.sim.diag.peak_p0_Pa[static_cast<size_t>(f)]},
                        {"active", c.active},
                        {"normal_force_N", c.active ? c.fn_N : 0.0}});
  }
  j["contacts"] = contacts;
  j["damage"] = {{"max_pressure_Pa", finite_or_null(m.damage_pressure_Pa)},
                 {"max_normal_force_N", finite_or_null(m.damage_force_N)}};
  j["max_penetration_m"] = d.sim.diag.max_penetration_m;
  const Eigen::Vector3d disp = o.p_W_m - d.mark_pose.p_W_m;
  j["object"] = {{"position_H_m", vec_json(o.p_W_m)},
                 {"quat_HO", {o.q_WB.w(), o.q_WB.x(), o.q_WB.y(), o.q_WB.z()}},
                 {"displacement_m", vec_json(disp)},
                 {"displacement_norm_m", disp.norm()},
                 {"rotation_rad", rotation_angle_rad(d.mark_pose.q_WB, o.q_WB)},
                 {"max_displacement_since_mark_m", d.max_displacement_since_mark_m},
                 {"max_rotation_since_mark_rad", d.max_rotation_since_mark_rad},
                 {"max_displacement_from_start_m", d.max_displacement_m},
                 {"fixture", d.rig->fixture_on}};
  json tips = json::array(), qs = json::array(), errs = json::array();
  for (int f = 0; f < kFingers; ++f) {
    tips.push_back(vec_json(tip_position_H(m, d, f)));
    const Eigen::VectorXd q = finger_q(m.sim, d.sim, f);
    qs.push_back({q[0], q[1], q[2]});
    json e = json::array();
    for (int jj = 0; jj < kJoints; ++jj) e.push_back(d.servos->servos()[static_cast<size_t>(f)][static_cast<size_t>(jj)]->status_error());
    errs.push_back(e);
  }
  j["fingertips_H_m"] = tips;
  j["q_rad"] = qs;
  j["servo_error"] = errs;
  j["log"] = d.log;
  return j;
}

}  // namespace softgrasp::plant

#include "softgrasp/sim/scenario_input.hpp"

#include <cmath>

#include "softgrasp/common/error.hpp"
#include "softgrasp/common/strfmt.hpp"
#include "softgrasp/grasp/grasp_object.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/io/json_reader.hpp"
#include "softgrasp/sim/hand_input.hpp"

namespace softgrasp {

namespace {

// Bounds on what the simulator accepts, far beyond any hand and object it models (the
// proposal's: links of 0.2 m, gains of 1..10 N/m): a value past them (position_m: 1e99,
// kd_grasp: 1.2e29) only made the integrator fail, exit 3 (issue 17, item 11).
constexpr double kMaxPosition_m = 10.0, kMaxSpeed_m_s = 100.0, kMaxRate_rad_s = 1e4, kMaxAngle_rad = 1e3;
constexpr double kMaxGain = 1e7;         // N/m or N s/m
constexpr double kMaxGravity_m_s2 = 1e3;
constexpr double kMaxDuration_s = 3600.0;

Eigen::Vector3d read_gain(const JsonReader& r) {
  if (r.node().is_number()) {
    const double g = r.nonnegative();
    if (g > kMaxGain) r.fail("above " + std::to_string(static_cast<long long>(kMaxGain)) + ": no hand has such a gain");
    return Eigen::Vector3d::Constant(g);
  }
  const Eigen::Vector3d v = r.vector(3);
  for (int i = 0; i < 3; ++i) {
    if (v[i] < 0.0) r.element(i).fail("gain must be >= 0");
    if (v[i] > kMaxGain) r.element(i).fail("above " + std::to_string(static_cast<long long>(kMaxGain)) + ": no hand has such a gain");
  }
  return v;
}

/// r[key] as 3 numbers, each within +-max (`what` names the quantity), else dflt.
Eigen::Vector3d vec3_or(const JsonReader& r, const char* key, const Eigen::Vector3d& dflt, double max, const char* what) {
  if (!r.has(key)) return dflt;
  const JsonReader c = r.child(key);
  const Eigen::Vector3d v = c.vector(3);
  for (int i = 0; i < 3; ++i)
    if (std::fabs(v[i]) > max) c.element(i).fail(std::string("beyond +-") + strfmt("%g", max) + " " + what);
  return v;
}

Eigen::Quaterniond quat_of_rpy(const Eigen::Vector3d& rpy) {
  return Eigen::Quaterniond(rotation_from_rpy(rpy)).normalized();
}

}  // namespace

void ray_contact(const Superquadric& shape, const Eigen::Vector3d& dir_B, Eigen::Vector3d& p, Eigen::Vector3d& n_in) {
  const Eigen::Vector3d d = dir_B.normalized();
  // F(t d) = t^(2/e1) F(d) for the superquadric's inside-outside function: F = 1 at t = F(d)^(-e1/2).
  const double t = std::pow(inside_outside(shape, d), -0.5 * shape.e1);
  p = t * d;
  n_in = -surface_point_at(shape, p).n_B;
}

void ray_contact(const Surface& surface, const Eigen::Vector3d& dir_B, Eigen::Vector3d& p, Eigen::Vector3d& n_in) {
  if (const Superquadric* sq = surface.superquadric()) {
    ray_contact(*sq, dir_B, p, n_in);
    return;
  }
  const Eigen::Vector3d d = dir_B.normalized();
  double lo = 0.0, hi = 2.0 * surface.extent_m();  // inside at the origin, outside beyond the extent
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (surface.closest(mid * d).signed_distance_m < 0.0 ? lo : hi) = mid;
  }
  p = 0.5 * (lo + hi) * d;
  n_in = -surface.point_at(p).n_B;
}

SimObject sim_object_of(const GraspObject& o, const std::string& path) {
  SimObject s;
  s.name = o.name;
  s.shape = o.shape;
  s.surface = o.surface;  // mesh or composite (null: the superquadric `shape`)
  if (!o.mass_kg) throw InputError(path + ".mass_kg", "the simulator needs the object's mass (mass_kg or density_kg_m3)");
  if (!o.material) throw InputError(path + ".material", "the simulator needs the object's material ({E_Pa, nu} or {G_Pa, nu})");
  s.material = *o.material;
  // About the object frame's origin, which the readers put at the solid's centroid (mesh,
  // composite) or is the superquadric's centre: the rigid body's centre of mass.
  s.body = make_rigid_body(*o.mass_kg, o.surface ? o.surface->inertia_kg_m2(*o.mass_kg) : inertia_kg_m2(o.shape, *o.mass_kg));
  return s;
}

Scenario read_scenario(const nlohmann::json& doc, const std::string& base_dir) {
  const JsonReader r(doc, "");
  r.expect_object({"hand", "fingertip", "object", "initial", "target", "contact", "controller", "gravity_m_s2",
                   "duration_s", "output_dt_s", "integrator", "name"});
  Scenario sc;

  // Hand: preset / inline description (S1's reader) / a separate file.
  const JsonReader hr = r.child("hand");
  HandModel hand;
  if (hr.node().is_object() && hr.has("file")) {
    hr.expect_object({"file"});
    std::string path = hr.child("file").string();
    if (!path.empty() && path[0] != '/' && !base_dir.empty()) path = base_dir + "/" + path;
    hand = read_hand(load_document(path));
  } else {
    hand = read_hand(nlohmann::json{{"hand", hr.node()}});
  }
  sc.hand_name = hand.name;
  if (r.has("fingertip")) {
    Fingertip tip;
    std::string name;
    read_fingertip_spec(r.child("fingertip").node(), "fingertip", tip, name);
    if (!std::isfinite(tip.radius_m)) throw InputError("fingertip.radius_m", "the simulator needs a hemispherical tip (finite radius)");
    for (FingerModel& f : hand.fingers) {
      f.tip.radius_m = tip.radius_m;
      f.tip.material = tip.material;
    }
  }
  const size_t k = hand.fingers.size();

  const GraspObject obj = read_object_spec(r.child("object").node(), "object");
  SimObject so = sim_object_of(obj, "object");
  sc.object_name = so.name;

  ContactParams cp;
  if (obj.mu) cp.mu = *obj.mu;
  if (r.has("contact")) {
    const JsonReader c = r.child("contact");
    c.expect_object({"mu", "relaxation_time_s", "torsion_viscosity"});
    if (c.has("mu")) cp.mu = c.child("mu").nonnegative();
    if (c.has("relaxation_time_s")) cp.relaxation_time_s = c.child("relaxation_time_s").nonnegative();
    if (c.has("torsion_viscosity")) cp.torsion_viscosity = c.child("torsion_viscosity").nonnegative();
  } else {
    cp.relaxation_time_s = 2e-3;
  }
  const Eigen::Vector3d g = vec3_or(r, "gravity_m_s2", Eigen::Vector3d::Zero(), kMaxGravity_m_s2, "m/s^2");
  try {
    sc.model = make_sim_model(hand, so, cp, g);
  } catch (const std::invalid_argument& e) {
    throw InputError("fingertip", e.what());
  }

  // Initial state.
  for (const FingerModel& f : sc.model.hand.fingers) {
    Eigen::VectorXd q(f.dofs());
    for (int j = 0; j < f.dofs(); ++j) q[j] = f.joints[j].q_home;
    sc.q0.push_back(q);
    sc.qd0.push_back(Eigen::VectorXd::Zero(f.dofs()));
  }
  if (r.has("initial")) {
    const JsonReader in = r.child("initial");
    in.expect_object({"object", "q"});
    if (in.has("object")) {
      const JsonReader o = in.child("object");
      o.expect_object({"position_m", "rpy_rad", "velocity_m_s", "angular_velocity_rad_s"});
      sc.initial_object.p_W_m = vec3_or(o, "position_m", Eigen::Vector3d::Zero(), kMaxPosition_m, "m (the simulated hand reaches under a metre)");
      sc.initial_object.q_WB = quat_of_rpy(vec3_or(o, "rpy_rad", Eigen::Vector3d::Zero(), kMaxAngle_rad, "rad"));
      sc.initial_object.v_W_m_s = vec3_or(o, "velocity_m_s", Eigen::Vector3d::Zero(), kMaxSpeed_m_s, "m/s");
      sc.initial_object.w_W_rad_s = vec3_or(o, "angular_velocity_rad_s", Eigen::Vector3d::Zero(), kMaxRate_rad_s, "rad/s");
    }
    if (in.has("q")) {
      const JsonReader qr = in.child("q");
      if (qr.array_size() != k) qr.fail("expected one joint vector per finger (" + std::to_string(k) + ")");
      for (size_t i = 0; i < k; ++i) {
        const FingerModel& f = sc.model.hand.fingers[i];
        const JsonReader qi = qr.element(i);
        sc.q0[i] = qi.vector(f.dofs());
        for (int j = 0; j < f.dofs(); ++j)
          if (sc.q0[i][j] < f.joints[j].q_min || sc.q0[i][j] > f.joints[j].q_max)
            qi.element(j).fail("outside the joint's limits [" + std::to_string(f.joints[j].q_min) + ", " +
                               std::to_string(f.joints[j].q_max) + "]");
      }
    }
  }

  // Controller (A.9-A.13).
  GripControllerParams& gp = sc.grip;
  if (r.has("target")) {
    const JsonReader t = r.child("target");
    t.expect_object({"position_m", "rpy_rad"});
    gp.target_p_W_m = vec3_or(t, "position_m", Eigen::Vector3d::Zero(), kMaxPosition_m, "m (the simulated hand reaches under a metre)");
    gp.target_q_WB = quat_of_rpy(vec3_or(t, "rpy_rad", Eigen::Vector3d::Zero(), kMaxAngle_rad, "rad"));
  }
  std::vector<Eigen::Vector3d> pts(k), nrm(k);
  bool have_contacts = false;
  if (r.has("controller")) {
    const JsonReader c = r.child("controller");
    c.expect_object({"type", "penetration_m", "kp_grasp", "kd_grasp", "kp_pos", "kd_pos", "engage", "contacts"});
    if (c.has("type") && c.child("type").string() != "grip")
      c.child("type").fail("unknown controller (expected grip: the proposal's A.9-A.13)");
    if (c.has("penetration_m")) gp.penetration_m = c.child("penetration_m").nonnegative();
    if (c.has("kp_grasp")) gp.kp_grasp = read_gain(c.child("kp_grasp"));
    if (c.has("kd_grasp")) gp.kd_grasp = read_gain(c.child("kd_grasp"));
    if (c.has("kp_pos")) gp.kp_pos = read_gain(c.child("kp_pos"));
    if (c.has("kd_pos")) gp.kd_pos = read_gain(c.child("kd_pos"));
    if (c.has("engage")) {
      const JsonReader e = c.child("engage");
      e.expect_object({"gain_per_m", "radius_m", "on", "latch", "latch_normal", "latch_position", "penetration_approach_m"});
      if (e.has("latch")) gp.latch_contact = e.child("latch").boolean();
      if (e.has("latch_normal")) gp.latch_normal = e.child("latch_normal").boolean();
      if (e.has("latch_position")) gp.latch_position = e.child("latch_position").boolean();
      if (e.has("penetration_approach_m")) gp.penetration_approach_m = e.child("penetration_approach_m").nonnegative();
      if (e.has("on")) {
        const std::string on = e.child("on").string();
        if (on == "surface") gp.engage_on_surface = true;
        else if (on != "nominal_point") e.child("on").fail("expected nominal_point or surface");
      }
      if (e.has("gain_per_m")) gp.engage_gain_per_m = e.child("gain_per_m").positive();
      if (e.has("radius_m")) gp.engage_radius_m = e.child("radius_m").positive();
    }
    if (c.has("contacts")) {
      const JsonReader cs = c.child("contacts");
      if (cs.array_size() != k) cs.fail("expected one nominal contact per finger (" + std::to_string(k) + ")");
      for (size_t i = 0; i < k; ++i) {
        const JsonReader ci = cs.element(i);
        ci.expect_object({"point_m", "surface"});
        if (ci.has("point_m") == ci.has("surface")) ci.fail("give exactly one of point_m (object frame) and surface [u, v]");
        if (ci.has("surface")) {
          const Eigen::VectorXd uv = ci.child("surface").vector(2);
          if (so.surface)
            ci.child("surface").fail("surface coordinates [eta, omega] need a superquadric object: give point_m");
          const SurfacePoint sp = surface_point(so.shape, uv[0], uv[1]);
          pts[i] = sp.p_B_m;
          nrm[i] = -sp.n_B;
        } else {
          const Eigen::Vector3d p = ci.child("point_m").vector(3);
          if (p.norm() == 0.0) ci.child("point_m").fail("the object's centre is not a surface point");
          if (so.surface) ray_contact(*so.surface, p, pts[i], nrm[i]);
          else ray_contact(so.shape, p, pts[i], nrm[i]);  // projected radially onto the surface
        }
      }
      have_contacts = true;
    }
  }
  if (!have_contacts) {
    const Eigen::Matrix3d Rt = gp.target_q_WB.toRotationMatrix();
    for (size_t i = 0; i < k; ++i) {
      const Eigen::Vector3d dir_W = sc.model.hand.fingers[i].X_world_base.translation() - gp.target_p_W_m;
      if (dir_W.norm() == 0.0)
        throw InputError("controller.contacts", "finger '" + sc.model.hand.fingers[i].name +
                                                    "' has its base at the target: give the nominal contacts");
      if (so.surface) ray_contact(*so.surface, Rt.transpose() * dir_W, pts[i], nrm[i]);
      else ray_contact(so.shape, Rt.transpose() * dir_W, pts[i], nrm[i]);
    }
  }
  gp.shape = so.shape;
  gp.surface = so.surface;
  if (gp.latch_contact && !gp.engage_on_surface)
    throw InputError("controller.engage.latch", "the contact latch needs on: surface");
  gp.r_B_m = pts;
  gp.n_in_B = nrm;
  gp.tip_radius_m.clear();
  for (const FingerModel& f : sc.model.hand.fingers) gp.tip_radius_m.push_back(f.tip.radius_m);

  if (r.has("duration_s")) sc.duration_s = r.child("duration_s").positive();
  if (sc.duration_s > kMaxDuration_s) r.child("duration_s").fail("longer than an hour of simulated time: split the run");
  if (r.has("output_dt_s")) sc.output_dt_s = r.child("output_dt_s").positive();
  if (sc.duration_s / sc.output_dt_s > 1e7) r.child("output_dt_s").fail("more than 1e7 output rows: use a larger output_dt_s");
  sc.integrator = tolerance_settings(sc.model, sc.tolerance_m);
  if (r.has("integrator")) {
    const JsonReader in = r.child("integrator");
    in.expect_object({"method", "tolerance_m", "rtol", "max_step_s", "dt_s"});
    if (in.has("tolerance_m") && in.has("rtol"))
      in.child("rtol").fail("give tolerance_m (a position error per step, m) or rtol, not both");
    if (in.has("tolerance_m")) {
      sc.tolerance_m = in.child("tolerance_m").number();
      const std::string why = tolerance_problem(sc.tolerance_m);
      if (!why.empty()) in.child("tolerance_m").fail(why);
      sc.integrator = tolerance_settings(sc.model, sc.tolerance_m);
    }
    if (in.has("method")) {
      const std::string m = in.child("method").string();
      if (m == "adaptive") sc.integrator.method = IntegratorMethod::kDormandPrince45;
      else if (m == "fixed") sc.integrator.method = IntegratorMethod::kRk4Fixed;
      else in.child("method").fail("unknown method '" + m + "' (expected adaptive or fixed)");
    }
    if (in.has("rtol")) {
      // rtol alone: the relative control of before, with default_atol (no stated accuracy).
      sc.tolerance_m = 0.0;
      sc.integrator.atol = default_atol(sc.model);
      sc.integrator.rtol = in.child("rtol").positive();
      if (sc.integrator.rtol > 0.1) in.child("rtol").fail("rtol above 0.1 is no error control");
    }
    if (in.has("max_step_s")) sc.integrator.h_max_s = in.child("max_step_s").positive();
    if (in.has("dt_s")) sc.integrator.fixed_dt_s = in.child("dt_s").positive();
  }
  return sc;
}

}  // namespace softgrasp

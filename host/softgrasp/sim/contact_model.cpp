#include "softgrasp/sim/contact_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "softgrasp/contact/tangential.hpp"

namespace softgrasp {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kHuge = 1e300;  // the use of a force against a zero limit (a vanishing normal force)

// Tracks the closest point from the previous one (the contact moves little between
// evaluations): Newton on the stationarity of |q - p(u, v)|^2 / 2 over the surface coordinates,
// gradient -J^T r (J = dp/d(u, v), r = q - p) and Hessian J^T J + d J^T dn/d(u, v) (r = d n at the
// solution; Weingarten: n . p_ij = -n_j . p_i). Quadratic, 2-3 iterations. Returns false when
// the chart is degenerate there (poles) or it does not settle; the caller then asks the
// analysis core's certified global closest_point.
// What the tracking needs of the surface at (u, v) = (eta, omega): position, outward normal and
// their first derivatives (no curvatures).
struct TrackPoint {
  Eigen::Vector3d p_B_m, n_B;
  Eigen::Matrix<double, 3, 2> dp_duv, dn_duv;
};

// For an ellipsoid (e1 = e2 = 1) in closed form, which is the analysis core's surface_point
// without its general-exponent powers and curvature computation (the tracker runs at every
// right-hand-side evaluation): p = (a ce cw, b ce sw, c se), N = (ce cw / a, ce sw / b, se / c)
// (the gradient direction of F), n = N / |N|, dn = (I - n n^T) dN / |N|. Otherwise surface_point.
TrackPoint track_point(const Superquadric& shape, double u, double v) {
  TrackPoint t;
  if (shape.e1 == 1.0 && shape.e2 == 1.0) {
    const double eta = std::clamp(u, -0.5 * kPi, 0.5 * kPi);
    const double se = std::sin(eta), ce = std::cos(eta), sw = std::sin(v), cw = std::cos(v);
    const double a = shape.semi_axes_m.x(), b = shape.semi_axes_m.y(), c = shape.semi_axes_m.z();
    t.p_B_m << a * ce * cw, b * ce * sw, c * se;
    t.dp_duv << -a * se * cw, -a * ce * sw,  //
        -b * se * sw, b * ce * cw,           //
        c * ce, 0.0;
    const Eigen::Vector3d N(ce * cw / a, ce * sw / b, se / c);
    Eigen::Matrix<double, 3, 2> dN;
    dN << -se * cw / a, -ce * sw / a,  //
        -se * sw / b, ce * cw / b,     //
        ce / c, 0.0;
    const double inv = 1.0 / N.norm();
    t.n_B = N * inv;
    t.dn_duv = inv * (dN - t.n_B * (t.n_B.transpose() * dN));
    return t;
  }
  const SurfacePoint sp = surface_point(shape, u, v);
  t.p_B_m = sp.p_B_m;
  t.n_B = sp.n_B;
  t.dp_duv = sp.dp_duv;
  t.dn_duv = sp.dn_duv;
  return t;
}

bool track_closest_point(const Superquadric& shape, const Eigen::Vector3d& q, Eigen::Vector2d uv, ClosestPoint& out) {
  const double scale = shape.semi_axes_m.minCoeff();
  for (int it = 0; it < 6; ++it) {
    const TrackPoint sp = track_point(shape, uv[0], uv[1]);
    const Eigen::Vector3d r = q - sp.p_B_m;
    const double d = r.dot(sp.n_B);
    const Eigen::Matrix2d JtJ = sp.dp_duv.transpose() * sp.dp_duv;
    if (!(JtJ.determinant() > 1e-6 * JtJ.trace() * JtJ.trace())) return false;  // near a pole
    Eigen::Matrix2d H = JtJ + d * sp.dp_duv.transpose() * sp.dn_duv;
    H = 0.5 * (H + H.transpose());
    const Eigen::Vector2d g = -sp.dp_duv.transpose() * r;
    if (!(H.determinant() > 0.0) || !(H.trace() > 0.0)) return false;
    const Eigen::Vector2d step = -H.ldlt().solve(g);
    if (!step.allFinite() || step.norm() > 0.5) return false;
    uv += step;
    if ((sp.dp_duv * step).norm() < 1e-12 * scale + 1e-15) {
      const TrackPoint s2 = track_point(shape, uv[0], uv[1]);
      const Eigen::Vector3d r2 = q - s2.p_B_m;
      const double d2 = r2.dot(s2.n_B);
      // Accept only a true foot point: r parallel to the normal.
      if ((r2 - d2 * s2.n_B).norm() > 1e-9 * scale + 1e-12) return false;
      out.p_B_m = s2.p_B_m;
      out.n_B = s2.n_B;
      out.uv_rad = uv;
      out.signed_distance_m = d2;
      out.converged = true;
      return d2 > 0.0;  // outside: the foot point of a convex body is the global closest point
    }
  }
  return false;
}

}  // namespace

ContactPair make_contact_pair(const ElasticMaterial& object, const ElasticMaterial& tip, double tip_radius_m) {
  if (!(tip_radius_m > 0.0) || !std::isfinite(tip_radius_m))
    throw std::invalid_argument("fingertip radius must be finite and > 0 m");
  ContactPair p;
  p.tip_radius_m = tip_radius_m;
  p.E_star_Pa = effective_modulus_Pa(object, tip);
  p.G_star_Pa = effective_shear_modulus_Pa(object, tip);
  p.G_tor_Pa = effective_torsion_modulus_Pa(object, tip);
  if (!std::isfinite(p.E_star_Pa) || !std::isfinite(p.G_star_Pa))
    throw std::invalid_argument("object and fingertip are both rigid: the compliant contact model needs one elastic body");
  return p;
}

double bounding_radius_m(const Superquadric& shape) { return shape.semi_axes_m.norm(); }

void refresh_hertz(const Superquadric& shape, const ContactPair& pair, const Eigen::Vector3d& p_B_m,
                   ContactCache& cache) {
  const SurfacePoint sp = surface_point_at(shape, p_B_m);
  const double kt = 1.0 / pair.tip_radius_m;
  // Object curvatures (convex >= 0) against the tip sphere: the tip has no principal direction,
  // so psi is irrelevant (analysis core, contact/hertz.hpp).
  const HertzGap gap = hertz_gap(std::max(sp.kappa1_per_m, 0.0), std::max(sp.kappa2_per_m, 0.0), kt, kt, 0.0);
  cache.hertz = make_hertz(gap, pair.E_star_Pa);
  cache.hertz_point_B = p_B_m;
  cache.hertz_valid = true;
}

namespace {

// The stick state's rate while a contact begins (cache.onset: from the located touch-down, where
// u = 0, until a step ends kOnsetDepth_m deep). There z = k_t u / (mu P) is 0/0, and the ODE is
// scale-free: on one Hertz geometry k_t / P ~ 1/delta (A.5, A.7), so with u
// and delta both growing from 0 at the rates v_t and v_n the elastic state would sit at
//   z_inf = (k_t delta / P) |v_t| / (mu v_n)
// for any t > 0. The regular solution of the law from u = delta = 0 therefore starts at
// min(z_inf, 1): it sticks (du/dt = v_t) when z_inf <= 1 and otherwise slides on the limit
// surface from the first instant (du/dt = v_t / z_inf, |z| = 1 along the whole ray). Starting
// the step with v_t regardless would put its later stages at z = z_inf > 1, outside the
// surface the law keeps (the removal of the outward rate holds |z| where it is, it does not bring
// it back), and round-off-sized states before a touch-down would pick either branch at random
// (docs/sim.md, "Accuracy": mirror-image fingers that landed differently).
// v_n <= 0 (a tip grazing, not pressing): no limit to grow into, z_inf = infinity, du/dt = 0.
Eigen::Vector3d onset_stick_rate(const HertzModel& hertz, double G_star_Pa, double mu, const Eigen::Vector3d& v_t_B,
                                 double ddelta_m_s) {
  const double vt = v_t_B.norm();
  if (!(vt > 0.0)) return Eigen::Vector3d::Zero();
  if (!(ddelta_m_s > 0.0)) return Eigen::Vector3d::Zero();
  // k_t delta / P is the same at every delta on this geometry: take it at 1 um.
  constexpr double kProbe_m = 1e-6;
  const double P = hertz_at_penetration(hertz, kProbe_m).P_N;
  const double kt = walton_force_N(G_star_Pa, hertz.R_e_m, kProbe_m, 1.0);
  const double z_inf = kt * kProbe_m / P * vt / (mu * ddelta_m_s);
  return z_inf > 1.0 ? Eigen::Vector3d(v_t_B / z_inf) : v_t_B;
}

// Everything after the closest point (shared by the superquadric and the Surface queries).
void contact_response(const ContactPair& pair, const ContactParams& params, const RigidBodyState& obj,
                      const Eigen::Matrix3d& R0, const TipMotion& tip, const Eigen::Vector3d& u_B, double theta,
                      const ClosestPoint& cp, ContactCache& cache, ContactEval& out,
                      const Superquadric* shape, const Surface* surface) {
  const double R = pair.tip_radius_m;
  // A.3: the normal penetration is the centre translation that separates the bodies.
  const double delta = R - cp.signed_distance_m;
  out.delta_n_m = delta;
  out.p_B_m = cp.p_B_m;
  out.p_W_m = R0 * cp.p_B_m + obj.p_W_m;
  const Eigen::Vector3d n_in_B = -cp.n_B;
  const Eigen::Vector3d n_in = R0 * n_in_B;
  out.n_in_W = n_in;
  if (!(delta > 0.0) && !cache.onset) return;

  // Relative velocity of the tip's and the object's material points at p (A.3's integrand).
  const Eigen::Vector3d v_tip = tip.v_W_m_s + tip.w_W_rad_s.cross(out.p_W_m - tip.c_W_m);
  const Eigen::Vector3d v_rel = v_tip - point_velocity(obj, out.p_W_m);
  const double ddelta = v_rel.dot(n_in);
  out.delta_n_rate_m_s = ddelta;
  const Eigen::Vector3d v_t = v_rel - ddelta * n_in;
  const Eigen::Vector3d v_t_B = R0.transpose() * v_t;
  const double w_n = (tip.w_W_rad_s - obj.w_W_rad_s).dot(n_in);
  out.active = true;
  if (!cache.hertz_valid) {
    if (shape) refresh_hertz(*shape, pair, cp.p_B_m, cache);
    else refresh_hertz(*surface, pair, cp.p_B_m, cache);
  }
  const double mu = pair.mu >= 0.0 ? pair.mu : params.mu;
  // The contact's onset (cache.onset: from its located touch-down to the end of the first step
  // that leaves |delta| < kOnsetDepth_m): the regular solution's rate (onset_stick_rate) in place
  // of the law, whose z = u / delta is a ratio of round-offs where the step starts.
  const bool at_onset = cache.onset && mu > 0.0;
  if (!(delta > 0.0)) {
    // The step that starts at a located touch-down (cache.onset, simulator.cpp): the stick
    // states start from 0 with their rates at delta = 0+ (no force yet), so that its stages see
    // the contact as it begins (u and delta both grow from 0, their ratio z the right-hand
    // side's) and not as absent.
    out.du_B_m_s = at_onset ? onset_stick_rate(cache.hertz, pair.G_star_Pa, mu, v_t_B, ddelta) : v_t_B;
    out.dtheta_rad_s = w_n;
    return;
  }

  // Normal: A.5 (exact elliptical Hertz) plus the A.4 viscous term.
  const HertzState hs = hertz_at_penetration(cache.hertz, delta);
  out.P_elastic_N = hs.P_N;
  out.p0_Pa = hs.p0_Pa;
  out.area_m2 = kPi * hs.a_m * hs.b_m;
  const double fn = std::max(0.0, hs.P_N + params.relaxation_time_s * hs.kn_N_per_m * ddelta);
  out.fn_N = fn;
  out.elastic_energy_J = 0.4 * hs.P_N * delta;  // integral of P ~ delta^(3/2)

  // Tangential (A.7 stiffness on the stick state) and torsion (A.18 viscosity plus the elastic
  // twist): the trial forces of the elastic states, then the combined limit surface.
  const Eigen::Vector3d u_t_B = u_B - u_B.dot(n_in_B) * n_in_B;
  const Eigen::Vector3d u_t = R0 * u_t_B;
  double T_tip = 0.0;
  out.du_B_m_s.setZero();
  out.dtheta_rad_s = w_n;
  if (mu > 0.0) {
    const double kt = walton_force_N(pair.G_star_Pa, cache.hertz.R_e_m, delta, 1.0);
    out.kt_N_per_m = kt;
    out.elastic_energy_J += 0.5 * kt * u_t.squaredNorm();
    const Eigen::Vector3d f_trial = -kt * (u_t + params.relaxation_time_s * v_t);
    T_tip = -params.torsion_viscosity * out.area_m2 * w_n;
    double k_tor = 0.0, tc = 0.0;
    if (hs.P_N > 0.0) {
      const double ae = std::sqrt(hs.a_m * hs.b_m);
      k_tor = 16.0 / 3.0 * pair.G_tor_Pa * ae * ae * ae;
      tc = torsion_coefficient_m(cache.hertz, mu, hs.P_N);  // (3/8) mu a E(e), one elliptic integral
      T_tip += -k_tor * (theta + params.relaxation_time_s * w_n);
      out.elastic_energy_J += 0.5 * k_tor * theta * theta;
    }
    out.k_tor_Nm_per_rad = k_tor;
    out.T_max_Nm = tc * hs.P_N;
    // Friction use on Xydas & Kao's elliptical limit surface (A.2 with the soft-finger torsion):
    //   use = sqrt( (|f_t| / (mu f_n))^2 + (T / T_max)^2 ),  T_max = (3/8) mu a E(e) f_n;
    // beyond 1 the trial pair is returned to the surface radially (both divided by use).
    const double f_max = mu * fn, T_max = tc * fn;
    const double ua = f_max > 0.0 ? f_trial.norm() / f_max : (f_trial.norm() > 0.0 ? kHuge : 0.0);
    const double ub = T_max > 0.0 ? std::fabs(T_tip) / T_max : (T_tip != 0.0 ? kHuge : 0.0);
    const double use = std::hypot(ua, ub);
    if (use <= 1.0) {
      out.ft_tip_W_N = f_trial;
    } else {
      out.slipping = true;
      out.ft_tip_W_N = f_trial / use;
      T_tip /= use;
    }
    // Stick-state rates, the same surface on the elastic states: with the scaled state
    //   z = (k_t u / (mu P), k_tor theta / T_cone),  T_cone = (3/8) mu a E(e) P,
    // the outward radial part of dz/dt is removed with the smooth weight w = min(1, |z|)^16
    // (< 3 % below 80 % of the surface, 1 on it: a Dahl-like regularisation of the Coulomb switch
    // that keeps the rates continuous for the error-controlled integrator; the forces themselves
    // are returned to the surface exactly, above). In u and theta: with
    //   lambda = max(0, z . dz/dt) / |z|^2 = max(0, (k_t/mu P)^2 u.v_t + (k_tor/T_cone)^2 theta w_n) / |z|^2
    //   du/dt = v_t - w lambda u,   dtheta/dt = w_n - w lambda theta.
    // With theta = 0 this is the tangential law alone (du/dt loses its outward part w (v_t.u^) u^),
    // with u = 0 the torsional one (dtheta/dt = (1 - w) w_n); the sliding speed is w lambda |u|.
    // A static load inside the surface is still held: at v_t = 0, w_n = 0 nothing moves.
    const double cone = mu * hs.P_N, T_cone = out.T_max_Nm;
    const double za = cone > 0.0 ? kt / cone : 0.0, zb = T_cone > 0.0 ? k_tor / T_cone : 0.0;
    const double z2a = za * za * u_t_B.squaredNorm(), z2b = zb * zb * theta * theta, z2 = z2a + z2b;
    Eigen::Vector3d du = at_onset ? onset_stick_rate(cache.hertz, pair.G_star_Pa, mu, v_t_B, ddelta) : v_t_B;
    double dth = w_n;
    if (z2 > 0.0 && !at_onset) {
      const double r = std::min(1.0, std::sqrt(z2));
      const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4, wgt = r8 * r8;
      // The surface itself moves with the normal load: on one Hertz geometry k_t ~ delta^(1/2)
      // (A.7), P ~ delta^(3/2) (A.5), k_tor ~ (a b)^(3/2) ~ delta^(3/2), T_cone ~ a P ~ delta^2, so
      // z_a = k_t / (mu P) ~ 1/delta and z_b = k_tor / T_cone ~ delta^(-1/2):
      //   dz/dt = (-(ddelta/delta) z_a u + z_a du/dt, -(ddelta/(2 delta)) z_b theta + z_b dtheta/dt).
      // lambda removes the outward part of that whole rate, so |z| <= 1 holds in the ODE itself
      // (an unloading contact slides as its limit shrinks) and no projection after the step is
      // needed: the error estimate covers the stick-slip law.
      const double dlog = ddelta / delta;
      const double lambda =
          std::max(0.0, za * za * u_t_B.dot(v_t_B) + zb * zb * theta * w_n - dlog * (z2a + 0.5 * z2b)) / z2;
      du -= (wgt * lambda) * u_t_B;
      dth -= wgt * lambda * theta;
      out.slip_rate_m_s = wgt * lambda * u_t_B.norm();
    }
    if (at_onset) out.slip_rate_m_s = (v_t_B - du).norm();  // the part of the travel not stored
    else if (out.slipping && u_t_B.squaredNorm() == 0.0) out.slip_rate_m_s = v_t_B.norm();
    out.du_B_m_s = du;
    out.dtheta_rad_s = dth;
  }
  out.torsion_Nm = -T_tip;

  // Newton's third law; A.15-A.17 map these through the Jacobians.
  out.f_tip_W_N = -fn * n_in + out.ft_tip_W_N;
  out.T_tip_W_Nm = (out.p_W_m - tip.c_W_m).cross(out.f_tip_W_N) + T_tip * n_in;
  out.f_obj_W_N = -out.f_tip_W_N;
  out.T_obj_W_Nm = (out.p_W_m - obj.p_W_m).cross(out.f_obj_W_N) - T_tip * n_in;
}

}  // namespace

void evaluate_contact(const Superquadric& shape, const ContactPair& pair, const ContactParams& params,
                      const RigidBodyState& obj, const TipMotion& tip, const Eigen::Vector3d& u_B,
                      double theta, ContactCache& cache, ContactEval& out) {
  out = ContactEval{};
  const Eigen::Matrix3d R0 = obj.q_WB.toRotationMatrix();
  const Eigen::Vector3d c_B = R0.transpose() * (tip.c_W_m - obj.p_W_m);
  const double R = pair.tip_radius_m;
  // Broad phase: the superquadric lies inside its box, so the distance to the box is a lower
  // bound of the distance to the surface; beyond R the bodies are certainly apart.
  const double box_gap = (c_B.cwiseAbs() - shape.semi_axes_m).cwiseMax(0.0).norm();
  if (box_gap > R) {
    out.delta_n_m = R - box_gap;  // an upper bound of the penetration (negative: a gap)
    return;
  }
  ClosestPoint cp;
  if (!(cache.uv_valid && track_closest_point(shape, c_B, cache.uv, cp))) cp = closest_point(shape, c_B);
  cache.uv = cp.uv_rad;
  cache.uv_valid = cp.converged;
  contact_response(pair, params, obj, R0, tip, u_B, theta, cp, cache, out, &shape, nullptr);
}

void evaluate_contact(const Surface& surface, const ContactPair& pair, const ContactParams& params,
                      const RigidBodyState& obj, const TipMotion& tip, const Eigen::Vector3d& u_B,
                      double theta, ContactCache& cache, ContactEval& out) {
  if (const Superquadric* sq = surface.superquadric()) {
    evaluate_contact(*sq, pair, params, obj, tip, u_B, theta, cache, out);
    return;
  }
  out = ContactEval{};
  const Eigen::Matrix3d R0 = obj.q_WB.toRotationMatrix();
  const Eigen::Vector3d c_B = R0.transpose() * (tip.c_W_m - obj.p_W_m);
  const double R = pair.tip_radius_m;
  // Broad phase: every surface point lies within extent_m of the object's origin.
  const double sphere_gap = c_B.norm() - surface.extent_m();
  if (sphere_gap > R) {
    out.delta_n_m = R - sphere_gap;
    return;
  }
  // The normal is the surface's own at the closest point: a composite part's exact normal (there
  // parallel to c - p), a mesh's normal interpolated from its vertex fits (mesh_surface.hpp),
  // O(h^2) from the smooth object's, continuous over the mesh, and the normal the planner used.
  // (The facets' own direction c - p is off by O(h), ~0.1 rad on a 5120-triangle pepper: a third
  // of a mu = 0.36 friction cone.) The penetration is the facets' distance, O(h^2) deep.
  const ClosestPoint cp = surface.closest(c_B);
  cache.uv_valid = false;
  contact_response(pair, params, obj, R0, tip, u_B, theta, cp, cache, out, nullptr, &surface);
}

void refresh_hertz(const Surface& surface, const ContactPair& pair, const Eigen::Vector3d& p_B_m,
                   ContactCache& cache) {
  if (const Superquadric* sq = surface.superquadric()) {
    refresh_hertz(*sq, pair, p_B_m, cache);
    return;
  }
  const SurfacePoint sp = surface.point_at(p_B_m);
  const double kt = 1.0 / pair.tip_radius_m;
  // As for the superquadric (and the analysis core's make_surface_contact): concave principal
  // curvatures are taken as flat.
  const HertzGap gap = hertz_gap(std::max(sp.kappa1_per_m, 0.0), std::max(sp.kappa2_per_m, 0.0), kt, kt, 0.0);
  cache.hertz = make_hertz(gap, pair.E_star_Pa);
  cache.hertz_point_B = p_B_m;
  cache.hertz_valid = true;
}

double bounding_radius_m(const Surface& surface) {
  if (const Superquadric* sq = surface.superquadric()) return bounding_radius_m(*sq);
  return surface.extent_m();
}

}  // namespace softgrasp

#pragma once
// Fingertip-to-object contact of the dynamic simulator (proposal A.2-A.8, A.18): a hemispherical
// compliant tip (sphere of radius R at centre c) against the superquadric object, or against any
// Surface (mesh, composite: the second evaluate_contact below; the laws are the same).
//
// Geometry: the closest surface point p of the tip centre (geometry/superquadric.hpp
// closest_point, object frame), outward normal n, inward n_in = -n (the proposal's cp_n).
// Normal penetration (A.3, "the minimal translation of the centres that would separate the
// bodies"): delta_n = R - dist(c, surface). The contact exists while delta_n > 0: it appears
// and vanishes with the motion, and its tangential state is reset when it vanishes.
//
// Normal force (A.4-A.5): f_n = el(delta_n) + vl = P_Hertz(delta_n) + beta * k_n(delta_n) * d(delta_n)/dt,
// clamped at 0 (a contact only pushes). P_Hertz is the analysis core's exact elliptical Hertz
// law (object curvatures at p, tip sphere, both materials); k_n = dP/d delta = 3P/(2 delta). The
// viscous part is Kelvin-Voigt with a relaxation time beta [s] on the tangent stiffness: it
// vanishes with delta_n (no force jump on impact) and with the rate, and always dissipates, as
// A.4 requires of vl.
//
// Tangential force (A.3, A.6-A.7): u is the elastic tangential displacement of the tip
// relative to the object surface (the tangential rows of A.3's integral, kept in the object frame
// so it turns with the object), the "stick state" of the contact. Elastic law A.7 (Walton's
// secant for a proportional path, Walton 1978):
//   f_t = -k_t (u + beta du/dt),   k_t = (16/3) G* sqrt(R_e delta_n)   (force on the tip)
//
// Torsion about the normal (A.8, A.18): the proposal's rotational viscosity
// T_visc = -mu_rot * (pi a b) * omega_n (pi a b the area of the contact ellipse, omega_n the
// relative spin), plus the twist a soft contact holds elastically before it slips in torsion,
// on a twist state theta (integral of omega_n):
//   T_el = -k_tor (theta + beta omega_n),  k_tor = (16/3) G_t (a b)^(3/2)
// (Johnson 1985 sect. 7.4 / Lubkin 1951, no-slip torsion of a Hertz contact, 1/G_t = 1/G1 + 1/G2,
// equivalent radius sqrt(a b) for the ellipse). Without it a two-finger grasp would spin freely
// about the line through its contacts.
//
// Friction: Coulomb (A.2) and the soft-contact torsion limit combined on the elliptical limit
// surface of Xydas & Kao (the proposal's ref. [139]; the same law as grasp/compliant_response.hpp):
//   use = sqrt( (|f_t| / (mu f_n))^2 + (T / T_max)^2 ) <= 1,   T_max = (3/8) mu a E(e) f_n
// (contact/tangential.hpp torsion_coefficient_m). A trial pair (f_t, T) with use > 1 is returned
// to the surface radially: both divided by use (the contact slides and slips in torsion together).
// The stick states follow the same surface: in the scaled state z = (k_t u / (mu P),
// k_tor theta / T_cone) (T_cone the limit at the elastic force P) the outward radial part of
// dz/dt is removed with the weight min(1, |z|)^16, so that the states stop growing outward at the
// surface while their rates stay continuous for the error-controlled integrator (a Dahl-like
// regularisation; a static load inside the surface is still held, since at v_t = 0, omega_n = 0
// nothing moves). The removed part includes the surface's own motion with the normal load
// (z_a ~ 1/delta, z_b ~ delta^(-1/2) on one Hertz geometry), so |z| <= 1 holds in the ODE and no
// projection after the step is needed (issue 22: the error estimate covers the law). The
// tangential sliding distance is integrated as the slip. A touch-down is a located event of the
// simulator (cache.onset): the stick states start there from 0, where z is 0/0, and follow the
// law's regular solution from u = delta = 0 (stick if z_inf = (k_t delta / P)|v_t| / (mu v_n) <= 1,
// else slide on the surface from the first instant) until the contact is kOnsetDepth_m deep. (Until issue 15 the two limits were
// separate, |f_t| <= mu f_n and |T| <= T_max each: a contact near both limits held more than
// the combined surface allows.)

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "softgrasp/contact/hertz.hpp"
#include "softgrasp/contact/material.hpp"
#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/geometry/surface.hpp"
#include "softgrasp/sim/rigid_body.hpp"

namespace softgrasp {

/// Contact law parameters shared by all contacts of a simulation.
struct ContactParams {
  double mu = 0.5;                  ///< Coulomb friction coefficient (A.2); 0: frictionless
  double relaxation_time_s = 0.0;   ///< Kelvin-Voigt beta [s] of the normal and tangential laws (A.4)
  double torsion_viscosity = 0.01;  ///< A.18's mu [N s/(rad m^2)] (Table A.1: 0.01)
};

/// The const part of one tip-object pair.
struct ContactPair {
  double tip_radius_m = 0.0125;
  double E_star_Pa = 0;   ///< effective normal modulus (object and tip)
  double G_star_Pa = 0;   ///< effective tangential modulus
  double G_tor_Pa = 0;    ///< torsional modulus 1/G_t = 1/G1 + 1/G2
  double mu = -1;         ///< this contact's friction coefficient; < 0: ContactParams::mu
};

/// Throws std::invalid_argument when both bodies are rigid (no compliance: no Hertz contact).
ContactPair make_contact_pair(const ElasticMaterial& object, const ElasticMaterial& tip, double tip_radius_m);

/// Mutable per-contact cache: the Hertz model of the local geometry (refreshed by the
/// simulator between steps, so that the right-hand side is smooth within a step).
struct ContactCache {
  bool hertz_valid = false;
  HertzModel hertz;
  Eigen::Vector3d hertz_point_B = Eigen::Vector3d::Zero();  ///< where the cached curvature was taken
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();             ///< last closest point's surface coordinates
  bool uv_valid = false;                                    ///< uv may seed the tracking of the next query
  /// Set at a located touch-down (the simulator's contact events): the contact counts as begun
  /// at delta = 0 (its stick states move on the onset's regular solution). Cleared after the
  /// first accepted step that ends with |delta| >= kOnsetDepth_m (deeper: the law takes over;
  /// apart: the contact is released).
  bool onset = false;
  /// Touched down (an event) and not yet seen apart at an accepted step: no second touch-down
  /// event meanwhile (a penetration that starts at 0 +- round-off would otherwise rise twice).
  bool begun = false;
};

/// How deep a begun contact's onset lasts (cache.onset): while |delta| stays below it the stick
/// state follows the onset's regular solution (contact_model.cpp, onset_stick_rate) instead of
/// the law, whose z = k_t u / (mu P) ~ u / delta is a ratio of round-offs there (the located
/// touch-down ends within ~1e-17 m of delta = 0). 1e-12 m: 1e5 x round-off, 1e-6 of a typical
/// penetration (~1e-4 m), where the contact's forces are ~1e-9 of their loaded value.
constexpr double kOnsetDepth_m = 1e-12;

/// Kinematic input: the tip centre's pose and velocity, world frame.
struct TipMotion {
  Eigen::Vector3d c_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_W_rad_s = Eigen::Vector3d::Zero();
};

/// Everything one evaluation of a contact yields.
struct ContactEval {
  bool active = false;
  double delta_n_m = 0;         ///< normal penetration (A.3); < 0: gap
  double delta_n_rate_m_s = 0;
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();    ///< contact point (object surface)
  Eigen::Vector3d p_B_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_in_W = Eigen::Vector3d::Zero();   ///< inward normal cp_n
  double fn_N = 0;              ///< normal force (>= 0)
  double P_elastic_N = 0;       ///< Hertz part of it
  double kt_N_per_m = 0;        ///< tangential stiffness
  Eigen::Vector3d ft_tip_W_N = Eigen::Vector3d::Zero();  ///< tangential force on the tip
  double torsion_Nm = 0;        ///< torque on the object about n_in (A.18)
  Eigen::Vector3d f_obj_W_N = Eigen::Vector3d::Zero();   ///< total force on the object
  Eigen::Vector3d T_obj_W_Nm = Eigen::Vector3d::Zero();  ///< torque on the object about its COM
  Eigen::Vector3d f_tip_W_N = Eigen::Vector3d::Zero();   ///< force on the tip (= -f_obj)
  Eigen::Vector3d T_tip_W_Nm = Eigen::Vector3d::Zero();  ///< torque on the tip about its centre
  Eigen::Vector3d du_B_m_s = Eigen::Vector3d::Zero();    ///< stick-state rate (object frame)
  double dtheta_rad_s = 0;      ///< twist-state rate
  double k_tor_Nm_per_rad = 0;  ///< torsional stiffness
  double T_max_Nm = 0;          ///< Coulomb torsion limit at P_elastic
  double slip_rate_m_s = 0;     ///< sliding speed (0 while sticking)
  bool slipping = false;
  double p0_Pa = 0;             ///< Hertz peak pressure at P_elastic
  double area_m2 = 0;           ///< contact ellipse area pi a b
  double elastic_energy_J = 0;  ///< (2/5) P delta + (1/2) k_t |u|^2
};

/// Evaluates the contact of one tip with the object whose state is `obj` (u_B: stick state,
/// theta: twist state).
/// Updates cache.uv (warm start) and, if invalid, the Hertz model.
void evaluate_contact(const Superquadric& shape, const ContactPair& pair, const ContactParams& params,
                      const RigidBodyState& obj, const TipMotion& tip, const Eigen::Vector3d& u_B,
                      double theta_rad, ContactCache& cache, ContactEval& out);

/// Recomputes the cached Hertz model at the object-frame surface point p_B.
void refresh_hertz(const Superquadric& shape, const ContactPair& pair, const Eigen::Vector3d& p_B_m,
                   ContactCache& cache);

/// The same on any Surface (geometry/surface.hpp: mesh, composite). A superquadric surface takes
/// the superquadric path above (numerically the same). Otherwise: broad phase on the bounding
/// sphere |c| <= extent_m + R; the closest point from Surface::closest (a mesh's AABB tree, a
/// composite's parts); the normal along the separating direction c - p; curvatures for Hertz
/// from Surface::point_at at the contact point (refreshed as for the superquadric).
void evaluate_contact(const Surface& surface, const ContactPair& pair, const ContactParams& params,
                      const RigidBodyState& obj, const TipMotion& tip, const Eigen::Vector3d& u_B,
                      double theta_rad, ContactCache& cache, ContactEval& out);
void refresh_hertz(const Surface& surface, const ContactPair& pair, const Eigen::Vector3d& p_B_m,
                   ContactCache& cache);
/// Radius of a sphere about the object's origin that contains the surface [m].
double bounding_radius_m(const Surface& surface);

/// Bounding-sphere radius of the superquadric: it lies inside its box [-a, a] x [-b, b] x [-c, c]
/// (|x/a|, |y/b|, |z/c| <= 1 when F <= 1), so sqrt(a^2 + b^2 + c^2) [m]. The simulator skips the
/// closest-point query of a tip farther than this plus its radius (broad phase).
double bounding_radius_m(const Superquadric& shape);

}  // namespace softgrasp

#pragma once
// `softgrasp export mjcf PLAN.json`: the planned grasp as a MuJoCo model (MJCF XML), so that a
// plan can be tried in MuJoCo (and the learning loops around it).
//
// What the file holds (world frame = the plan's object frame B, gravity -z):
//   - the object: a free body with the surface's triangles as a mesh geom (MuJoCo collides
//     with its convex hull: exact for the convex superquadrics, the hull of a mesh or
//     composite), its mass and its inertia tensor (about B's origin: the centroid) given
//     explicitly (<inertial>), not recomputed from the mesh;
//   - per planned contact a fingertip: a sphere of the fingertip's radius touching the surface
//     at the planned point, on three slide joints (along the push direction n and the two
//     tangents: the fingertip translates, it does not rotate, as in the hold rig), gravity
//     compensated. Along n it presses with the planned normal force P0: a constant force for
//     a force-controlled finger (the softgrasp_hand preset), a spring of the finger's
//     stiffness whose rest point is P0/k inside the surface for a position-controlled one
//     (stiff fingers: 2e4 N/m, the hold test's servo); across n a spring of the finger's
//     tangential stiffness (stiff: 2e4 N/m); every joint critically damped;
//   - one explicit contact pair per fingertip (the fingertip geoms collide with nothing else):
//     condim 3 (point contact) or 4 (soft: torsion), friction (mu, mu, mu_torsion_m) from the
//     plan, and the contact's softness from the Hertz model at the planned force.
//
// The Hertz mapping (an approximation: MuJoCo's soft contact is a linear mass-spring-damper per
// contact, Hertz is P = K delta^1.5): the spring gets the tangent stiffness
// kn = dP/d delta = 1.5 P0 / delta0 at the planned force P0 (delta0 the Hertz penetration there),
// with the reduced mass m_r of object and fingertip: solref = (tau, 1), tau = sqrt(m_r / kn) /
// d_max (critically damped; MuJoCo's stiffness per unit mass is 1 / (d_max^2 tau^2)), and
// solimp = (0.9, d_max = 0.95, width = delta0, 0.5, 2): the impedance reaches d_max over the
// Hertz penetration. So the contact is as stiff as Hertz's near the planned force, stiffer
// below it and softer above it (Hertz stiffens as delta^0.5). A contact without Hertz data
// (a rigid pair, or no material) keeps MuJoCo's default softness (0.02, 1). The time step is
// min(1 ms, tau_min / 4) so that MuJoCo does not clamp tau (it needs tau >= 2 steps). Friction:
// elliptic cones, impratio 10 and 10 no-slip iterations, without which MuJoCo's soft friction
// creeps under the steady load of gravity (6 mm/s for the demo's apple; 0.4 mm, settled, with).

#include <nlohmann/json.hpp>
#include <string>

namespace softgrasp {

struct MjcfOptions {
  double fingertip_mass_kg = 0.02;
  double gravity_m_s2 = 9.80665;
};

/// The MJCF document of a plan (softgrasp plan --out). Throws InputError naming the field
/// when the plan has no grasp, no object mass, or no planned forces.
std::string plan_mjcf(const nlohmann::json& plan_doc, const MjcfOptions& options = {});

}  // namespace softgrasp

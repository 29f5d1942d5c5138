#pragma once
// Tangential and torsional laws of a Hertzian contact (Johnson, Contact Mechanics, 1985, ch. 7).
//
// Mindlin (1949), no slip, incremental stiffness:        k_t = 8 G* a          (circular)
//   for an ellipse we use the equivalent radius a_e = sqrt(a b) (Johnson 7.2; exact for a circle).
// Walton (1978), proportional path delta_t = c delta_n, no slip:
//   Q = (16/3) G* sqrt(R delta_n) delta_t        = proposal A.7 for one rigid body (G* = G/(2-nu))
// Cattaneo-Mindlin partial slip at constant P (monotonic tangential loading):
//   |Q| = mu P [1 - (1 - delta_t/delta_max)^(3/2)],   delta_max = 3 mu P / (16 G* a)
// Torsion about the normal at full sliding, Hertz pressure on an ellipse (integrate
// mu p r over the ellipse: with x = a rho cos phi, y = b rho sin phi the radial and angular
// integrals separate into pi/16 and the ellipse's perimeter 4 a E(e)):
//   m_max = (3/8) mu P a E(e)      which is (3 pi / 16) mu P a for a circle
// (uniform pressure would give (2/3) mu P a). The proposal's eq. 3.3 bounds |T_n| by f_n
// through a coefficient; this is that coefficient for a Hertzian soft contact: m_max / P.

#include "softgrasp/contact/hertz.hpp"

namespace softgrasp {

/// Mindlin's incremental tangential stiffness at the Hertz state s [N/m].
double mindlin_stiffness_N_per_m(double G_star_Pa, const HertzState& s);

/// Walton's tangential force for a proportional loading path [N] (R: equivalent radius [m]).
double walton_force_N(double G_star_Pa, double R_m, double delta_n_m, double delta_t_m);

/// Cattaneo-Mindlin tangential force magnitude under constant normal force P at tangential
/// displacement delta_t >= 0; saturates at mu P (gross slip) [N].
double partial_slip_force_N(double G_star_Pa, double mu, const HertzState& s, double delta_t_m);

/// Torsional friction limit per unit normal force of a soft Hertzian contact [m]:
///   m_max / P = (3/8) mu a(P) E(e).
double torsion_coefficient_m(const HertzModel& m, double mu, double P_N);

}  // namespace softgrasp

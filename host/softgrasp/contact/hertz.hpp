#pragma once
// Hertz normal contact of two convex elastic bodies, the elliptical (general) case.
// (Johnson, Contact Mechanics, 1985, section 4.2; proposal A.5.)
//
// Gap between the undeformed surfaces near the contact: h = A x^2 + B y^2 (0 < A <= B) with
//   A + B   = (1/2) (k1' + k1'' + k2' + k2'')                         (k = 1/R, convex > 0)
//   |B - A| = (1/2) sqrt( (k1'-k1'')^2 + (k2'-k2'')^2 + 2 (k1'-k1'')(k2'-k2'') cos 2 psi )
// (psi: angle between the bodies' principal directions). Contact ellipse semi-axes a >= b
// (a along x, where the gap grows slowest), eccentricity e = sqrt(1 - b^2/a^2), and with the
// complete elliptic integrals K(e), E(e) (Johnson eq. 4.36-4.39 in the form of 3.4):
//   B/A   = ( (a/b)^2 E(e) - K(e) ) / ( K(e) - E(e) )          -> e from the gap alone
//   a^3   = 3 P (K(e) - E(e)) / (2 pi E* e^2 A)
//   p0    = 3 P / (2 pi a b)                                   peak pressure
//   delta = (p0 / E*) b K(e)                                   approach (penetration)
// Circular limit (A = B = 1/(2R)): a = (3PR/(4E*))^(1/3), p0 = 3P/(2 pi a^2), delta = a^2/R,
// P = (4/3) E* sqrt(R) delta^(3/2) = proposal A.5 for one rigid body (E* = 2G/(1-nu)).
// For fixed geometry delta ~ P^(2/3), a, b ~ P^(1/3), p0 ~ P^(1/3); so the normal stiffness is
// dP/d delta = 3P / (2 delta) (= 2 E* a in the circular case) and the largest force whose
// peak pressure stays under p_max is P_max = P (p_max / p0(P))^3
// (circular: pi^3 R^2 p_max^3 / (6 E*^2)).

namespace softgrasp {

/// Gap coefficients of the contact, from both bodies' principal curvatures [1/m].
struct HertzGap {
  double A_per_m = 0;  ///< smaller gap coefficient (h = A x^2 + B y^2) [1/m]
  double B_per_m = 0;  ///< larger gap coefficient [1/m]
  double psi_A_rad = 0;  ///< angle of the x (A) axis from body 1's first principal direction
};

/// Combined gap of body 1 (curvatures k1a, k1b) and body 2 (k2a, k2b), psi the angle between
/// their first principal directions. Curvatures >= 0 (convex); a flat body has 0.
/// Throws std::invalid_argument when A + B <= 0 (two flat bodies: no Hertz contact).
HertzGap hertz_gap(double k1a_per_m, double k1b_per_m, double k2a_per_m, double k2b_per_m,
                   double psi_rad);

/// Load-independent part of the Hertz solution (precompute once per contact).
struct HertzModel {
  double E_star_Pa = 0;    ///< effective modulus [Pa] (finite)
  HertzGap gap;
  double e = 0;            ///< eccentricity of the contact ellipse (0 = circle)
  double K = 0;            ///< K(e), complete elliptic integral of the first kind
  double E = 0;            ///< E(e), second kind
  double R_e_m = 0;        ///< equivalent radius 1/(2 sqrt(AB)) [m] (Greenwood's approximation)
};

/// Builds the model. E_star_Pa must be finite and > 0 (two rigid bodies have no compliance).
HertzModel make_hertz(const HertzGap& gap, double E_star_Pa);

/// Hertz state at one normal force.
struct HertzState {
  double P_N = 0;            ///< normal force [N]
  double delta_m = 0;        ///< approach / penetration [m]
  double a_m = 0;            ///< contact ellipse semi-major axis [m]
  double b_m = 0;            ///< semi-minor axis [m]
  double p0_Pa = 0;          ///< peak (central) pressure [Pa]
  double kn_N_per_m = 0;     ///< normal stiffness dP/d delta [N/m]
};

HertzState hertz_at_force(const HertzModel& m, double P_N);
HertzState hertz_at_penetration(const HertzModel& m, double delta_m);

/// Largest normal force whose peak pressure stays at or below p_max [N].
double hertz_max_force_for_pressure_N(const HertzModel& m, double p_max_Pa);

}  // namespace softgrasp

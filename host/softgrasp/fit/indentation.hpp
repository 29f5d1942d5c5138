#pragma once
// The measuring rig's contact (proposal 3.5.2, experimental system 1): the fruit pressed by a
// flat plate or by a hemisphere of known radius, the indenter rigid or compliant. Turns it into
// the Hertz geometry of the analysis core (contact/hertz.hpp) and converts effective moduli
// back into the fruit's own constants.
//
//   P = E* kappa delta^(3/2),   kappa = (4/3) sqrt(R) for a circular contact (Johnson eq. 4.23)
// and, for the elliptical contact of a plate on a fruit of principal radii R1 != R2, kappa from
// the exact elliptical solution (hertz_at_force at E* = 1: P is proportional to E* at fixed delta).
//   1/E* = (1 - nu^2)/E + (1 - nu_i^2)/E_i          (object, indenter; Johnson eq. 4.22)
//   1/G* = (2 - nu)/G + (2 - nu_i)/G_i              (Mindlin 1949)

#include <limits>

#include "softgrasp/contact/hertz.hpp"
#include "softgrasp/contact/material.hpp"

namespace softgrasp {

struct IndentationGeometry {
  double indenter_radius_m = std::numeric_limits<double>::infinity();  ///< +inf: flat plate
  double object_radius1_m = std::numeric_limits<double>::infinity();   ///< fruit's principal radii at
  double object_radius2_m = std::numeric_limits<double>::infinity();   ///< the contact; +inf: flat sample
  ElasticMaterial indenter = rigid_material();
};

/// Gap of the contact (the fruit's curvatures and the indenter's). Throws InputError (field
/// "--object-radius-m") when both are flat.
HertzGap indentation_gap(const IndentationGeometry& g);
/// kappa of P = E* kappa delta^(3/2) [m^(1/2)].
double hertz_geometry_factor(const HertzGap& gap);
/// Contact semi-axes at penetration delta (independent of E*) [m].
void contact_semi_axes_m(const HertzGap& gap, double delta_m, double& a_m, double& b_m);

/// The fruit's Young's modulus from the fitted E*, removing the indenter's compliance.
/// Throws InputError when E* exceeds the indenter's own E_i/(1 - nu_i^2) (it cannot be).
double object_E_from_E_star_Pa(double E_star_Pa, double nu, const ElasticMaterial& indenter);
/// The fruit's shear modulus from the fitted G*, likewise.
double object_G_from_G_star_Pa(double G_star_Pa, double nu, const ElasticMaterial& indenter);

}  // namespace softgrasp

#include "softgrasp/fit/indentation.hpp"

#include <cmath>
#include <sstream>

#include "softgrasp/common/error.hpp"

namespace softgrasp {

HertzGap indentation_gap(const IndentationGeometry& g) {
  const double k1 = 1.0 / g.object_radius1_m, k2 = 1.0 / g.object_radius2_m, ki = 1.0 / g.indenter_radius_m;
  if (k1 + k2 + 2 * ki <= 0)
    throw InputError("--object-radius-m", "a flat plate on a flat sample has no Hertz contact: give the fruit's radius "
                                          "at the contact (--object-radius-m R [R2]) or an indenter radius");
  return hertz_gap(k1, k2, ki, ki, 0.0);
}

double hertz_geometry_factor(const HertzGap& gap) {
  const HertzState s = hertz_at_force(make_hertz(gap, 1.0), 1.0);
  return std::pow(s.delta_m, -1.5);
}

void contact_semi_axes_m(const HertzGap& gap, double delta_m, double& a_m, double& b_m) {
  const HertzState s = hertz_at_penetration(make_hertz(gap, 1.0), delta_m);
  a_m = s.a_m;
  b_m = s.b_m;
}

double object_E_from_E_star_Pa(double E_star_Pa, double nu, const ElasticMaterial& indenter) {
  const double Ei_star = effective_modulus_Pa(indenter, rigid_material());
  const double c = 1.0 / E_star_Pa - (std::isinf(Ei_star) ? 0.0 : 1.0 / Ei_star);
  if (!(c > 0)) {
    std::ostringstream m;
    m << "fitted E* = " << E_star_Pa << " Pa is stiffer than the indenter alone (" << Ei_star
      << " Pa): check --indenter-E-Pa or the units of the data";
    throw InputError("--indenter-E-Pa", m.str());
  }
  return (1.0 - nu * nu) / c;
}

double object_G_from_G_star_Pa(double G_star_Pa, double nu, const ElasticMaterial& indenter) {
  const double Gi_star = effective_shear_modulus_Pa(indenter, rigid_material());
  const double c = 1.0 / G_star_Pa - (std::isinf(Gi_star) ? 0.0 : 1.0 / Gi_star);
  if (!(c > 0)) {
    std::ostringstream m;
    m << "fitted G* = " << G_star_Pa << " Pa is stiffer than the indenter alone (" << Gi_star << " Pa)";
    throw InputError("--indenter-E-Pa", m.str());
  }
  return (2.0 - nu) / c;
}

}  // namespace softgrasp

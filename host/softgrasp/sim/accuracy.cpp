#include "softgrasp/sim/accuracy.hpp"

#include <cmath>
#include <stdexcept>

#include "softgrasp/common/strfmt.hpp"

namespace softgrasp {

std::string tolerance_problem(double tolerance_m) {
  if (!std::isfinite(tolerance_m) || !(tolerance_m >= kMinTolerance_m) || tolerance_m > kMaxTolerance_m)
    return strfmt("must be in [%g, %g] m (the position error allowed per step), got %g", kMinTolerance_m,
                  kMaxTolerance_m, tolerance_m);
  return {};
}

IntegratorSettings tolerance_settings(const SimModel& m, double tolerance_m) {
  const std::string why = tolerance_problem(tolerance_m);
  if (!why.empty()) throw std::invalid_argument("tolerance " + why);
  IntegratorSettings s;
  s.method = IntegratorMethod::kDormandPrince45;
  s.rtol = 0.0;
  // default_atol holds the components' characteristic scales with 1e-8 m on positions; the
  // velocities are taken 10 x and the contact states 1000 x tighter than those scales (what the
  // end point is sensitive to: the stick states, ~1e-5-1e-4 m, carry the tangential forces and
  // the slip at the touch-downs; measured, README "softgrasp sim").
  s.atol = default_atol(m) * (tolerance_m / 1e-8);
  s.atol.segment<6>(7) *= 0.1;  // object velocity and angular velocity
  for (size_t i = 0; i < m.c_offset.size(); ++i) {
    s.atol.segment(m.qd_offset[i], m.hand.fingers[i].dofs()) *= 0.1;
    s.atol.segment(m.c_offset[i], 5) *= 1e-3;
  }
  return s;
}

}  // namespace softgrasp

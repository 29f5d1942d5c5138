#include "softgrasp/io/plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "softgrasp/common/error.hpp"
#include "softgrasp/geometry/surface.hpp"

namespace softgrasp {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// Lengths under 1 m in mm, moduli and pressures in kPa/MPa/GPa: what the ranges are thought in.
std::string with_unit(double v, const char* unit) {
  const std::string u = unit;
  if (u == "m" && std::fabs(v) < 1 && v != 0) return num(v * 1e3) + " mm";
  if (u == "Pa" && std::fabs(v) >= 1e9) return num(v * 1e-9) + " GPa";
  if (u == "Pa" && std::fabs(v) >= 1e6) return num(v * 1e-6) + " MPa";
  if (u == "Pa" && std::fabs(v) >= 1e3) return num(v * 1e-3) + " kPa";
  return u.empty() ? num(v) : num(v) + " " + u;
}

// The value as the slip would have written it: 40 (m) -> "did you mean 0.04 (the value in mm)?".
// Of the slips that bring it into the range, the one nearest the kind's usual value: E_Pa: 2 is
// 2 MPa (a fruit), not 2 kPa (a gel), though both are in range.
std::string hint(double value, const PlausibleRange& r) {
  const UnitSlip* best = nullptr;
  double best_d = 0;
  for (const UnitSlip& s : r.slips) {
    const double si = value * s.to_si;
    if (!(si >= r.lo && si <= r.hi) || !(si > 0)) continue;
    const double d = std::fabs(std::log10(si / r.typical));
    if (!best || d < best_d) { best = &s; best_d = d; }
  }
  return best ? ": did you mean " + num(value * best->to_si) + " (the value in " + best->unit + ")?" : "";
}

const PlausibleRange kSize{"an object's size", 5e-3, 1.0, "m", {{1e-3, "mm"}, {1e-2, "cm"}}, 0.08};
const PlausibleRange kSemiAxis{"an object's semi-axis", 2.5e-3, 0.5, "m", {{1e-3, "mm"}, {1e-2, "cm"}}, 0.04};
const PlausibleRange kModulus{"an elastic modulus (a gel 1 kPa .. a hard metal 100 GPa)", 1e3, 1e11, "Pa",
                              {{1e3, "kPa"}, {1e6, "MPa"}, {1e9, "GPa"}}, 3e6};
const PlausibleRange kFriction{"a friction coefficient (rubber on glass ~1)", 0.01, 3.0, "", {{1e-2, "per cent"}}, 0.5};
const PlausibleRange kDensity{"a density (a foam 20 .. osmium 22,600 kg/m^3)", 20, 22600, "kg/m^3", {{1e3, "g/cm^3"}}, 900};
const PlausibleRange kTipRadius{"a fingertip radius", 5e-4, 0.1, "m", {{1e-3, "mm"}, {1e-2, "cm"}}, 0.01};
const PlausibleRange kDamagePressure{"a damage pressure", 1e2, 1e10, "Pa", {{1e3, "kPa"}, {1e6, "MPa"}}, 3e5};
const PlausibleRange kDamageForce{"a damage force", 1e-2, 1e4, "N", {}, 5};
const PlausibleRange kTravel{"a contact experiment's displacement (an indentation or a travel to slip: a few mm)", 0, 0.05, "m",
                             {{1e-3, "mm"}, {1e-6, "um"}}, 2e-3};
const PlausibleRange kContactRadius{"a contact patch's radius (a few mm)", 0, 0.05, "m", {{1e-3, "mm"}, {1e-6, "um"}}, 3e-3};
const PlausibleRange kContactForce{"a measured contact force", 0, 1e4, "N", {{1e-3, "mN"}}, 5};

void check_material(const ElasticMaterial& m, const std::string& field, std::vector<Implausible>& out) {
  if (!m.rigid()) check_range(field + ".E_Pa", m.E_Pa, kModulus, out);
}

}  // namespace

const PlausibleRange& plausible_object_size() { return kSize; }
const PlausibleRange& plausible_semi_axis() { return kSemiAxis; }
const PlausibleRange& plausible_modulus() { return kModulus; }
const PlausibleRange& plausible_friction() { return kFriction; }
const PlausibleRange& plausible_density() { return kDensity; }
const PlausibleRange& plausible_tip_radius() { return kTipRadius; }
const PlausibleRange& plausible_damage_pressure() { return kDamagePressure; }
const PlausibleRange& plausible_damage_force() { return kDamageForce; }
const PlausibleRange& plausible_contact_travel() { return kTravel; }
const PlausibleRange& plausible_contact_force() { return kContactForce; }
const PlausibleRange& plausible_contact_radius() { return kContactRadius; }

void check_range(const std::string& field, double value, const PlausibleRange& r, std::vector<Implausible>& out) {
  if (!std::isfinite(value) || (value >= r.lo && value <= r.hi)) return;
  out.push_back({field, with_unit(value, r.si_unit) + " is not " + r.kind + " (plausible: " + with_unit(r.lo, r.si_unit) +
                            " .. " + with_unit(r.hi, r.si_unit) + ")" + hint(value, r)});
}

void check_object(const GraspObject& o, const std::string& path, std::vector<Implausible>& out) {
  const std::shared_ptr<const Surface> s = object_surface(o);
  if (!o.surface) {
    for (int i = 0; i < 3; ++i)
      check_range(path + ".superquadric.semi_axes_m[" + std::to_string(i) + "]", o.shape.semi_axes_m[i], kSemiAxis, out);
  } else {
    // A mesh or composite: its size, twice the largest distance of its surface from the origin
    // (the centroid). A scan in millimetres read as metres is the usual slip.
    const double size_m = 2 * s->extent_m();
    if (size_m < kSize.lo || size_m > kSize.hi)
      out.push_back({path + "." + s->kind(), "its size " + with_unit(size_m, "m") + " is not " + kSize.kind + " (plausible: 5 mm .. 1 m)" +
                                                 (size_m * 1e-3 >= kSize.lo && size_m * 1e-3 <= kSize.hi
                                                      ? ": the numbers look like millimetres (mesh: units: mm)"
                                                      : "")});
  }
  if (o.material) check_material(*o.material, path + ".material", out);
  if (o.mu) check_range(path + ".mu", *o.mu, kFriction, out);
  if (o.mass_kg) {
    const double v_m3 = s->volume_m3(), rho = *o.mass_kg / v_m3;
    if (rho < kDensity.lo || rho > kDensity.hi) {
      const bool grams = rho * 1e-3 >= kDensity.lo && rho * 1e-3 <= kDensity.hi;
      out.push_back({path + ".mass_kg", num(*o.mass_kg) + " kg in the shape's " + num(v_m3 * 1e6) + " cm^3 is a density of " +
                                            with_unit(rho, "kg/m^3") + ", not " + kDensity.kind +
                                            (grams ? ": did you mean " + num(*o.mass_kg * 1e-3) + " (the mass in g)?" : "")});
    }
  }
  if (std::isfinite(o.damage.max_pressure_Pa)) check_range(path + ".damage.max_pressure_Pa", o.damage.max_pressure_Pa, kDamagePressure, out);
  if (std::isfinite(o.damage.max_normal_force_N)) check_range(path + ".damage.max_normal_force_N", o.damage.max_normal_force_N, kDamageForce, out);
}

namespace {

void check_tip(const Fingertip& tip, std::vector<Implausible>& out) {
  if (std::isfinite(tip.radius_m)) check_range("fingertip.radius_m", tip.radius_m, kTipRadius, out);
  check_material(tip.material, "fingertip.material", out);
}

}  // namespace

std::vector<Implausible> check_plausible(const EvalSetup& s) {
  std::vector<Implausible> out;
  if (s.object) check_object(*s.object, "object", out);
  check_tip(s.fingertip, out);
  for (size_t i = 0; i < s.model.contacts.size(); ++i) {
    const ContactFrame& f = s.model.contacts[i].frame;
    const std::string field = "contacts[" + std::to_string(i) + "]";
    if (!(s.object && s.object->mu && f.mu == *s.object->mu)) check_range(field + ".mu", f.mu, kFriction, out);
    if (!s.object) continue;
    const std::shared_ptr<const Surface> surf = object_surface(*s.object);
    const ClosestPoint c = surf->closest(f.p_B_m);
    const double tol_m = std::max(2e-3, 0.1 * 2 * surf->extent_m());
    if (std::fabs(c.signed_distance_m) > tol_m)
      out.push_back({field + ".point_m", "is " + num(c.signed_distance_m * 1e3) + " mm " + (c.signed_distance_m > 0 ? "outside" : "inside") +
                                             " the object's surface (plausible: within " + num(tol_m * 1e3) +
                                             " mm): give a point on it, in metres, in the object's frame"});
    else if (f.n_B.dot(c.n_B) > 0)
      out.push_back({field + ".push_dir", "points out of the object (at " + num(std::acos(std::min(1.0, -f.n_B.dot(c.n_B))) * 180 / M_PI) +
                                              " degrees from the inward normal): a finger pushes into it, -n of the surface"});
  }
  return out;
}

std::vector<Implausible> check_plausible(const SynthesisProblem& p) {
  std::vector<Implausible> out;
  check_object(p.object, "object", out);
  check_tip(p.tip, out);
  if (!(p.object.mu && p.mu == *p.object.mu)) check_range("mu", p.mu, kFriction, out);
  return out;
}

void check_column(const std::string& column, const double* values, long n, const PlausibleRange& r,
                  std::vector<Implausible>& out) {
  double peak = 0;
  for (long i = 0; i < n; ++i)
    if (std::isfinite(values[i])) peak = std::max(peak, std::fabs(values[i]));
  std::vector<Implausible> one;
  check_range("column '" + column + "'", peak, r, one);
  for (Implausible& f : one) out.push_back({f.field, "reaches " + f.message});
}

void enforce_plausible(const std::vector<Implausible>& findings, bool allow, std::ostream& warn, const std::string& allow_name) {
  if (findings.empty()) return;
  if (!allow) {
    const Implausible& f = findings.front();
    const size_t more = findings.size() - 1;
    throw InputError(f.field, f.message + (more ? " (and " + std::to_string(more) + " more implausible input" + (more > 1 ? "s" : "") + ")" : "") +
                                  "; " + allow_name + " goes on with a warning");
  }
  for (const Implausible& f : findings) warn << "warning: " << f.field << ": " << f.message << " (" << allow_name << ")\n";
}

}  // namespace softgrasp

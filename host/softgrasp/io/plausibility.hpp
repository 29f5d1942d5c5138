#pragma once
// Plausible, not only valid (issue 18). A document can be well-formed and still describe nothing
// a hand will ever hold: `semi_axes_m: [30, 30, 40]` (millimetres under an `_m` name) plans a
// 60-80 m object, `E_Pa: 2` (MPa written as Pa) a 2.5 m penetration. Each physical input is
// checked against the range its kind of quantity has for the objects softgrasp is for (fruit,
// vegetables, hand-held things), and a value outside it is reported with the field, the value,
// the range and, where a power of ten would bring it in, the likely slip ("did you mean 2e6,
// E_Pa given in MPa?"). The readers stay pure: these checks run on what they read, and the
// command line decides (exit 2 by default, `--allow-implausible` to go on with a warning).
//
// The ranges (kPlausible* below): sizes 5 mm - 1 m (the object's largest extent), elastic moduli
// 1 kPa - 100 GPa (a gel to a hard metal), friction 0.01 - 3, densities 20 - 22,600 kg/m^3 (a foam
// to osmium; the mass against the shape's volume), fingertip radii 0.5 mm - 0.1 m, damage limits
// 100 Pa - 10 GPa and 0.01 N - 10 kN; explicit contacts within max(2 mm, 10 % of the object's
// size) of its surface, pushing into it (less than 90 degrees from the inward normal); in the
// fits' CSVs, displacements up to 50 mm (an indentation or a tangential travel to slip on a
// fruit is a few mm) and forces up to 10 kN, and the fitted moduli in the modulus range.

#include <iosfwd>
#include <string>
#include <vector>

#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

/// A unit a value of some kind is often written in by mistake, and its factor to SI.
struct UnitSlip {
  double to_si = 1;
  const char* unit = "";
};

/// The plausible range of one kind of physical quantity.
struct PlausibleRange {
  const char* kind = "";  ///< "an object's size"
  double lo = 0, hi = 0;  ///< [lo, hi] in SI
  const char* si_unit = "";
  std::vector<UnitSlip> slips;  ///< units the value may have been written in instead
  double typical = 1;           ///< a usual value [SI]: of the slips that bring a value in, the nearest (in log) wins
};

const PlausibleRange& plausible_object_size();  ///< the largest extent (diameter) [m]
const PlausibleRange& plausible_semi_axis();    ///< a superquadric's semi-axis: half the size [m]
const PlausibleRange& plausible_modulus();
const PlausibleRange& plausible_friction();
const PlausibleRange& plausible_density();
const PlausibleRange& plausible_tip_radius();
const PlausibleRange& plausible_damage_pressure();
const PlausibleRange& plausible_damage_force();
const PlausibleRange& plausible_contact_travel();  ///< an indentation or tangential travel in a fit [m]
const PlausibleRange& plausible_contact_force();   ///< a measured contact force [N]
const PlausibleRange& plausible_contact_radius();  ///< a measured contact patch radius [m]

/// One implausible input: the field path and the sentence that explains it.
struct Implausible {
  std::string field;
  std::string message;
};

/// Appends a finding when `value` is outside `range` (`field` names it): "semi_axes_m: 40 m is
/// not an object's size (5 mm - 1 m): did you mean 0.04 (40 mm)?".
void check_range(const std::string& field, double value, const PlausibleRange& range, std::vector<Implausible>& out);

/// The object (size, material, mass against volume, friction, damage) under `path` ("object").
void check_object(const GraspObject& object, const std::string& path, std::vector<Implausible>& out);
/// An eval document: its object, fingertip, every contact (mu, distance from the surface, push
/// direction) and load.
std::vector<Implausible> check_plausible(const EvalSetup& setup);
/// A plan document's problem: object, fingertip, mu and loads.
std::vector<Implausible> check_plausible(const SynthesisProblem& problem);

/// A measured CSV column of a fit (issue 18: millimetres under an `_m` header fit E = 95 Pa):
/// its largest magnitude against `range`, reported as "column 'displacement_m' reaches 3 m".
void check_column(const std::string& column, const double* values, long n, const PlausibleRange& range,
                  std::vector<Implausible>& out);

/// The command line's decision (the boundary): findings are an InputError (exit 2) naming the
/// first one and how many more, unless `allow`, when each is a warning line on `warn`.
/// `allow_name` is how the caller's user allows them (the Python API: allow_implausible=True).
void enforce_plausible(const std::vector<Implausible>& findings, bool allow, std::ostream& warn,
                       const std::string& allow_name = "--allow-implausible");

}  // namespace softgrasp

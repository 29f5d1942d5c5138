#pragma once
// The simulator's accuracy as one number with a meaning: a position tolerance [m].
//
// tolerance_m sets the Dormand-Prince error control (integrator.hpp) to a pure absolute local
// error per step (HNW II.4 eq. 4.11 with rtol = 0): tolerance_m on every position coordinate
// (object centre, prismatic joints), and on the other components the tolerance times their
// characteristic scales (default_atol, simulator.hpp, relative to its 1e-8 m): quaternion 1 x
// and revolute joints 10 x per unit; linear velocities 10 x /s and angular ones 100 x; the
// contact stick states 1e-4 x, the slip distance and twist 1e-2 x (what the end point is
// sensitive to: the stick states carry the tangential forces and the slip at touch-down).
// What it buys is measured, not assumed (bench_sim_accuracy, README "softgrasp sim"): on the
// proposal scenario the end-point error against a converged reference is 0.5-4 % of the
// tolerance from 1e-3 to 1e-5 m (13 um and 0.58 um at 2 s; 26 and 1.7 um at 5 s at 1e-3 and
// 1e-4 m), between the decades as well, and falls with it (test_accuracy: >= 5 x for 10 x), down
// to a floor of a few 1e-8 m (the reference's own spread; docs/sim.md, "Accuracy").
//
// The tolerance is validated here (the CLI and the scenario reader report the field).

#include <string>

#include "softgrasp/sim/integrator.hpp"
#include "softgrasp/sim/simulator.hpp"

namespace softgrasp {

constexpr double kDefaultTolerance_m = 1e-4;   ///< `softgrasp sim` and `sim --hold` default
constexpr double kMinTolerance_m = 1e-9;       ///< below: the stick states' 1e-13 m is round-off
constexpr double kMaxTolerance_m = 1e-3;       ///< above: a millimetre per step is no simulation

/// Empty when tolerance_m is usable, else why not (for InputError with the caller's field).
std::string tolerance_problem(double tolerance_m);

/// Adaptive Dormand-Prince settings for the tolerance (see above); max step 5 ms as before.
/// Throws std::invalid_argument (with tolerance_problem's text) for a bad tolerance.
IntegratorSettings tolerance_settings(const SimModel& m, double tolerance_m);

}  // namespace softgrasp

#pragma once
// The value of a contact layout, as every search method of `softgrasp plan` scores it (proposal
// section 3.4, eq. 3.4): the worst load's optimum of the force problem, solved exactly by the
// dedicated force solver (grasp/force_solver.hpp) for every load, margin off. A layout that
// breaks a designer constraint (min distance, exclusion zones, patches, the surface's
// admissibility), cannot resist some load, or is not stable (grasp stiffness not positive
// definite at its worst load's preload: an unstable grasp is never optimal) is worth +inf.
// The planner re-evaluates every local optimum with it, and the derivative-free methods
// (fd_descent.hpp, stochastic_search.hpp) minimise it directly.
//
// Also here: the two chart operations those methods share (which contacts move, and a move of
// one contact in a chart centred at its current point, as compass_search in planner.cpp does).

#include <vector>

#include "softgrasp/grasp/force_solver.hpp"
#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

/// Exact quality of a layout [N] (k points in contact order): +inf when inadmissible,
/// infeasible or unstable.
double exact_quality(const SynthesisProblem& problem, const std::vector<SurfacePoint>& points, ForceSolverWorkspace& ws);

/// Indices of the contacts that are not fixed (in contact order).
std::vector<int> free_contacts(const SynthesisProblem& problem);

/// The surface point at chart coordinates (a, b) [1] of the chart centred at `at` (a, b ~ the
/// angle moved, in rad, on a sphere).
SurfacePoint moved_point(const Surface& surface, const SurfacePoint& at, double a, double b);

}  // namespace softgrasp

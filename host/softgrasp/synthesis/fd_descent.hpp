#pragma once
// Finite-difference gradient descent on the contacts' chart coordinates: the proposal's
// "finite differences" method of section 3.4 ("each configuration will be variate in its close
// neighborhood ... a numerical gradient descent method will be used to drift towards the
// optimal solution"), its "currently the preferred method". `softgrasp plan --method fd`.
//
// The value of a layout is its exact quality (layout_value.hpp): eq. 3.4's worst load of the
// force optimum, solved by the dedicated force solver at every evaluation, +inf when a designer
// constraint is violated, a load cannot be resisted or the grasp is unstable. Each free contact
// moves in a radial chart (a_i, b_i) of the surface centred at its current point; the charts are
// re-centred after every accepted step, so a step never meets a pole or seam. One step:
//   g_c = (V(x + h e_c) - V(x - h e_c)) / (2 h)   for each of the 2 k_free coordinates c
//         (one-sided when one neighbour is +inf, 0 when both are: the constraint blocks it);
//   backtracking (Armijo) line search along a unit direction d with slope estimate s < 0:
//   accept the first alpha = min(2 alpha_prev, max_step), alpha/2, ... >= step_tol with
//   V(x + alpha d) <= V(x) + c1 alpha s. The directions, in order, until one is accepted:
//   (1) when g turned by more than 90 degrees since the last step (a zigzag across a kink), the
//       least-norm convex combination of the two gradients (it points along the kink);
//   (2) d = -g / |g|;
//   (3) the lowest of the 2 x 2 k_free difference points, when lower than V(x);
//   (4) gradient sampling (Burke, Lewis & Overton, SIAM J. Optim. 15(3), 2005): the least-norm
//       element of the convex hull of g and the gradients at 2 k_free points at distance 4 h
//       (random directions from a fixed seed: the method stays deterministic).
//   When none decreases V, h shrinks (x 1/4) down to min_difference_step and the step repeats.
// V is a max over loads and contacts (nonsmooth): (1), (3) and (4) are what move it along the
// kinks where two loads or contacts tie for worst and the central difference is no descent
// direction.
// Stopping criterion (status words):
//   "converged"   |g| <= gradient_tol V(x) (per chart unit);
//   "stationary"  none of (1)-(4) decreases V at h = min_difference_step: no descent found
//                 within that resolution (where the method ends on most multi-load problems
//                 that it does not run out of budget on);
//   "budget"      max_evaluations reached (the best layout so far is returned);
//   "infeasible-start"  V(start) = +inf: nothing to descend from (the start is returned).
// The result is never worse than the start (every accepted step decreases V).
// LocalOptimum fields: iterations = value evaluations (the cost: each is a force solve per load),
// recentres = accepted steps, nlp_value = V at the result [N].

#include <functional>
#include <vector>

#include "softgrasp/grasp/force_solver.hpp"
#include "softgrasp/synthesis/continuous_synthesis.hpp"
#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

struct FdOptions {
  double difference_step = 1e-3;      ///< h of the central differences [chart unit ~ rad]
  double min_difference_step = 1e-5;  ///< smallest h (h shrinks when a step finds no decrease)
  double initial_step = 0.05;         ///< first line-search step alpha [chart unit]
  double max_step = 0.3;              ///< largest alpha (a chart covers a hemisphere: stay well inside)
  double step_tol = 1e-6;             ///< the line search gives up below this alpha
  double gradient_tol = 1e-6;         ///< converged when |g| <= this x V [1 / chart unit]
  double armijo = 1e-4;               ///< sufficient-decrease constant c1
  int max_evaluations = 1500;         ///< per start (each a force solve per load)
  /// Called with the layout and value [N] after every accepted step (traces, tests); may be empty.
  std::function<void(const std::vector<SurfacePoint>&, double)> on_step;
};

/// Descends from `start` (k surface points, fixed contacts at their places). Throws
/// std::invalid_argument when start does not have k points or the options are out of range.
LocalOptimum fd_descent(const SynthesisProblem& problem, const std::vector<SurfacePoint>& start, const FdOptions& options,
                        ForceSolverWorkspace& ws);

}  // namespace softgrasp

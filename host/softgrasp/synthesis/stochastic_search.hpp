#pragma once
// Stochastic neighbourhood search (simulated annealing): the proposal's "stochastic approach" of
// section 3.4 ("new states are generated in the random neighborhoods of the current state, with
// a defined variance, and the grasp quality criterion is assessed for each configuration [59]"),
// the simulated re-annealing of its reference [59] that its [15] applies to grasp planning: no
// gradient, and uphill moves that let it leave a local minimum. `softgrasp plan --method stochastic`.
//
// Value: the exact quality of layout_value.hpp (+inf: a designer constraint violated, a load not
// resisted, or unstable; such a move is always rejected). A move picks one free contact
// uniformly and displaces it by (a, b) ~ N(0, sigma^2 I) in a chart of the surface centred at its
// current point. Over the evaluation budget N, at evaluation e (fraction u = e / N):
//   sigma(u) = sigma_start (sigma_end / sigma_start)^u           (geometric: explore, then refine)
//   T(u)     = V0 temperature_start (temperature_end / temperature_start)^u   [N]
// (V0 = the start's value, so the schedule is scale free). A move from V to V' is accepted when
// V' <= V, else with the Metropolis probability exp(-(V' - V) / T). The best layout ever accepted
// is returned. Deterministic for a given seed (std::mt19937_64, whose sequence the standard fixes,
// and our own uniform and Box-Muller normal draws).
// Status: "cooled" (the schedule ran its budget: the normal end, converged = true) or
// "infeasible-start" (V0 = +inf: the start is returned). LocalOptimum fields: iterations = value
// evaluations (the start's included), recentres = accepted moves, nlp_value = the best value [N].

#include <cstdint>
#include <functional>
#include <vector>

#include "softgrasp/grasp/force_solver.hpp"
#include "softgrasp/synthesis/continuous_synthesis.hpp"
#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

struct StochasticOptions {
  std::uint64_t seed = 1;
  int max_evaluations = 1000;        ///< per start (each a force solve per load)
  double sigma_start = 0.25;         ///< move std deviation at the start [chart unit ~ rad]
  double sigma_end = 2e-3;           ///< at the end of the budget
  double temperature_start = 0.05;   ///< T / V0 at the start: +5 % accepted with probability 1/e
  double temperature_end = 1e-4;     ///< T / V0 at the end (nearly greedy)
  /// Called with every accepted layout and its value [N] (traces, tests); may be empty.
  std::function<void(const std::vector<SurfacePoint>&, double)> on_accept;
};

/// Anneals from `start` (k surface points, fixed contacts at their places). Throws
/// std::invalid_argument when start does not have k points or the options are out of range.
LocalOptimum stochastic_search(const SynthesisProblem& problem, const std::vector<SurfacePoint>& start,
                               const StochasticOptions& options, ForceSolverWorkspace& ws);

}  // namespace softgrasp

#pragma once
// Why `softgrasp plan` found no grasp, in the words `softgrasp eval` uses for a given grasp
// (issue 18: plan said only "no feasible grasp"). The discrete search is repeated on the same
// nodes with one constraint relaxed at a time, most informative first:
//   1. the damage limit dropped: if a layout then resists every load, the limit binds; its
//      best layout is evaluated under the real limit and the binding load named with the force
//      it needs and the limit at that contact (grasp_eval's reason);
//   2. else the friction raised (x1.5, 2, 3, 5, damage limit still dropped): the first factor
//      at which a layout exists is the friction the load set needs with k contacts;
//   3. else no force closure with k contacts under the exclusions at any of those frictions.
// A diagnosis, so it costs up to five more discrete searches, only when the plan failed.

#include <string>

#include "softgrasp/synthesis/planner.hpp"
#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

/// The reason, one sentence with numbers and what to change. `nodes`: the discrete search's
/// node count (the one that failed).
std::string explain_no_grasp(const SynthesisProblem& problem, int nodes, const PlanOptions& options);

}  // namespace softgrasp

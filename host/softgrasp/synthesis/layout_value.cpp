#include "softgrasp/synthesis/layout_value.hpp"

#include "softgrasp/synthesis/planner.hpp"  // assess_stability

namespace softgrasp {

double exact_quality(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts, ForceSolverWorkspace& ws) {
  if (!layout_admissible(pr, pts)) return kInf;
  EvalOptions eo;
  eo.compute_margin = false;
  const GraspModel model = make_grasp_model(pr, pts);
  const GraspEvaluation ev = evaluate_grasp(model, eo, ws);
  if (!ev.feasible) return kInf;
  const PlanStability st = assess_stability(model, ev);
  if (st.evaluated && !st.stable) return kInf;  // an unstable grasp is never optimal
  return ev.quality;
}

std::vector<int> free_contacts(const SynthesisProblem& pr) {
  std::vector<bool> fixed(static_cast<size_t>(pr.k), false);
  for (const auto& f : pr.fixed) fixed[static_cast<size_t>(f.index)] = true;
  std::vector<int> v;
  for (int i = 0; i < pr.k; ++i)
    if (!fixed[static_cast<size_t>(i)]) v.push_back(i);
  return v;
}

SurfacePoint moved_point(const Surface& surface, const SurfacePoint& at, double a, double b) {
  return surface.chart_point(surface.chart_at(at.p_B_m), a, b).sp;
}

}  // namespace softgrasp

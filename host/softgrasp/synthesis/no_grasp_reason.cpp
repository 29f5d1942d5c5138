#include "softgrasp/synthesis/no_grasp_reason.hpp"

#include <cmath>
#include <cstdio>

#include "softgrasp/grasp/grasp_eval.hpp"
#include "softgrasp/synthesis/exhaustive_search.hpp"

namespace softgrasp {
namespace {

ExhaustiveResult search(const SynthesisProblem& pr, int nodes, const PlanOptions& options) {
  ExhaustiveOptions eo;
  eo.n_nodes = nodes;
  eo.keep_best = 1;
  eo.threads = options.threads;
  eo.quiet = true;
  return exhaustive_search(pr, eo);
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

std::string explain_no_grasp(const SynthesisProblem& pr, int nodes, const PlanOptions& options) {
  const std::string kc = std::to_string(pr.k) + " contacts";
  SynthesisProblem relaxed = pr;
  relaxed.object.damage = DamageLimit{};
  if (pr.object.damage.any()) {
    const ExhaustiveResult r = search(relaxed, nodes, options);
    if (r.feasible && !r.best.empty()) {
      // The limit binds: the best layout without it, judged with it.
      const GraspModel model = make_grasp_model(pr, r.best.front().points);
      ForceSolverWorkspace ws(pr.k);
      EvalOptions eo;
      eo.compute_margin = true;
      const GraspEvaluation ev = evaluate_grasp(model, eo, ws);
      // grasp_eval's reason for the first failing load: "the damage limit binds: without it this
      // load needs at least X N at contact i (limit Y N); add contacts, ..." - its middle part.
      std::string need;
      int failing = 0;
      for (const LoadResult& l : ev.loads)
        if (!l.feasible) {
          if (need.empty()) {
            const std::string prefix = "the damage limit binds: without it this load ";
            std::string r = l.reason.rfind(prefix, 0) == 0 ? l.reason.substr(prefix.size()) : l.reason;
            r = r.substr(0, r.find(';'));
            need = "under load " + l.label + " it " + r;
          }
          ++failing;
        }
      const std::string margin = std::isfinite(ev.margin) && ev.margin > 0
                                     ? " and holds " + num(ev.margin) + " x the load set within the limit"
                                     : "";
      return "the damage limit binds: the best layout of " + kc + " without it fails " + std::to_string(failing) + " of " +
             std::to_string(ev.loads.size()) + " loads with it" + margin + (need.empty() ? "" : "; " + need) +
             "; add contacts (-k), spread them, raise friction, or use a larger or softer fingertip (more contact area)";
    }
  }
  for (const double factor : {1.5, 2.0, 3.0, 5.0}) {
    relaxed.mu = pr.mu * factor;
    if (relaxed.object.mu) *relaxed.object.mu = relaxed.mu;
    if (search(relaxed, nodes, options).feasible)
      return "friction too low: no layout of " + kc + " resists every load within friction mu = " + num(pr.mu) +
             (pr.object.damage.any() ? ", even without the damage limit" : "") + "; one does with mu = " + num(relaxed.mu) + " (" +
             num(factor) + " x): a grippier fingertip, more contacts (-k), or soft contacts (torsion) would do";
  }
  return "no force closure: no layout of " + kc + " on the search's " + std::to_string(nodes) +
         " nodes resists every load, even with 5 x the friction (mu = " + num(5 * pr.mu) +
         ") and no damage limit: add contacts (-k) or relax the exclusions and spacing constraints";
}

}  // namespace softgrasp

#include "softgrasp/synthesis/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "softgrasp/common/progress_bar.hpp"
#include "softgrasp/contact/hertz.hpp"
#include "softgrasp/contact/material.hpp"
#include "softgrasp/grasp/grasp_stiffness.hpp"
#include "softgrasp/synthesis/exhaustive_search.hpp"
#include "softgrasp/synthesis/layout_value.hpp"
#include "softgrasp/synthesis/no_grasp_reason.hpp"
#include "softgrasp/geometry/surface_chart.hpp"

namespace softgrasp {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Coarse node count of the start search (the exhaustive search's bounds reject nearly every
// subset without a solve, so this stays well under a second for k <= 4).
int auto_coarse_nodes(int k_free) {
  switch (k_free) {
    case 0: return 1;
    case 1: return 300;
    case 2: return 120;
    case 3: return 60;
    case 4: return 30;
    default: return 16;
  }
}

// Stiffness objective: 1/Q [m/N] (the worst principal compliance) of a grasp that resists every
// load, with Q evaluated at its worst load's normal forces scaled so the largest is 1 N. The
// scaling compares layouts, not grip levels: Q grows with the preload (Hertz stiffness
// ~ P^(1/3)), so unscaled it would reward layouts that need large forces. +inf when infeasible,
// unstable, or a designer constraint is violated.
double stiffness_cost(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts, ForceSolverWorkspace& ws) {
  if (!std::isfinite(exact_quality(pr, pts, ws))) return kInf;
  EvalOptions eo;
  eo.compute_margin = false;
  const GraspModel model = make_grasp_model(pr, pts);
  const GraspEvaluation ev = evaluate_grasp(model, eo, ws);
  if (ev.worst_load < 0) return kInf;
  std::vector<double> preload;
  double fmax = 0;
  for (const auto& c : ev.loads[static_cast<size_t>(ev.worst_load)].contacts) {
    preload.push_back(std::max(c.fn_N, 0.0));
    fmax = std::max(fmax, c.fn_N);
  }
  if (!(fmax > 0)) return kInf;
  for (double& f : preload) f /= fmax;
  return stiffness_cost_m_per_N(model, preload);
}

// Derivative-free local search for the stiffness objective (its eigenvalue minimum is not
// smooth, so no gradient method): compass search on every free contact's chart coordinates,
// halving the step when no move improves (Kolda, Lewis & Torczon, SIAM Review 45(3), 2003).
std::vector<SurfacePoint> compass_search(const SynthesisProblem& pr, std::vector<SurfacePoint> pts, double& cost,
                                         ForceSolverWorkspace& ws, int& evaluations) {
  std::vector<bool> fixed(static_cast<size_t>(pr.k), false);
  for (const auto& f : pr.fixed) fixed[static_cast<size_t>(f.index)] = true;
  cost = stiffness_cost(pr, pts, ws);
  evaluations = 1;
  const std::shared_ptr<const Surface> surf = object_surface(pr.object);
  for (double step = 0.2; step > 2e-3 && evaluations < 600; ) {
    bool improved = false;
    for (int i = 0; i < pr.k && !improved; ++i) {
      if (fixed[static_cast<size_t>(i)]) continue;
      const SurfaceChart ch = surf->chart_at(pts[static_cast<size_t>(i)].p_B_m);
      for (int d = 0; d < 4 && !improved; ++d) {
        std::vector<SurfacePoint> trial = pts;
        trial[static_cast<size_t>(i)] = surf->chart_point(ch, d == 0 ? step : d == 1 ? -step : 0, d == 2 ? step : d == 3 ? -step : 0).sp;
        const double c = stiffness_cost(pr, trial, ws);
        ++evaluations;
        if (c < cost) { cost = c; pts = trial; improved = true; }
      }
    }
    if (!improved) step *= 0.5;
  }
  return pts;
}

ExhaustiveResult discrete_search(const SynthesisProblem& pr, int n, int keep, const PlanOptions& options) {
  ExhaustiveOptions eo;
  eo.n_nodes = n;
  eo.keep_best = keep;
  eo.threads = options.threads;
  eo.quiet = options.quiet;
  eo.progress_label = options.method == PlanMethod::kExhaustive ? "exhaustive search (" + std::to_string(n) + " nodes)"
                                                                 : "discrete search for starts (" + std::to_string(n) + " nodes)";
  return exhaustive_search(pr, eo);
}

// The local method of options.method from one coarse start (start index s: the stochastic
// search's seed is options.stochastic.seed + s, so the starts explore differently).
LocalOptimum local_search(const SynthesisProblem& pr, const std::vector<SurfacePoint>& start, const PlanOptions& options,
                          ForceSolverWorkspace& ws, size_t s) {
  if (options.method == PlanMethod::kFd) return fd_descent(pr, start, options.fd, ws);
  if (options.method == PlanMethod::kStochastic) {
    StochasticOptions so = options.stochastic;
    so.seed += s;
    return stochastic_search(pr, start, so, ws);
  }
  return optimise_contacts(pr, start, options.continuous);
}

}  // namespace

PlanStability assess_stability(const GraspModel& model, const GraspEvaluation& ev) {
  if (ev.worst_load < 0 || !ev.loads[static_cast<size_t>(ev.worst_load)].feasible) return PlanStability{};
  std::vector<double> preload;
  for (const auto& c : ev.loads[static_cast<size_t>(ev.worst_load)].contacts) preload.push_back(std::max(c.fn_N, 0.0));
  return assess_stability_at(model, preload);
}

PlanStability assess_stability_at(const GraspModel& model, const std::vector<double>& preload) {
  PlanStability st;
  for (const auto& c : model.contacts)
    if (!c.has_hertz || !c.has_curvature) return st;
  const GraspStiffness k = compute_grasp_stiffness(model, preload);
  if (k.status != StiffnessStatus::kOk) return st;
  st.evaluated = true;
  st.stable = k.positive_definite;
  st.min_eigenvalue = k.min_eigenvalue_N_per_m;
  st.stiffness_quality = principal_stiffness(k).quality_N_per_m;
  const SnapThreshold snap = snap_scale(model, preload);
  st.snap_scale = snap.status == StiffnessStatus::kOk ? snap.scale : kInf;
  return st;
}

const char* to_string(PlanObjective o) {
  switch (o) {
    case PlanObjective::kForce: return "force";
    case PlanObjective::kStiffness: return "stiffness";
    case PlanObjective::kPreload: return "preload";
  }
  return "?";
}

const char* to_string(PlanMethod m) {
  switch (m) {
    case PlanMethod::kContinuous: return "continuous";
    case PlanMethod::kExhaustive: return "exhaustive";
    case PlanMethod::kFd: return "fd";
    case PlanMethod::kStochastic: return "stochastic";
  }
  return "?";
}

double penetration_setpoint_m(const GraspContact& c, double fn_N) {
  if (!c.has_hertz) return std::numeric_limits<double>::quiet_NaN();
  return hertz_at_force(c.hertz, fn_N).delta_m;
}

bool compliant_response_possible(const SynthesisProblem& pr) {
  if (!pr.object.material) return false;
  const ElasticMaterial& m = *pr.object.material;
  return std::isfinite(effective_modulus_Pa(m, pr.tip.material)) && std::isfinite(effective_shear_modulus_Pa(m, pr.tip.material)) &&
         std::isfinite(effective_torsion_modulus_Pa(m, pr.tip.material));
}

namespace {

bool same_layout(const std::vector<SurfacePoint>& a, const std::vector<SurfacePoint>& b) {
  for (size_t i = 0; i < a.size(); ++i)
    if ((a[i].p_B_m - b[i].p_B_m).norm() > 1e-7) return false;
  return true;
}

// Objective preload: the program from every distinct layout; the smallest executable value wins.
void plan_preload(const SynthesisProblem& pr, const std::vector<std::vector<SurfacePoint>>& layouts, bool move,
                  const PlanOptions& options, Plan& plan) {
  PreloadOptions po = options.preload;
  po.continuous = options.continuous;
  po.move_contacts = move;
  std::vector<std::vector<SurfacePoint>> done;
  ProgressBar bar("preload synthesis (one set of setpoints)", layouts.size(), !options.quiet);
  for (const auto& l : layouts) {
    bool seen = false;
    for (const auto& d : done) seen = seen || same_layout(l, d);
    bar.add(1);
    if (seen) continue;
    done.push_back(l);
    plan.preload_optima.push_back(optimise_preload(pr, l, po));
    const PreloadCandidate& c = plan.preload_optima.back().result;
    if (c.executable && (plan.preload_winner < 0 ||
                         c.value_N < plan.preload_optima[static_cast<size_t>(plan.preload_winner)].result.value_N))
      plan.preload_winner = static_cast<int>(plan.preload_optima.size()) - 1;
    if (plan.preload_winner >= 0) {
      char note[64];
      std::snprintf(note, sizeof note, "best %.5g N", plan.preload_optima[static_cast<size_t>(plan.preload_winner)].result.value_N);
      bar.set_note(note);
    }
    bar.redraw();
  }
  bar.finish();
  plan.points.clear();
  if (plan.preload_winner >= 0) plan.points = plan.preload_optima[static_cast<size_t>(plan.preload_winner)].result.points;
}

// The plan at its setpoints under the problem's hand, slip margin included.
void judge_hold(const SynthesisProblem& pr, const std::vector<double>& setpoints, Plan& plan) {
  for (const auto& c : plan.model.contacts)
    if (!has_response_data(c)) return;
  PreloadOptions po;
  po.hold.compute_slip_margin = true;
  const PreloadCandidate c = judge_preload(pr, plan.points, setpoints, po);
  PlanHold& h = plan.hold;
  h.evaluated = true;
  h.setpoints_N = setpoints;
  h.prediction = c.prediction;
  h.executable = c.executable;
  h.value_N = *std::max_element(c.prediction.peak_fn_N.begin(), c.prediction.peak_fn_N.end());
  h.max_friction_use = std::max(c.prediction.max_friction_use, c.prediction.unloaded.max_friction_use);
  bool curved = true;
  for (const auto& gc : plan.model.contacts) curved = curved && gc.has_curvature;
  if (curved) h.stability = assess_hold_stability(plan.model, pr.hand, h.prediction, pr.loads);
}

}  // namespace

Plan plan_grasp(const SynthesisProblem& pr, const PlanOptions& options) {
  check_synthesis_problem(pr);
  const bool preload = options.objective == PlanObjective::kPreload;
  if (preload && !compliant_response_possible(pr))
    throw std::invalid_argument("criterion preload needs the contacts' compliance: give object.material (and an elastic object or fingertip)");
  const auto t0 = std::chrono::steady_clock::now();
  Plan plan;
  plan.method = options.method;
  ForceSolverWorkspace ws(pr.k);
  const int k_free = pr.k - static_cast<int>(pr.fixed.size());
  std::vector<std::vector<SurfacePoint>> finals;
  if (options.method != PlanMethod::kExhaustive) {  // continuous, fd, stochastic: local searches from coarse starts
    const int n = options.coarse_nodes > 0 ? options.coarse_nodes : auto_coarse_nodes(k_free);
    const ExhaustiveResult coarse = discrete_search(pr, n, options.starts, options);
    plan.discrete_nodes = static_cast<int>(coarse.nodes.points.size());
    plan.discrete_subsets = static_cast<long long>(coarse.counters.subsets_enumerated);
    if (coarse.feasible) plan.seed_quality = coarse.best.front().quality;
    // Phase 2's bar: n of m starts and the best value so far (Ipopt runs for seconds each).
    ProgressBar bar("local optimisations (" + std::string(to_string(options.method)) + ")", coarse.best.size(), !options.quiet);
    double best_so_far = kInf;
    const auto step = [&](double q, const char* unit) {
      if (q < best_so_far) best_so_far = q;
      char note[64];
      std::snprintf(note, sizeof note, "%zu/%zu, best %.5g %s", plan.local_optima.size(), coarse.best.size(), best_so_far, unit);
      bar.set_note(std::isfinite(best_so_far) ? note : "");
      bar.add(1);
      bar.redraw();
    };
    for (const ExhaustiveGrasp& c : coarse.best) {
      if (options.objective == PlanObjective::kStiffness) {
        LocalOptimum lo;
        double cost = kInf;
        lo.points = compass_search(pr, c.points, cost, ws, lo.iterations);
        lo.converged = std::isfinite(cost);
        lo.status = lo.converged ? "compass-search" : "no-stable-start";
        lo.nlp_value = cost;
        plan.local_optima.push_back(lo);
        plan.local_quality.push_back(cost);
        finals.push_back(lo.points);
        step(cost, "m/N");
        continue;
      }
      const auto t_start = std::chrono::steady_clock::now();
      LocalOptimum lo = local_search(pr, c.points, options, ws, plan.local_optima.size());
      lo.seconds = seconds_since(t_start);
      // (fd and stochastic never leave their start for worse, converged or out of budget)
      double q = lo.converged || options.method != PlanMethod::kContinuous ? exact_quality(pr, lo.points, ws) : kInf;
      // A start that did not converge, or whose optimum the exact evaluation refuses or finds
      // worse, keeps its start; a refusal is reported with its reason, never silent.
      const double q_start = exact_quality(pr, c.points, ws);
      if (lo.converged && !std::isfinite(q)) {
        const std::string why = layout_violation(pr, lo.points);
        lo.rejected = why.empty() ? "infeasible or unstable under the exact evaluation" : why;
      } else if (lo.converged && q > q_start) {
        lo.rejected = "worse than its start under the exact evaluation";
      }
      if (!(q <= q_start)) { lo.points = c.points; q = q_start; }
      plan.local_optima.push_back(lo);
      plan.local_quality.push_back(q);
      finals.push_back(lo.points);
      step(q, "N");
    }
    bar.finish();
    for (size_t s = 0; s < plan.local_quality.size(); ++s)
      if (std::isfinite(plan.local_quality[s]) &&
          (plan.winner < 0 || plan.local_quality[s] < plan.local_quality[static_cast<size_t>(plan.winner)]))
        plan.winner = static_cast<int>(s);
    if (plan.winner >= 0) plan.points = finals[static_cast<size_t>(plan.winner)];
    if (preload) {
      // The linf optima that hold are the preload program's starts, best first.
      std::vector<size_t> order;
      for (size_t s = 0; s < finals.size(); ++s)
        if (std::isfinite(plan.local_quality[s])) order.push_back(s);
      std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return plan.local_quality[a] < plan.local_quality[b]; });
      std::vector<std::vector<SurfacePoint>> layouts;
      for (size_t s : order) layouts.push_back(finals[s]);
      plan_preload(pr, layouts, true, options, plan);
    }
  } else {
    // Keep a few: the best discrete grasp may be unstable, and an unstable one never wins.
    // Stiffness objective: the force-optimal subsets are its candidates (keep more of them).
    const bool stiff = options.objective == PlanObjective::kStiffness;
    const ExhaustiveResult ex = discrete_search(pr, options.exhaustive_nodes, stiff ? 32 : 4, options);
    plan.discrete_nodes = static_cast<int>(ex.nodes.points.size());
    plan.discrete_subsets = static_cast<long long>(ex.counters.subsets_enumerated);
    double best_cost = kInf;
    for (const ExhaustiveGrasp& g : ex.best) {
      if (stiff) {
        const double c = stiffness_cost(pr, g.points, ws);
        if (c < best_cost) { best_cost = c; plan.points = g.points; plan.seed_quality = g.quality; }
        continue;
      }
      if (!std::isfinite(exact_quality(pr, g.points, ws))) continue;
      if (preload) {
        finals.push_back(g.points);
        if (!std::isfinite(plan.seed_quality)) plan.seed_quality = g.quality;
        continue;
      }
      plan.seed_quality = g.quality;
      plan.points = g.points;
      break;
    }
    if (preload) plan_preload(pr, finals, false, options, plan);  // setpoints of the discrete layouts
  }
  if (plan.points.empty()) {
    plan.found = false;
    plan.message = preload && !finals.empty()
                       ? "no executable preload: no layout holds every load stuck at one set of setpoints within the friction "
                         "safety factor and the damage limit"
                       : "no feasible grasp: " +
                             explain_no_grasp(pr,
                                              options.method == PlanMethod::kExhaustive ? options.exhaustive_nodes
                                              : options.coarse_nodes > 0                ? options.coarse_nodes
                                                                                        : auto_coarse_nodes(k_free),
                                              options);
    plan.seconds = seconds_since(t0);
    return plan;
  }
  const std::shared_ptr<const Surface> surf = object_surface(pr.object);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& sp : plan.points)
    plan.uv_rad.push_back(surf->superquadric() ? surface_coordinates(*surf->superquadric(), sp.p_B_m) : Eigen::Vector2d(nan, nan));
  plan.model = make_grasp_model(pr, plan.points);
  plan.evaluation = evaluate_grasp(plan.model, EvalOptions{}, ws);
  if (preload) {
    // Judged at what the hand holds: the synthesised setpoints, stability at the settled grasp.
    const PreloadCandidate& w = plan.preload_optima[static_cast<size_t>(plan.preload_winner)].result;
    judge_hold(pr, w.preload_N, plan);
    std::vector<double> settled;
    for (const auto& c : plan.hold.prediction.unloaded.contacts) settled.push_back(c.fn_N);
    plan.stability = assess_stability_at(plan.model, settled);
    if (plan.hold.stability.evaluated || plan.hold.stability.unstable_loads > 0) {
      // What the hand holds: every load's state, partial slip included (the snap scale stays the
      // settled grasp's).
      plan.stability.evaluated = true;
      plan.stability.stable = plan.hold.stability.stable;
      plan.stability.min_eigenvalue = plan.hold.stability.min_eigenvalue_N_per_m;
    }
    plan.found = plan.hold.executable && (!plan.stability.evaluated || plan.stability.stable);
    if (!plan.hold.executable) plan.message = "the best preload does not hold under the exact evaluation: " + w.why;
    else if (!plan.found) plan.message = "the best layout is not stable at its preload (grasp stiffness not positive definite)";
  } else {
    judge_hold(pr, default_setpoints_N(plan.evaluation, static_cast<size_t>(pr.k)), plan);
    plan.stability = assess_stability(plan.model, plan.evaluation);
    plan.found = plan.evaluation.feasible && (!plan.stability.evaluated || plan.stability.stable);
    if (!plan.evaluation.feasible) {
      plan.message = "the best layout is not feasible under the exact evaluation";
      for (const LoadResult& l : plan.evaluation.loads)
        if (!l.feasible && !l.reason.empty()) {
          plan.message += ": under load " + l.label + " " + l.reason;
          break;
        }
    }
    else if (!plan.found) plan.message = "the best layout is not stable (its grasp stiffness is not positive definite)";
  }
  plan.seconds = seconds_since(t0);
  return plan;
}

}  // namespace softgrasp

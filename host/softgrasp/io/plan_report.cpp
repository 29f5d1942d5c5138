#include "softgrasp/io/plan_report.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "softgrasp/common/error.hpp"
#include "softgrasp/grasp/hold_prediction.hpp"
#include "softgrasp/io/format.hpp"
#include "softgrasp/io/hand_input.hpp"
#include "softgrasp/io/report.hpp"
#include "softgrasp/io/build_info.hpp"

namespace softgrasp {
namespace {

// The finger setpoint P0_i of contact i: a preload plan's synthesised one; for linf and l2 the
// largest normal force any load asks of the contact (default_setpoints_N).
double planned_fn(const Plan& plan, size_t i) {
  if (plan.hold.evaluated && i < plan.hold.setpoints_N.size()) return plan.hold.setpoints_N[i];
  return default_setpoints_N(plan.evaluation, i + 1)[i];
}

double peak_fn(const Plan& plan, size_t i) {
  if (plan.hold.evaluated && i < plan.hold.prediction.peak_fn_N.size()) return plan.hold.prediction.peak_fn_N[i];
  return std::numeric_limits<double>::quiet_NaN();
}

const char* objective_word(const PlanSetup& setup) {
  switch (setup.options.objective) {
    case PlanObjective::kStiffness: return "stiffness";
    case PlanObjective::kPreload: return "preload";
    case PlanObjective::kForce: break;
  }
  return to_string(setup.problem.criterion);
}

// The plan at its setpoints (PlanHold) beside eq. 3.4's per-load optimum of its layout.
nlohmann::json hold_json(const PlanSetup& setup, const Plan& plan) {
  const PlanHold& h = plan.hold;
  const HoldPrediction& p = h.prediction;
  nlohmann::json j = {{"value_N", json_number(h.value_N)},
                      {"linf_value_N", json_number(plan.evaluation.quality)},
                      {"setpoints", setup.options.objective == PlanObjective::kPreload ? "preload synthesis (one set for every load)"
                                                                                     : "eq. 3.4 per-contact maximum over the loads"},
                      {"setpoints_N", p.preload_N},
                      {"friction_safety", setup.problem.friction_safety},
                      {"hand", hand_schema_json(setup.problem.hand)},
                      {"executable", h.executable},
                      {"all_stuck", p.all_stuck && p.unloaded.stuck},
                      {"all_held", p.all_held},
                      {"held", p.held},
                      {"within_damage", p.all_within_damage},
                      {"max_friction_use", h.max_friction_use},
                      {"slip_margin", json_number(p.slip_margin)},
                      {"damage_margin", json_number(plan.evaluation.margin)},
                      {"peak_pressure_Pa", p.peak_p0_Pa}};
  if (p.slip_margin_load >= 0) j["slip_margin_load"] = setup.problem.loads[static_cast<size_t>(p.slip_margin_load)].label;
  return j;
}

}  // namespace

nlohmann::json object_schema_json(const GraspObject& o) {
  nlohmann::json j;
  j["name"] = o.name;
  const nlohmann::json shape = object_surface(o)->schema_json();
  for (const auto& [k, v] : shape.items()) j[k] = v;
  if (o.material) j["material"] = {{"E_Pa", o.material->E_Pa}, {"nu", o.material->nu}};
  if (o.mass_kg) j["mass_kg"] = *o.mass_kg;
  if (o.mu) j["mu"] = *o.mu;
  nlohmann::json d = nlohmann::json::object();
  if (std::isfinite(o.damage.max_pressure_Pa)) d["max_pressure_Pa"] = o.damage.max_pressure_Pa;
  if (std::isfinite(o.damage.max_normal_force_N)) d["max_normal_force_N"] = o.damage.max_normal_force_N;
  if (!d.empty()) j["damage"] = d;
  return j;
}

nlohmann::json fingertip_schema_json(const Fingertip& t) {
  nlohmann::json j;
  j["radius_m"] = t.radius_m;
  if (t.material.rigid()) j["material"] = "rigid";
  else j["material"] = {{"E_Pa", t.material.E_Pa}, {"nu", t.material.nu}};
  return j;
}

const nlohmann::json& eval_input_of(const nlohmann::json& doc) {
  if (doc.is_object() && doc.contains("format")) {
    if (!doc["format"].is_string() || doc["format"].get<std::string>() != kPlanFormat)
      throw InputError("format", std::string("unknown document format (expected ") + kPlanFormat + ")");
    if (!doc.contains("input") || !doc["input"].is_object())
      throw InputError("input", "a plan document needs its input part (the planned grasp in the eval schema)");
    return doc["input"];
  }
  return doc;
}

nlohmann::json plan_json(const PlanSetup& setup, const Plan& plan) {
  const SynthesisProblem& pr = setup.problem;
  // Reuse eval's document for the shared fields, from an EvalSetup of the planned grasp.
  EvalSetup es;
  es.object = pr.object;
  es.fingertip = pr.tip;
  es.fingertip_name = setup.fingertip_name;
  es.model = plan.model;
  for (size_t i = 0; i < plan.points.size(); ++i) {
    std::ostringstream s;
    if (plan.uv_rad[i].allFinite()) s << "surface (" << plan.uv_rad[i][0] << ", " << plan.uv_rad[i][1] << ")";
    else s << "planned on the " << object_surface(pr.object)->kind();
    es.contact_sources.push_back(s.str());
  }
  es.hand = pr.hand;
  es.hand_given = true;
  es.friction_safety = pr.friction_safety;
  HoldView hv;
  if (plan.hold.evaluated) {
    es.preload_N = plan.hold.setpoints_N;
    hv.prediction = plan.hold.prediction;
    if (plan.hold.stability.evaluated || plan.hold.stability.unstable_loads > 0) hv.stability = plan.hold.stability;
    hv.setpoints_given = true;
  } else {
    hv.why_not = "a contact has no Hertz data (give the object's material)";
  }
  nlohmann::json j = plan.found || !plan.points.empty() ? evaluation_json(es, plan.evaluation, hv) : nlohmann::json::object();
  j["format"] = kPlanFormat;
  j["softgrasp"] = build_info_json();
  j["method"] = to_string(plan.method);
  j["objective"] = objective_word(setup);
  // The criterion the plan was chosen by (stiffness, preload, linf, l2); its forces (quality,
  // loads[]) are eq. 3.4's under force_criterion.
  j["criterion"] = objective_word(setup);
  j["force_criterion"] = to_string(pr.criterion);
  j["warnings"] = plan.found ? plan_warnings(setup, plan) : std::vector<std::string>{};
  j["found"] = plan.found;
  if (!plan.found) j["message"] = plan.message;
  j["k"] = pr.k;
  j["seconds"] = plan.seconds;
  nlohmann::json cs = nlohmann::json::array();
  for (size_t i = 0; i < plan.points.size(); ++i) {
    const GraspContact& c = plan.model.contacts[i];
    const double fn = planned_fn(plan, i);
    nlohmann::json cj = {{"point_m", json_vector(plan.points[i].p_B_m)}, {"push_dir", json_vector(c.frame.n_B)},
                         {"mu", c.frame.mu}, {"model", c.model == ContactModel::kSoft ? "soft" : "point"},
                         {"normal_force_limit_N", json_number(c.frame.fn_max_N)}, {"planned_normal_force_N", fn},
                         {"penetration_setpoint_m", json_number(penetration_setpoint_m(c, fn))},
                         {"peak_normal_force_N", json_number(peak_fn(plan, i))}};
    if (plan.uv_rad[i].allFinite()) cj["surface"] = json_vector(plan.uv_rad[i]);  // superquadric objects only
    cs.push_back(cj);
  }
  j["contacts"] = cs;
  nlohmann::json lo = nlohmann::json::array();
  for (size_t s = 0; s < plan.local_optima.size(); ++s) {
    const LocalOptimum& o = plan.local_optima[s];
    lo.push_back({{"status", o.status}, {"converged", o.converged}, {"nlp_value", json_number(o.nlp_value)},
                  {"quality", json_number(plan.local_quality[s])}, {"iterations", o.iterations}, {"rounds", o.rounds},
                  {"active_loads", o.active_loads}, {"restarts", o.restarts}, {"seconds", o.seconds}});
    if (!o.rejected.empty()) lo.back()["rejected"] = o.rejected;
  }
  j["local_optima"] = lo;
  if (plan.hold.evaluated) j["preload"] = hold_json(setup, plan);
  if (setup.options.objective == PlanObjective::kPreload) {
    nlohmann::json po = nlohmann::json::array();
    for (const PreloadOptimum& o : plan.preload_optima) {
      nlohmann::json e = {{"status", o.status}, {"converged", o.converged}, {"nlp_value", json_number(o.nlp_value)},
                          {"start_value_N", json_number(o.start.value_N)}, {"value_N", json_number(o.result.value_N)},
                          {"executable", o.result.executable}, {"iterations", o.iterations}};
      if (!o.result.executable) e["why"] = o.result.why;
      po.push_back(e);
    }
    j["preload_optima"] = po;
    j["preload_winner"] = plan.preload_winner;
  }
  j["winner"] = plan.winner;
  j["discrete_search"] = {{"nodes", plan.discrete_nodes}, {"subsets", plan.discrete_subsets}, {"best_quality", json_number(plan.seed_quality)}};
  // The planned grasp as eval input.
  nlohmann::json in;
  in["object"] = object_schema_json(pr.object);
  in["fingertip"] = fingertip_schema_json(pr.tip);
  nlohmann::json ic = nlohmann::json::array();
  for (size_t i = 0; i < plan.points.size(); ++i) {
    nlohmann::json cj = {{"mu", pr.mu}, {"model", pr.model == ContactModel::kSoft ? "soft" : "point"}};
    if (plan.hold.evaluated) cj["preload_N"] = planned_fn(plan, i);  // the finger's setpoint P0_i
    if (plan.uv_rad[i].allFinite()) {
      cj["surface"] = json_vector(plan.uv_rad[i]);
    } else {  // mesh, composite: the point and its push direction (eval takes the curvature at the closest point)
      cj["point_m"] = json_vector(plan.points[i].p_B_m);
      cj["push_dir"] = json_vector(Eigen::Vector3d(-plan.points[i].n_B));
    }
    ic.push_back(cj);
  }
  in["contacts"] = ic;
  nlohmann::json il = nlohmann::json::array();
  for (const auto& l : pr.loads) il.push_back({{"wrench", json_vector(l.w_B)}, {"label", l.label}});
  in["loads"] = il;
  in["criterion"] = to_string(pr.criterion);
  in["hand"] = hand_schema_json(pr.hand);
  in["safety"] = {{"friction", pr.friction_safety}};
  j["input"] = in;
  return j;
}

std::vector<std::string> plan_warnings(const PlanSetup& setup, const Plan& plan) {
  std::vector<std::string> w;
  const GraspEvaluation& ev = plan.evaluation;
  if (std::isfinite(ev.margin) && ev.margin < kSmallDamageMargin)
    w.push_back("damage margin only " + format_number("%.3g", ev.margin) + " x: the worst load's forces are within " +
                format_number("%.0f", 100 * (1 - 1 / ev.margin)) + " % of the bruise limit; a firmer load or a setpoint error bruises");
  if (setup.options.objective == PlanObjective::kStiffness && std::isfinite(plan.seed_quality) && plan.seed_quality > 0 &&
      ev.quality > 1.5 * plan.seed_quality)
    w.push_back("criterion stiffness: the stiffest grasp needs " + format_number("%.4g", ev.quality) + " N under its worst load, " +
                format_number("%.3g", ev.quality / plan.seed_quality) + " x the " + format_number("%.4g", plan.seed_quality) +
                " N of the force-optimal grasp the discrete search found (criterion " + to_string(setup.problem.criterion) +
                " would use less force)");
  return w;
}

std::string plan_table(const PlanSetup& setup, const Plan& plan) {
  std::ostringstream o;
  const SynthesisProblem& pr = setup.problem;
  o << "plan       " << pr.k << " contacts on " << pr.object.name << ", method " << to_string(plan.method) << ", "
    << pr.loads.size() << " loads, criterion " << objective_word(setup) << ", mu " << pr.mu << "\n";
  if (!plan.found) {
    // The planner's own "no feasible grasp: <why>" says it; other messages need the preface.
    o << "result     " << (plan.message.rfind("no feasible grasp", 0) == 0 ? "" : "no feasible, stable grasp found: ") << plan.message
      << "\n";
    return o.str();
  }
  o << "\ncontact  surface (eta, omega) rad   point_m                     push_dir                planned_fn_N  setpoint_m   limit_N   peak_fn_N\n";
  for (size_t i = 0; i < plan.points.size(); ++i) {
    const GraspContact& c = plan.model.contacts[i];
    const double fn = planned_fn(plan, i);
    char b[300], uv[64];
    if (plan.uv_rad[i].allFinite()) std::snprintf(uv, sizeof uv, "% .4f % .4f", plan.uv_rad[i][0], plan.uv_rad[i][1]);
    else std::snprintf(uv, sizeof uv, "  -        -   ");  // a mesh or composite has no (eta, omega)
    std::snprintf(b, sizeof b, "%-7zu  %s           % .4f % .4f % .4f   % .3f % .3f % .3f   %-12.4g  %-11s  %-8s  %s\n", i, uv, plan.points[i].p_B_m[0], plan.points[i].p_B_m[1],
                  plan.points[i].p_B_m[2], c.frame.n_B[0], c.frame.n_B[1], c.frame.n_B[2], fn,
                  format_number("%.4g", penetration_setpoint_m(c, fn)).c_str(), format_number("%.4g", c.frame.fn_max_N).c_str(),
                  format_number("%.4g", peak_fn(plan, i)).c_str());
    o << b;
  }
  const GraspEvaluation& ev = plan.evaluation;
  o << "\nquality    " << format_number("%.6g", ev.quality) << " N (eq. 3.4: every load its own cheapest forces";
  if (ev.worst_load >= 0) o << "; worst load: " << ev.loads[static_cast<size_t>(ev.worst_load)].label;
  o << ")\n";
  const PlanHold& h = plan.hold;
  if (h.evaluated) {
    const bool syn = setup.options.objective == PlanObjective::kPreload;
    o << "preload    " << format_number("%.6g", h.value_N) << " N: the largest normal force any contact reaches at "
      << (syn ? "the planned setpoints" : "eq. 3.4's setpoints") << " (" << format_number("%.3g", h.value_N / ev.quality)
      << " x quality), hand " << pr.hand.name << ", friction safety " << pr.friction_safety << "; "
      << (h.executable ? "every load held stuck" : "NOT executable: " + (h.prediction.all_held ? std::string("friction use or damage limit") : std::to_string(h.prediction.loads.size() - static_cast<size_t>(h.prediction.held)) + " loads not held"))
      << ", max friction use " << format_number("%.3f", h.max_friction_use) << "\n";
    o << "slip       margin " << format_number("%.4g", h.prediction.slip_margin) << " x the load set held stuck at the setpoints";
    if (h.prediction.slip_margin_load >= 0) o << " (limiting load: " << pr.loads[static_cast<size_t>(h.prediction.slip_margin_load)].label << ")";
    o << "\n";
  }
  o << "damage     margin " << (std::isinf(ev.margin) ? std::string("unbounded (no damage limit binds)") : format_number("%.4g", ev.margin) + " x the load set (eq. 3.4's forces)") << "\n";
  if (plan.hold.stability.evaluated || plan.hold.stability.unstable_loads > 0)
    o << "stability  " << plan.hold.stability.summary << " (partial slip softens a contact)\n";
  else if (plan.stability.evaluated)
    o << "stability  " << (plan.stability.stable ? "stable" : "NOT stable") << ", smallest stiffness eigenvalue "
      << format_number("%.4g", plan.stability.min_eigenvalue) << ", snaps at " << format_number("%.3g", plan.stability.snap_scale) << " x the preload\n";
  if (!plan.local_optima.empty()) {
    o << "starts     ";
    for (size_t s = 0; s < plan.local_optima.size(); ++s)
      o << (s ? ", " : "") << format_number("%.5g", plan.local_quality[s]) << (static_cast<int>(s) == plan.winner ? " (won)" : "")
        << (plan.local_optima[s].converged ? "" : " [" + plan.local_optima[s].status + "]")
        << (plan.local_optima[s].rejected.empty() ? "" : " [optimum refused]");
    o << (setup.options.objective == PlanObjective::kStiffness ? "  m/N (1/Q, stiffness objective)\n" : "  N\n");
    for (size_t s = 0; s < plan.local_optima.size(); ++s)
      if (!plan.local_optima[s].rejected.empty())
        o << "           start " << s << ": its optimum (" << format_number("%.5g", plan.local_optima[s].nlp_value)
          << " N in the program) was refused: " << plan.local_optima[s].rejected << "; the start's layout is kept\n";
  }
  if (!plan.preload_optima.empty()) {
    o << "preloads   ";
    for (size_t s = 0; s < plan.preload_optima.size(); ++s) {
      const PreloadOptimum& po = plan.preload_optima[s];
      o << (s ? ", " : "") << format_number("%.5g", po.result.value_N) << " from " << format_number("%.5g", po.start.value_N)
        << (static_cast<int>(s) == plan.preload_winner ? " (won)" : "") << (po.converged ? "" : " [" + po.status + "]");
    }
    o << "  N (preload program from each linf optimum: result from start)\n";
  }
  o << "search     " << plan.discrete_nodes << " nodes, " << plan.discrete_subsets << " subsets, best discrete "
    << format_number("%.5g", plan.seed_quality) << " N; " << format_number("%.3f", plan.seconds) << " s\n";
  for (const std::string& w : plan_warnings(setup, plan)) o << "warning    " << w << "\n";
  return o.str();
}

}  // namespace softgrasp

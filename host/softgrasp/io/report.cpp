#include "softgrasp/io/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <numeric>
#include <sstream>

#include "softgrasp/io/format.hpp"
#include "softgrasp/io/hand_input.hpp"
#include "softgrasp/io/presets.hpp"
#include "softgrasp/synthesis/planner.hpp"
#include "softgrasp/io/build_info.hpp"

namespace softgrasp {
namespace {

const char* model_name(ContactModel m) { return m == ContactModel::kSoft ? "soft" : "point"; }

nlohmann::json load_hold_json(const LoadHoldPrediction& l) {
  const LoadResponse& r = l.response;
  nlohmann::json j = {{"held", r.held}, {"stuck", r.stuck}, {"status", to_string(r.status)},
                      {"slip_scale", json_number(l.slip_scale)}, {"max_friction_use", r.max_friction_use},
                      {"displacement_m", r.displacement_m}, {"rotation_rad", r.rotation_rad}, {"max_slip_m", r.max_slip_m},
                      {"within_damage", r.within_damage}};
  if (!r.held) j["reason"] = r.reason;
  nlohmann::json cs = nlohmann::json::array();
  for (const ContactResponse& c : r.contacts)
    cs.push_back({{"normal_force_N", c.fn_N}, {"tangential_force_N", c.ft_N}, {"torsion_Nm", c.m_n_Nm},
                  {"friction_use", c.friction_use}, {"lost", c.lost}, {"sliding", c.at_limit}, {"max_pressure_Pa", c.p0_Pa}});
  j["contacts"] = cs;
  return j;
}

}  // namespace

HoldView hold_view(const EvalSetup& setup, const GraspEvaluation& ev) {
  HoldView v;
  v.setpoints_given = !setup.preload_N.empty();
  v.prediction = predict_grasp_hold(setup.model, setup.hand, setup.preload_N, ev, v.why_not);
  bool curved = true;
  for (const GraspContact& c : setup.model.contacts) curved = curved && c.has_curvature;
  if (v.prediction && curved) v.stability = assess_hold_stability(setup.model, setup.hand, *v.prediction, setup.model.loads);
  return v;
}

nlohmann::json hold_json(const EvalSetup& setup, const HoldView& hold) {
  nlohmann::json j;
  j["evaluated"] = hold.prediction.has_value();
  j["hand"] = hand_schema_json(setup.hand);
  j["friction_safety"] = setup.friction_safety;
  if (!hold.prediction) {
    j["reason"] = hold.why_not;
    return j;
  }
  const HoldPrediction& p = *hold.prediction;
  j["setpoints_N"] = p.preload_N;
  j["setpoints_source"] = hold.setpoints_given ? "preload_N" : "eq. 3.4 (largest normal force per contact over the loads)";
  j["loads_held"] = p.held;
  j["loads"] = p.loads.size();
  j["all_held"] = p.all_held;
  j["all_stuck"] = p.all_stuck;
  j["slip_margin"] = json_number(p.slip_margin);
  j["slip_margin_load"] = p.slip_margin_load;
  j["safety_kept"] = p.slip_margin >= setup.friction_safety;
  j["max_friction_use"] = p.max_friction_use;
  j["peak_normal_force_N"] = p.peak_fn_N;
  j["peak_pressure_Pa"] = p.peak_p0_Pa;
  j["within_damage"] = p.all_within_damage;
  if (hold.stability) {
    const HoldStability& st = *hold.stability;
    j["near_slip_contacts"] = st.near_slip_contacts;
    j["stability"] = {{"evaluated", st.evaluated}, {"stable", st.stable}, {"unstable_loads", st.unstable_loads},
                      {"worst_load", st.worst_load}, {"min_eigenvalue_N_per_m", json_number(st.min_eigenvalue_N_per_m)},
                      {"near_slip_use", st.near_slip_use}, {"summary", st.summary}};
  }
  j["unloaded"] = {{"status", to_string(p.unloaded.status)}, {"displacement_m", p.unloaded.displacement_m},
                   {"normal_force_N", [&] {
                      std::vector<double> f;
                      for (const ContactResponse& c : p.unloaded.contacts) f.push_back(c.fn_N);
                      return f;
                    }()}};
  return j;
}

nlohmann::json evaluation_json(const EvalSetup& setup, const GraspEvaluation& ev, const HoldView& hold) {
  nlohmann::json j;
  j["softgrasp"] = build_info_json();
  j["feasible"] = ev.feasible;
  j["criterion"] = to_string(ev.criterion);
  j["quality"] = json_number(ev.quality);
  j["quality_unit"] = "N";
  j["worst_load"] = ev.worst_load;
  j["damage_margin"] = json_number(ev.margin);
  j["damage_margin_unbounded"] = std::isinf(ev.margin) && ev.margin > 0;
  j["hold"] = hold_json(setup, hold);
  if (hold.prediction) j["slip_margin"] = json_number(hold.prediction->slip_margin);
  const PlanStability st = assess_stability(setup.model, ev);
  j["stability"] = {{"evaluated", st.evaluated}, {"stable", st.stable}, {"min_eigenvalue", st.min_eigenvalue},
                    {"snap_scale", json_number(st.snap_scale)}, {"stiffness_quality_N_per_m", st.stiffness_quality}};
  if (setup.object) {
    const ObjectSpec& o = *setup.object;
    nlohmann::json oj;
    oj["name"] = o.name;
    const std::shared_ptr<const Surface> surf = object_surface(o);
    if (surf->superquadric()) {
      oj["semi_axes_m"] = json_vector(o.shape.semi_axes_m);
      oj["exponents"] = {o.shape.e1, o.shape.e2};
    } else {
      const nlohmann::json shape = surf->schema_json();
      for (const auto& [k, v] : shape.items()) oj[k] = v;
    }
    if (o.material) oj["material"] = {{"E_Pa", json_number(o.material->E_Pa)}, {"nu", o.material->nu}};
    if (o.mass_kg) oj["mass_kg"] = *o.mass_kg;
    oj["damage"] = {{"max_pressure_Pa", json_number(o.damage.max_pressure_Pa)},
                    {"max_normal_force_N", json_number(o.damage.max_normal_force_N)}};
    j["object"] = oj;
  }
  j["fingertip"] = {{"name", setup.fingertip_name}, {"radius_m", json_number(setup.fingertip.radius_m)},
                    {"E_Pa", json_number(setup.fingertip.material.E_Pa)}, {"nu", setup.fingertip.material.nu}};
  nlohmann::json cs = nlohmann::json::array();
  for (size_t i = 0; i < setup.model.contacts.size(); ++i) {
    const GraspContact& c = setup.model.contacts[i];
    cs.push_back({{"point_m", json_vector(c.frame.p_B_m)}, {"push_dir", json_vector(c.frame.n_B)}, {"mu", c.frame.mu},
                  {"model", model_name(c.model)}, {"normal_force_limit_N", json_number(c.frame.fn_max_N)},
                  {"source", setup.contact_sources[i]}});
  }
  j["contacts"] = cs;
  nlohmann::json ls = nlohmann::json::array();
  for (const LoadResult& l : ev.loads) {
    nlohmann::json lj;
    lj["label"] = l.label;
    lj["wrench"] = json_vector(l.w_B);
    lj["feasible"] = l.feasible;
    lj["value"] = json_number(l.value);
    if (!l.feasible) lj["reason"] = l.reason;
    nlohmann::json pc = nlohmann::json::array();
    for (const ContactResult& c : l.contacts) {
      nlohmann::json cj;
      cj["force_N"] = json_vector(c.f_B_N);
      cj["normal_force_N"] = c.fn_N;
      cj["torsion_Nm"] = c.m_n_Nm;
      if (std::isfinite(c.penetration_m)) {
        cj["penetration_m"] = c.penetration_m;
        cj["max_pressure_Pa"] = c.max_pressure_Pa;
        cj["contact_semi_axes_m"] = {c.contact_a_m, c.contact_b_m};
      }
      pc.push_back(cj);
    }
    lj["contacts"] = pc;
    const size_t li = ls.size();
    if (hold.prediction && li < hold.prediction->loads.size()) lj["hold"] = load_hold_json(hold.prediction->loads[li]);
    ls.push_back(lj);
  }
  j["loads"] = ls;
  return j;
}

std::string evaluation_table(const EvalSetup& setup, const GraspEvaluation& ev, const HoldView& hold) {
  std::ostringstream o;
  if (setup.object) {
    const ObjectSpec& ob = *setup.object;
    const std::shared_ptr<const Surface> surf = object_surface(ob);
    if (surf->superquadric())
      o << "object     " << ob.name << ": superquadric semi-axes " << format_number("%.4g", ob.shape.semi_axes_m[0]) << " "
        << format_number("%.4g", ob.shape.semi_axes_m[1]) << " " << format_number("%.4g", ob.shape.semi_axes_m[2]) << " m, exponents "
        << ob.shape.e1 << " " << ob.shape.e2;
    else
      o << "object     " << ob.name << ": " << surf->kind() << " " << nlohmann::json(surf->schema_json()).begin().value().dump() << ", volume "
        << format_number("%.4g", surf->volume_m3()) << " m^3, extent " << format_number("%.4g", surf->extent_m()) << " m";
    if (ob.mass_kg) o << ", mass " << format_number("%.4g", *ob.mass_kg) << " kg";
    o << "\n";
    if (ob.material) o << "material   E = " << format_number("%.4g", ob.material->E_Pa) << " Pa, nu = " << ob.material->nu << "\n";
    o << "damage     max pressure " << format_number("%.4g", ob.damage.max_pressure_Pa) << " Pa, max normal force "
      << format_number("%.4g", ob.damage.max_normal_force_N) << " N\n";
  }
  o << "fingertip  " << setup.fingertip_name << ": radius " << format_number("%.4g", setup.fingertip.radius_m) << " m, E = "
    << format_number("%.4g", setup.fingertip.material.E_Pa) << " Pa\n";
  o << "criterion  " << to_string(ev.criterion) << (ev.criterion == Criterion::kLinf ? " (largest normal force)" : " (sum of contact force norms)")
    << ", " << ev.loads.size() << " loads\n\n";

  o << "contact  point_m                      push_dir                  mu    model  limit_N\n";
  for (size_t i = 0; i < setup.model.contacts.size(); ++i) {
    const ContactFrame& f = setup.model.contacts[i].frame;
    char b[200];
    std::snprintf(b, sizeof b, "%-7zu  % .4f % .4f % .4f   % .3f % .3f % .3f   %-5.3g %-6s %s\n", i, f.p_B_m[0], f.p_B_m[1],
                  f.p_B_m[2], f.n_B[0], f.n_B[1], f.n_B[2], f.mu, model_name(setup.model.contacts[i].model),
                  format_number("%.4g", f.fn_max_N).c_str());
    o << b;
  }

  // Loads, worst first (ten of them; --json has all).
  std::vector<size_t> order(ev.loads.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const double va = ev.loads[a].feasible ? ev.loads[a].value : kInf, vb = ev.loads[b].feasible ? ev.loads[b].value : kInf;
    return va > vb;
  });
  const size_t shown = std::min<size_t>(order.size(), 10);
  const HoldPrediction* hp = hold.prediction ? &*hold.prediction : nullptr;
  o << "\nload                 wrench_N_Nm                                        value_N   status" << (hp ? "  use   held" : "") << "\n";
  for (size_t r = 0; r < shown; ++r) {
    const LoadResult& l = ev.loads[order[r]];
    char b[300];
    std::snprintf(b, sizeof b, "%-20s [% .3g % .3g % .3g | % .3g % .3g % .3g]", l.label.c_str(), l.w_B[0], l.w_B[1], l.w_B[2],
                  l.w_B[3], l.w_B[4], l.w_B[5]);
    o << b;
    const int pad = 70 - static_cast<int>(std::string(b).size());
    char st[64];
    std::snprintf(st, sizeof st, "%-8s", format_number("%.4g", l.value).c_str());
    o << std::string(pad > 1 ? pad : 1, ' ') << st << "  " << std::left << std::setw(6) << (l.feasible ? "ok" : to_string(l.status));
    if (hp && order[r] < hp->loads.size()) {
      const LoadResponse& lr = hp->loads[order[r]].response;
      char h[64];
      std::snprintf(h, sizeof h, "  %-5.2f %s", lr.max_friction_use, lr.held ? "yes" : "NO");
      o << h;
    }
    o << "\n";
    if (!l.feasible) o << "    why: " << l.reason << "\n";
    if (hp && order[r] < hp->loads.size() && !hp->loads[order[r]].response.held)
      o << "    at the setpoints: " << hp->loads[order[r]].response.reason << "\n";
  }
  if (order.size() > shown) o << "(" << order.size() - shown << " more loads; --json lists every one)\n";

  if (ev.worst_load >= 0 && ev.loads[static_cast<size_t>(ev.worst_load)].feasible) {
    const LoadResult& w = ev.loads[static_cast<size_t>(ev.worst_load)];
    o << "\nworst load " << w.label << ": contact forces\n";
    o << "contact  force_N (object frame)        fn_N     torsion_Nm  penetration_m  pressure_Pa  limit_N\n";
    for (size_t i = 0; i < w.contacts.size(); ++i) {
      const ContactResult& c = w.contacts[i];
      char b[240];
      std::snprintf(b, sizeof b, "%-7zu  % .4f % .4f % .4f   %-8.4g %-11.3g %-14s %-12s %s\n", i, c.f_B_N[0], c.f_B_N[1],
                    c.f_B_N[2], c.fn_N, c.m_n_Nm, format_number("%.4g", c.penetration_m).c_str(), format_number("%.4g", c.max_pressure_Pa).c_str(),
                    format_number("%.4g", c.fn_limit_N).c_str());
      o << b;
    }
  }
  o << "\nquality    " << (ev.feasible ? format_number("%.6g", ev.quality) + " N (worst load: " + ev.loads[static_cast<size_t>(ev.worst_load)].label + ")"
                                       : std::string("infeasible: some loads cannot be resisted"))
    << "\n";
  o << "damage margin  ";
  if (std::isinf(ev.margin)) o << "unbounded (no damage limit binds)\n";
  else o << format_number("%.4g", ev.margin) << " x the load set is still resisted by eq. 3.4's forces within the damage limit\n";
  if (hp) {
    o << "setpoints  ";
    for (size_t i = 0; i < hp->preload_N.size(); ++i) o << (i ? " " : "") << format_number("%.4g", hp->preload_N[i]);
    o << " N (" << (hold.setpoints_given ? "preload_N" : "eq. 3.4's largest normal force per contact") << "), hand " << setup.hand.name << "\n";
    o << "slip margin    ";
    if (std::isinf(hp->slip_margin)) o << "unbounded";
    else o << format_number("%.4g", hp->slip_margin) << " x the load set is held stuck at the setpoints";
    if (hp->slip_margin_load >= 0 && std::isfinite(hp->slip_margin)) o << " (load " << setup.model.loads[static_cast<size_t>(hp->slip_margin_load)].label << ")";
    o << (hp->slip_margin >= setup.friction_safety ? "; friction safety " : "; BELOW the friction safety ") << setup.friction_safety << "\n";
    o << "hold       " << hp->held << " of " << hp->loads.size() << " loads held at the setpoints (compliant response, hand " << setup.hand.name
      << "); largest friction use " << format_number("%.3g", hp->max_friction_use) << "; peak normal force ";
    for (size_t i = 0; i < hp->peak_fn_N.size(); ++i) o << (i ? " " : "") << format_number("%.4g", hp->peak_fn_N[i]);
    o << " N, peak pressure " << format_number("%.4g", hp->peak_p0_Pa) << " Pa" << (hp->all_within_damage ? "" : " (ABOVE the damage limit)") << "\n";
    if (hold.stability) o << "stability  at the setpoints (partial slip softens a contact): " << hold.stability->summary << "\n";
  } else if (!hold.why_not.empty()) {
    o << "hold       not predicted: " << hold.why_not << "\n";
  }
  const PlanStability st = assess_stability(setup.model, ev);
  if (st.evaluated && !hold.stability)
    o << "stiffness  " << (st.stable ? "stable" : "NOT stable") << " at the worst load's preload: smallest eigenvalue "
      << format_number("%.4g", st.min_eigenvalue) << " N/m, Lin-Burdick-Rimon quality " << format_number("%.4g", st.stiffness_quality)
      << " N/m, snaps at " << format_number("%.3g", st.snap_scale) << " x the preload\n";
  return o.str();
}

std::string presets_table() {
  std::ostringstream o;
  o << "Objects (use as object: {preset: NAME}):\n";
  for (const auto& p : object_presets()) {
    o << "\n" << p.name << " - " << p.description << "\n";
    for (const auto& s : p.sources) {
      char b[400];
      std::snprintf(b, sizeof b, "  %-26s %-20s %s\n", s.field.c_str(), s.value.c_str(), s.source.c_str());
      o << b;
    }
  }
  o << "\nFingertips (use as fingertip: {preset: NAME}; default " << kDefaultFingertip << "):\n";
  for (const auto& p : fingertip_presets()) {
    o << "\n" << p.name << " - " << p.description << "\n";
    for (const auto& s : p.sources) {
      char b[400];
      std::snprintf(b, sizeof b, "  %-26s %-20s %s\n", s.field.c_str(), s.value.c_str(), s.source.c_str());
      o << b;
    }
  }
  return o.str();
}

nlohmann::json presets_json() {
  nlohmann::json j;
  auto sources = [](const std::vector<Sourced>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& s : v) a.push_back({{"field", s.field}, {"value", s.value}, {"source", s.source}});
    return a;
  };
  for (const auto& p : object_presets()) {
    j["objects"].push_back({{"name", p.name}, {"description", p.description},
                            {"semi_axes_m", json_vector(p.shape.semi_axes_m)}, {"exponents", {p.shape.e1, p.shape.e2}},
                            {"E_Pa", p.material.E_Pa}, {"nu", p.material.nu}, {"mass_kg", p.mass_kg}, {"mu", p.mu},
                            {"damage", {{"max_pressure_Pa", json_number(p.damage.max_pressure_Pa)},
                                        {"max_normal_force_N", json_number(p.damage.max_normal_force_N)}}},
                            {"sources", sources(p.sources)}});
  }
  for (const auto& p : fingertip_presets()) {
    j["fingertips"].push_back({{"name", p.name}, {"description", p.description}, {"radius_m", p.tip.radius_m},
                               {"E_Pa", json_number(p.tip.material.E_Pa)}, {"nu", p.tip.material.nu},
                               {"sources", sources(p.sources)}});
  }
  return j;
}

}  // namespace softgrasp

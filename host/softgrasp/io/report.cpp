#include "softgrasp/io/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "softgrasp/io/format.hpp"
#include "softgrasp/io/presets.hpp"
#include "softgrasp/synthesis/planner.hpp"

namespace softgrasp {
namespace {

const char* model_name(ContactModel m) { return m == ContactModel::kSoft ? "soft" : "point"; }

}  // namespace

nlohmann::json evaluation_json(const EvalSetup& setup, const GraspEvaluation& ev) {
  nlohmann::json j;
  j["feasible"] = ev.feasible;
  j["criterion"] = to_string(ev.criterion);
  j["quality"] = json_number(ev.quality);
  j["quality_unit"] = "N";
  j["worst_load"] = ev.worst_load;
  j["margin"] = json_number(ev.margin);
  j["margin_unbounded"] = std::isinf(ev.margin) && ev.margin > 0;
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
    ls.push_back(lj);
  }
  j["loads"] = ls;
  return j;
}

std::string evaluation_table(const EvalSetup& setup, const GraspEvaluation& ev) {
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
  o << "\nload                 wrench_N_Nm                                        value_N   status\n";
  for (size_t r = 0; r < shown; ++r) {
    const LoadResult& l = ev.loads[order[r]];
    char b[300];
    std::snprintf(b, sizeof b, "%-20s [% .3g % .3g % .3g | % .3g % .3g % .3g]", l.label.c_str(), l.w_B[0], l.w_B[1], l.w_B[2],
                  l.w_B[3], l.w_B[4], l.w_B[5]);
    o << b;
    const int pad = 70 - static_cast<int>(std::string(b).size());
    o << std::string(pad > 1 ? pad : 1, ' ') << format_number("%.4g", l.value) << "   " << (l.feasible ? "ok" : to_string(l.status)) << "\n";
    if (!l.feasible) o << "    why: " << l.reason << "\n";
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
  o << "margin     ";
  if (std::isinf(ev.margin)) o << "unbounded (no damage limit binds)\n";
  else o << format_number("%.4g", ev.margin) << " x the load set is still resisted within the damage limit\n";
  const PlanStability st = assess_stability(setup.model, ev);
  if (st.evaluated)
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

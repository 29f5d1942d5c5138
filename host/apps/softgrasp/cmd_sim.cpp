// softgrasp sim SCENARIO --out DIR [--duration S] [--dt S] [--tolerance-m M] [--no-figure]: run the dynamic grasp simulator
// (proposal appendix A) on a scenario, write DIR/timeseries.csv and DIR/figure_a4.png.
// softgrasp sim --hold PLAN.json [--json] [--basin] [--out DIR]: validate a plan dynamically.
// A thin layer over host/softgrasp/sim (simulator.hpp's stepping API).
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "command.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/common/strfmt.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/plot.hpp"
#include "softgrasp/sim/accuracy.hpp"
#include "softgrasp/sim/basin.hpp"
#include "softgrasp/sim/hold_test.hpp"
#include "softgrasp/sim/scenario_input.hpp"
#include "softgrasp/sim/scenario_run.hpp"
#include "softgrasp/sim/timeseries.hpp"

namespace {

using namespace softgrasp;

void ensure_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError("--out", "cannot create directory '" + dir + "': " + (ec ? ec.message() : std::string("a file of that name exists")));
  cli::check_writable(dir + "/.softgrasp-probe", "--out");
}

PlotSpec figure_a4_spec(const std::string& title) {
  PlotSpec s;
  s.title = title;
  s.x_column = "t_s";
  s.x_label = "time (s)";
  s.panels = {{"(a) object centre position", "position (m)", {"object_x_m", "object_y_m", "object_z_m"}, {}},
              {"(b) grasp control force (A.10)", "force (N)", {"finger*_grasp_f*_N"}, {}},
              {"(c) reaction force on the object (A.16)", "force (N)", {"contact*_f[xyz]_N"}, {}},
              {"(d) position control force (A.12, engaged by A.19)", "force (N)", {"finger*_pos_f*_N"}, {}}};
  return s;
}

int run_scenario_cmd(const std::string& file, const std::string& out, double duration, double dt, double tolerance_m, bool figure,
                     bool json) {
  const std::string base = std::filesystem::path(file).parent_path().string();
  Scenario sc = read_scenario(load_document(file), base);
  if (duration > 0) sc.duration_s = duration;
  if (tolerance_m > 0) {
    const double h_max = sc.integrator.h_max_s;
    sc.tolerance_m = tolerance_m;
    sc.integrator = tolerance_settings(sc.model, tolerance_m);
    sc.integrator.h_max_s = h_max;
  }
  if (dt > 0) {
    if (sc.duration_s / dt > 1e8) throw InputError("--dt", strfmt("%g s for %g s simulated is more than 1e8 steps: use a larger step", dt, sc.duration_s));
    sc.integrator.method = IntegratorMethod::kRk4Fixed;
    sc.integrator.fixed_dt_s = dt;
  }
  if (out.empty() && !json) throw InputError("--out", "give the output directory (--out DIR)");
  if (!out.empty()) ensure_dir(out);
  const ScenarioRun run = run_scenario(sc);
  const double wall = run.wall_s;
  if (out.empty()) {  // --json alone: the summary, no files
    cli::print(scenario_run_json(sc, run).dump(2) + "\n");
    return run.status == IntegrateStatus::kOk ? cli::kExitOk : cli::kExitInternal;
  }
  std::string csv = csv_header(run.columns);
  for (const auto& row : run.rows) csv += csv_row(row);
  const std::string csv_path = out + "/timeseries.csv";
  cli::write_file_atomically(csv_path, csv);
  const RigidBodyState& o = run.object_end;
  char buf[512];
  std::string s;
  std::snprintf(buf, sizeof buf, "scenario   %s: hand %s, object %s, %.3g s simulated\n", file.c_str(),
                sc.hand_name.c_str(), sc.object_name.c_str(), run.t_end_s);
  s += buf;
  std::snprintf(buf, sizeof buf, "object     start (%.4f, %.4f, %.4f) m -> end (%.4f, %.4f, %.4f) m; target (%.4f, %.4f, %.4f) m\n",
                sc.initial_object.p_W_m.x(), sc.initial_object.p_W_m.y(), sc.initial_object.p_W_m.z(), o.p_W_m.x(),
                o.p_W_m.y(), o.p_W_m.z(), sc.grip.target_p_W_m.x(), sc.grip.target_p_W_m.y(), sc.grip.target_p_W_m.z());
  s += buf;
  // (first_contact_s < 0: no contact happened; issue 18: it printed "first at -1 s")
  std::snprintf(buf, sizeof buf, "contact    %s; max penetration %.4g mm; %ld slip events\n",
                run.first_contact_s < 0 ? "none" : strfmt("first at %.4g s", run.first_contact_s).c_str(), run.max_penetration_m * 1e3,
                run.slip_events);
  s += buf;
  std::snprintf(buf, sizeof buf, "energy     %.6g J at start, %.6g J at end (controller work and damping included)\n",
                run.energy_start_J, run.energy_end_J);
  s += buf;
  std::string method = "RK4 fixed";
  if (sc.integrator.method != IntegratorMethod::kRk4Fixed)
    method = sc.tolerance_m > 0 ? strfmt("Dormand-Prince 5(4), tolerance %g m", sc.tolerance_m)
                                : strfmt("Dormand-Prince 5(4), rtol %g", sc.integrator.rtol);
  std::snprintf(buf, sizeof buf, "integrator %s: %ld steps (%ld rejected), %ld evaluations, %ld events; %.3f s wall, %.0fx real time\n",
                method.c_str(), run.stats.accepted, run.stats.rejected, run.stats.rhs_evals, run.stats.events, wall,
                wall > 0 ? run.t_end_s / wall : 0.0);
  s += buf;
  s += "written    " + csv_path + "\n";
  if (run.status != IntegrateStatus::kOk) {
    cli::print(json ? scenario_run_json(sc, run).dump(2) + "\n" : s);
    std::cerr << "softgrasp sim: integration stopped at t = " << run.t_end_s << " s: " << to_string(run.status) << "\n";
    return cli::kExitInternal;
  }
  if (!figure) {
    cli::print(json ? scenario_run_json(sc, run).dump(2) + "\n" : s);
    return cli::kExitOk;
  }
  try {
    plot_csv(csv_path, out + "/figure_a4.png", figure_a4_spec("softgrasp sim: " + std::filesystem::path(file).filename().string()));
    s += "written    " + out + "/figure_a4.png (Figure A.4's four panels)\n";
  } catch (const InputError& e) {
    s += std::string("figure     not drawn: ") + e.what() + "\n";
  }
  cli::print(json ? scenario_run_json(sc, run).dump(2) + "\n" : s);
  return cli::kExitOk;
}

int run_hold_cmd(const std::string& plan, bool json, bool basin, const std::string& out, double tolerance_m) {
  if (!out.empty()) ensure_dir(out);  // before the work, not after it
  const nlohmann::json doc = load_document(plan);
  HoldOptions ho;
  if (tolerance_m > 0) ho.tolerance_m = tolerance_m;
  const HoldRig rig = make_hold_rig(doc, ho);
  const HoldReport rep = run_hold_test(rig);
  nlohmann::json j = hold_report_json(rig, rep);
  std::string text = hold_report_table(rig, rep);
  if (basin) {
    const BasinReport br = run_basin(rig, BasinOptions{});
    j["basin"] = basin_report_json(br);
    text += "\n" + basin_report_table(br);
  }
  if (!out.empty()) {
    ensure_dir(out);
    cli::write_file_atomically(out + "/hold.json", j.dump(2) + "\n");
    text += "written    " + out + "/hold.json\n";
  }
  cli::print(json ? j.dump(2) + "\n" : text);
  return rep.all_held && rep.all_within_damage ? cli::kExitOk : cli::kExitInfeasible;
}

}  // namespace

softgrasp::cli::Command add_sim_command(CLI::App& parent) {
  struct Args {
    std::string out, hold;
    double duration = 0, dt = 0, tolerance_m = 0;
    bool json = false, basin = false, no_figure = false;
  };
  auto a = std::make_shared<Args>();
  softgrasp::cli::Command c;
  c.file = std::make_shared<std::string>();
  c.app = parent.add_subcommand("sim", "Simulate a grasp dynamically (proposal appendix A), or hold-test a plan");
  c.app->add_option("SCENARIO", *c.file, "scenario file, YAML or JSON (examples/sim_proposal_llr.yaml)");
  c.app->add_option("--out", a->out, "output directory: timeseries.csv and figure_a4.png (with --hold: hold.json)");
  CLI::Option* dur = c.app->add_option("--duration", a->duration, "simulated time [s] (overrides the file)");
  c.app->add_option("--dt", a->dt, "fixed RK4 step [s] instead of the adaptive Dormand-Prince integrator");
  CLI::Option* tol = c.app->add_option("--tolerance-m", a->tolerance_m,
                    "position error allowed per step [m] (default: the scenario's integrator.tolerance_m, "
                    "else 1e-4; --hold: 1e-4): 10x tighter gives ~10x less error");
  c.app->add_flag("--no-figure", a->no_figure, "do not draw figure_a4.png (the CSV only)");
  c.app->add_option("--hold", a->hold, "hold test of a plan (softgrasp plan --out PLAN.json): each load in turn");
  c.app->add_flag("--json", a->json, "print one JSON document (the summary; with --hold the hold report) instead of the table; a scenario needs no --out then");
  c.app->add_flag("--basin", a->basin, "with --hold: also the basin of attraction (impulse bisection per direction)");
  c.run = [a, tol, dur, file = c.file]() {
    using softgrasp::InputError;
    if (tol->count() > 0) {
      const std::string why = softgrasp::tolerance_problem(a->tolerance_m);
      if (!why.empty()) throw InputError("--tolerance-m", why);
      if (a->dt > 0) throw InputError("--tolerance-m", "goes with the adaptive integrator, not with --dt (a fixed step)");
    }
    if (!a->hold.empty()) {
      if (!file->empty()) throw InputError("SCENARIO", "give either a scenario or --hold PLAN.json, not both");
      // A given option is used or refused (issue 18: --duration and --dt were ignored with --hold).
      if (dur->count() > 0) throw InputError("--duration", "goes with a scenario; --hold applies each load for the hold test's own time");
      if (a->dt > 0) throw InputError("--dt", "goes with a scenario; --hold integrates at --tolerance-m");
      if (a->no_figure) throw InputError("--no-figure", "goes with a scenario (--hold draws no figure)");
      *file = a->hold;
      return run_hold_cmd(a->hold, a->json, a->basin, a->out, a->tolerance_m);
    }
    if (file->empty()) throw InputError("SCENARIO", "give a scenario file, or --hold PLAN.json");
    if (a->basin) throw InputError("--basin", "--basin goes with --hold");
    if (a->duration < 0 || !std::isfinite(a->duration)) throw InputError("--duration", "must be > 0 s");
    if (a->duration > 3600) throw InputError("--duration", "longer than an hour of simulated time: split the run");
    if (a->dt < 0 || !std::isfinite(a->dt) || a->dt > 0.1) throw InputError("--dt", "must be in (0, 0.1] s");
    return run_scenario_cmd(*file, a->out, a->duration, a->dt, a->tolerance_m, !a->no_figure, a->json);
  };
  return c;
}

// softgrasp.eval / plan / sim / hold: the CLI's documents in, the CLI's JSON out. Every function
// here takes the document as JSON text (the Python side dumps the dict, or names a file read by
// the CLI's own load_document) and runs the same library readers and reports as the subcommands
// (host/apps/softgrasp/cmd_{eval,plan,sim}.cpp), so the checks, the field paths of errors and
// the result documents are the CLI's. The GIL is released while the library works.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <sstream>
#include <vector>
#include <string>

#include "bindings.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/grasp/grasp_eval.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/io/plan_input.hpp"
#include "softgrasp/io/plan_report.hpp"
#include "softgrasp/io/plausibility.hpp"
#include "softgrasp/io/report.hpp"
#include "softgrasp/sim/basin.hpp"
#include "softgrasp/sim/hold_test.hpp"
#include "softgrasp/sim/scenario_run.hpp"

namespace py = pybind11;
using namespace softgrasp;

namespace {

/// A document: `path` non-empty -> the file (YAML or JSON, as the CLI reads it); else `text`
/// (JSON of a dict), relative file names inside resolved against `base_dir`.
nlohmann::json read_doc(const std::string& path, const std::string& text, const std::string& base_dir) {
  if (!path.empty()) return load_document(path);
  nlohmann::json doc = parse_document(text, "document.json");
  set_document_directory(base_dir);
  return doc;
}

/// The CLI's plausibility decision (io/plausibility.hpp) at the Python boundary: findings are an
/// InputError naming the first unless `allow`, when their sentences are returned for
/// warnings.warn (softgrasp.ImplausibleWarning).
std::vector<std::string> plausibility(const std::vector<Implausible>& findings, bool allow) {
  std::ostringstream ignored;
  if (!allow) enforce_plausible(findings, false, ignored, "allow_implausible=True");  // throws on the first finding
  std::vector<std::string> warnings;
  for (const Implausible& f : findings) warnings.push_back(f.field + ": " + f.message + " (allowed by allow_implausible=True)");
  return warnings;
}

py::tuple eval_doc(const std::string& path, const std::string& text, const std::string& base_dir,
                   const std::string& criterion, bool allow_implausible) {
  std::string out;
  bool feasible = false;
  std::vector<std::string> warnings;
  {
    py::gil_scoped_release nogil;
    std::optional<Criterion> override_c;
    if (!criterion.empty()) override_c = parse_criterion(criterion, "criterion");
    const nlohmann::json doc = read_doc(path, text, base_dir);
    const EvalSetup setup = read_eval_input(eval_input_of(doc), override_c);
    warnings = plausibility(check_plausible(setup), allow_implausible);
    ForceSolverWorkspace ws(static_cast<int>(setup.model.contacts.size()));
    const GraspEvaluation ev = evaluate_grasp(setup.model, EvalOptions{}, ws);
    out = evaluation_json(setup, ev, hold_view(setup, ev)).dump(2);
    feasible = ev.feasible;
  }
  return py::make_tuple(out, feasible, warnings);
}

py::tuple plan_doc(const std::string& path, const std::string& text, const std::string& base_dir,
                   const PlanOverrides& o, bool allow_implausible) {
  std::string out;
  bool found = false;
  std::vector<std::string> warnings;
  {
    py::gil_scoped_release nogil;
    PlanSetup setup = read_plan_input(read_doc(path, text, base_dir));
    apply_plan_overrides(o, setup);
    warnings = plausibility(check_plausible(setup.problem), allow_implausible);
    setup.options.quiet = true;
    const Plan plan = plan_grasp(setup.problem, setup.options);
    out = plan_json(setup, plan).dump(2);
    found = plan.found;
  }
  return py::make_tuple(out, found, warnings);
}

/// The summary (as `softgrasp sim SCENARIO --json`) and the time series, one list per column.
py::tuple sim_doc(const std::string& path, const std::string& text, const std::string& base_dir, double duration_s) {
  std::string out;
  ScenarioRun run;
  {
    py::gil_scoped_release nogil;
    const nlohmann::json doc = read_doc(path, text, base_dir);
    std::string dir = last_document_directory();
    if (!dir.empty() && dir.back() == '/') dir.pop_back();
    Scenario sc = read_scenario(doc, dir);
    if (duration_s < 0) throw InputError("duration_s", "must be > 0 s");
    if (duration_s > 3600) throw InputError("duration_s", "longer than an hour of simulated time: split the run");
    if (duration_s > 0) sc.duration_s = duration_s;
    run = run_scenario(sc);
    out = scenario_run_json(sc, run).dump(2);
  }
  return py::make_tuple(out, run.columns, run.rows);
}

py::tuple hold_doc(const std::string& path, const std::string& text, const std::string& base_dir, bool basin) {
  std::string out;
  bool ok = false;
  {
    py::gil_scoped_release nogil;
    const nlohmann::json doc = read_doc(path, text, base_dir);
    const HoldRig rig = make_hold_rig(doc, HoldOptions{});
    const HoldReport rep = run_hold_test(rig);
    nlohmann::json j = hold_report_json(rig, rep);
    if (basin) j["basin"] = basin_report_json(run_basin(rig, BasinOptions{}));
    out = j.dump(2);
    ok = rep.all_held && rep.all_within_damage;
  }
  return py::make_tuple(out, ok);
}

}  // namespace

void bind_documents(py::module_& m) {
  m.def("_eval", &eval_doc, py::arg("path"), py::arg("text"), py::arg("base_dir"), py::arg("criterion"), py::arg("allow_implausible"));
  m.def(
      "_plan",
      [](const std::string& path, const std::string& text, const std::string& base_dir, const std::string& method,
         const std::string& criterion, int starts, int nodes, int k, std::optional<long long> seed, bool allow_implausible) {
        PlanOverrides o;
        o.names = PlanOverrides::Names::kKeyword;
        o.method = method;
        o.criterion = criterion;
        if (starts != 0) o.starts = starts;  // 0: the default (a negative one is refused by name)
        if (nodes != 0) o.nodes = nodes;
        if (k != 0) o.k = k;
        o.seed = seed;
        return plan_doc(path, text, base_dir, o, allow_implausible);
      },
      py::arg("path"), py::arg("text"), py::arg("base_dir"), py::arg("method"), py::arg("criterion"),
      py::arg("starts"), py::arg("nodes"), py::arg("k"), py::arg("seed"), py::arg("allow_implausible"));
  m.def("_sim", &sim_doc, py::arg("path"), py::arg("text"), py::arg("base_dir"), py::arg("duration_s"));
  m.def("_hold", &hold_doc, py::arg("path"), py::arg("text"), py::arg("base_dir"), py::arg("basin"));
}

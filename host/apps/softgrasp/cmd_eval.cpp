// softgrasp eval FILE [--criterion linf|l2] [--json] [--allow-implausible]: analyse a given grasp.
#include <nlohmann/json.hpp>

#include <iostream>
#include <optional>

#include "command.hpp"
#include "softgrasp/grasp/grasp_eval.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/io/plan_report.hpp"
#include "softgrasp/io/plausibility.hpp"
#include "softgrasp/io/report.hpp"

softgrasp::cli::Command add_eval_command(CLI::App& parent) {
  using namespace softgrasp;
  struct Args {
    std::string criterion;
    bool json = false, allow_implausible = false;
  };
  auto a = std::make_shared<Args>();
  cli::Command c;
  c.file = std::make_shared<std::string>();
  c.app = parent.add_subcommand("eval", "Analyse a grasp: contact forces over a load set, worst case, margin");
  c.app->add_option("FILE", *c.file, "grasp description, YAML or JSON (a plan JSON too)")->required();
  c.app->add_option("--criterion", a->criterion, "linf (largest normal force) or l2 (sum of force norms); overrides the file");
  c.app->add_flag("--json", a->json, "print one JSON document instead of the table");
  c.app->add_flag("--allow-implausible", a->allow_implausible,
                  "evaluate sizes, moduli, friction, masses or contacts off the surface outside their plausible ranges (a warning each) instead of exit 2");
  c.run = [a, file = c.file]() {
    std::optional<Criterion> override_c;
    if (!a->criterion.empty()) override_c = parse_criterion(a->criterion, "--criterion");
    // A plan document is accepted too: its `input` part is the planned grasp in this schema.
    const nlohmann::json doc = load_document(*file);
    const EvalSetup setup = read_eval_input(eval_input_of(doc), override_c);
    enforce_plausible(check_plausible(setup), a->allow_implausible, std::cerr);
    ForceSolverWorkspace ws(static_cast<int>(setup.model.contacts.size()));
    const GraspEvaluation ev = evaluate_grasp(setup.model, EvalOptions{}, ws);
    const HoldView hold = hold_view(setup, ev);
    cli::print(a->json ? evaluation_json(setup, ev, hold).dump(2) + "\n" : evaluation_table(setup, ev, hold));
    return ev.feasible ? cli::kExitOk : cli::kExitInfeasible;
  };
  return c;
}

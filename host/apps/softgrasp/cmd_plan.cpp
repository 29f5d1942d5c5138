// softgrasp plan FILE [--method continuous|exhaustive|fd|stochastic] [--criterion linf|l2|stiffness|preload] [--json] [--out FILE] [--view FILE]:
// find where k contacts should touch the object (grasp synthesis).
#include <nlohmann/json.hpp>

#include <iostream>

#include "command.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/comm/plan_message.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/io/plan_input.hpp"
#include "softgrasp/io/plan_report.hpp"
#include "softgrasp/io/plan_view.hpp"
#include "softgrasp/io/plausibility.hpp"

softgrasp::cli::Command add_plan_command(CLI::App& parent) {
  using namespace softgrasp;
  struct Args {
    std::string method, criterion, out, view, lcm_url = channels::kDefaultUrl;
    int nodes = 0, starts = 0, k = 0;
    long long seed = 1;
    bool json = false, quiet = false, publish = false, allow_implausible = false;
  };
  auto a = std::make_shared<Args>();
  cli::Command c;
  c.file = std::make_shared<std::string>();
  CLI::App* p = parent.add_subcommand("plan", "Find where k contacts should touch the object (grasp synthesis)");
  c.app = p;
  p->add_option("FILE", *c.file, "object, loads, k and constraints, YAML or JSON")->required();
  p->add_option("--method", a->method,
                "continuous (Ipopt, multi-start; default), exhaustive (every k-subset of --nodes), fd (finite-difference "
                "gradient descent, multi-start) or stochastic (simulated annealing, multi-start; --seed)");
  CLI::Option* nodes = p->add_option("--nodes", a->nodes, "surface nodes of --method exhaustive (default 1000)");
  CLI::Option* starts = p->add_option("--starts", a->starts, "local optimisations of --method continuous, fd or stochastic (default 6)");
  CLI::Option* seed = p->add_option("--seed", a->seed, "random sequence of --method stochastic (default 1; start s uses seed + s)");
  CLI::Option* k = p->add_option("-k", a->k, "number of contacts (overrides the file)");
  p->add_option("--criterion", a->criterion,
                "linf, l2, stiffness or preload (one set of finger setpoints for every load; overrides the file)");
  p->add_flag("--json", a->json, "print one JSON document instead of the table");
  p->add_option("--out", a->out, "also write the plan as JSON to this file (softgrasp eval reads it back)");
  p->add_option("--view", a->view, "write a self-contained HTML 3D view of the object, contacts and forces");
  p->add_flag("--quiet", a->quiet, "no progress bar");
  p->add_flag("--allow-implausible", a->allow_implausible,
              "plan with sizes, moduli, friction or masses outside their plausible ranges (a warning each) instead of exit 2");
  p->add_flag("--publish", a->publish, "publish the plan on LCM (grasp_plan_t on SOFTGRASP_PLAN)");
  p->add_option("--lcm-url", a->lcm_url, "LCM provider of --publish (default udpm://239.255.76.67:7667?ttl=0)");
  c.run = [a, seed, nodes, starts, k, file = c.file]() {
    PlanSetup setup = read_plan_input(load_document(*file));
    PlanOverrides o;
    o.method = a->method;
    o.criterion = a->criterion;
    if (nodes->count() > 0) o.nodes = a->nodes;
    if (starts->count() > 0) o.starts = a->starts;
    if (k->count() > 0) o.k = a->k;
    if (seed->count() > 0) o.seed = a->seed;
    apply_plan_overrides(o, setup);
    enforce_plausible(check_plausible(setup.problem), a->allow_implausible, std::cerr);
    setup.options.quiet = a->quiet || a->json;
    if (!a->out.empty()) cli::check_writable(a->out, "--out");   // every output checked before the work
    if (!a->view.empty()) cli::check_writable(a->view, "--view");
    auto lcm = a->publish ? comm::open_lcm(a->lcm_url) : nullptr;  // a bad URL fails before the work
    const Plan plan = plan_grasp(setup.problem, setup.options);
    const nlohmann::json j = plan_json(setup, plan);
    if (!a->out.empty()) cli::write_file_atomically(a->out, j.dump(2) + "\n");
    if (!a->view.empty() && plan.found) cli::write_file_atomically(a->view, plan_view_html(setup, plan));
    if (lcm && plan.found) {
      grasp_plan_t msg = comm::plan_message_from_json(j, *file);
      msg.utime = comm::utime_now();
      if (lcm->publish(channels::kPlan, &msg) != 0) throw std::runtime_error("publishing the plan on LCM " + a->lcm_url + " failed");
    }
    std::string text = a->json ? j.dump(2) + "\n" : plan_table(setup, plan);
    if (!a->json && !a->out.empty()) text += "plan       written to " + a->out + "\n";
    if (!a->json && !a->view.empty() && plan.found) text += "view       written to " + a->view + " (open it in a browser)\n";
    if (!a->json && lcm && plan.found) text += "plan       published on " + std::string(channels::kPlan) + " (" + a->lcm_url + ")\n";
    cli::print(text);
    return plan.found ? cli::kExitOk : cli::kExitInfeasible;
  };
  return c;
}

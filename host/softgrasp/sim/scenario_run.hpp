#pragma once
// One run of a scenario (scenario_input.hpp) from its initial state to its duration, sampled
// every output_dt_s: the time series (the columns of timeseries.hpp) and a summary. Shared by
// `softgrasp sim SCENARIO` (which writes the CSV and prints the summary, or --json it) and the
// Python API's softgrasp.sim(doc) (which returns the same summary with the series as arrays).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "softgrasp/sim/integrator.hpp"
#include "softgrasp/sim/scenario_input.hpp"

namespace softgrasp {

struct ScenarioRun {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  ///< one per output instant, t = 0 first
  IntegrateStatus status = IntegrateStatus::kOk;
  double t_end_s = 0;                     ///< simulated time reached
  RigidBodyState object_end;              ///< object state at t_end_s
  double energy_start_J = 0, energy_end_J = 0;
  IntegratorStats stats;
  double first_contact_s = -1, max_penetration_m = 0;
  long slip_events = 0;
  double wall_s = 0;                      ///< wall-clock time of the integration
};

/// Integrates the scenario. Never throws for an integration failure: `status` says it.
ScenarioRun run_scenario(const Scenario& sc);

/// The summary as JSON (format softgrasp.sim/1): scenario names, duration, integrator, object
/// start/end/target, contact diagnostics, energies, status; no time series and no wall time (so
/// two runs of one scenario give identical documents).
nlohmann::json scenario_run_json(const Scenario& sc, const ScenarioRun& run);

}  // namespace softgrasp

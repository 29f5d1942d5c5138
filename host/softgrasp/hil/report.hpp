// The hardware-in-the-loop report: per scenario the figures of the issue (planned vs F/T-measured
// vs true normal force per contact, object displacement and rotation, peak pressure against the
// damage limit, setpoint-to-servo latency median/p99, control-loop period and jitter, CAN bus
// load), the verdict's checks, and the files (LCM log, candump log, CSV, PNG plots); as JSON
// (softgrasp-hil/1) and as a text table. The last line of the table is `hil: N passed, M failed`.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "softgrasp/hil/chain.hpp"

namespace softgrasp::hil {

inline constexpr const char* kHilFormat = "softgrasp-hil/1";

/// One row of a scenario's timeseries.csv (one per plant_state_t, 100 Hz).
struct TimeseriesRow {
  double t_s = 0;
  int mode = -1;
  uint32_t faults = 0;
  double planned_N[3] = {0, 0, 0}, commanded_N[3] = {0, 0, 0}, measured_N[3] = {0, 0, 0}, true_N[3] = {0, 0, 0};
  double disp_m[3] = {0, 0, 0};
  double rotation_rad = 0, load_N = 0;
  int contacts = 0;
};

/// Header: t_s, mode, faults, load_N, contacts, planned_N_f, commanded_N_f, measured_N_f, true_N_f (f = 0..2),
/// disp_x_m, disp_y_m, disp_z_m, rotation_rad. Written atomically (temporary name, rename).
void write_timeseries_csv(const std::string& path, size_t n, const std::function<TimeseriesRow(size_t)>& row);

/// forces.png (planned / commanded / measured / true normal force per finger), object.png (displacement and
/// rotation), timeline.png (mode, fault word, load) via softgrasp::plot_csv. Returns the paths.
std::vector<std::string> write_scenario_plots(const std::string& csv, const std::string& dir, const std::string& title, int k);

/// Counts in an LCM log: load_test_event_t events and hand_status_t transitions (reason not
/// periodic, distinct counters), into obs.events_logged / transitions_logged / log_read.
void read_lcm_log_counts(const std::string& path, Observation& obs);

nlohmann::json scenario_json(const ScenarioResult& r);
/// DIR/scenario.json (atomically).
void write_scenario_json(const ScenarioResult& r);
/// The whole run: format, target, plan, placement, scenarios[], passed, failed.
nlohmann::json hil_report_json(const std::vector<ScenarioResult>& results, const HilPlan& plan, const std::string& target);
/// The text table of every scenario and the last line `hil: N passed, M failed`.
std::string hil_report_table(const std::vector<ScenarioResult>& results);
/// A few lines for `make demo`: the verdict, the forces, the timing, where the plots are.
std::string hil_summary(const ScenarioResult& r);

/// Writes text to path through a temporary name and a rename (never a half-written file).
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace softgrasp::hil

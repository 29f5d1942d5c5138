#pragma once
// One timed run of a simulator scenario, shared by the simulator's benchmarks (bench_sim,
// bench_sim_accuracy): the scenario's grip controller from its initial state to t_end_s with
// the given integrator settings (simulator.hpp's advance_to), its CPU and wall time, the
// object's end point and the integrator's counts. run_sim_scenario: no output sampling, the
// integrator alone; run_sim_scenario_sampled: also the CSV rows every output_dt_s as
// `softgrasp sim` makes them (sim/scenario_run.cpp: dense output on a probe copy, csv_row into a string,
// not written), so the two differ by what the rows cost.

#include <Eigen/Core>
#include <vector>

#include "softgrasp/sim/scenario_input.hpp"

namespace softgrasp {

struct SimRun {
  double wall_s = 0;
  double cpu_s = 0;                                   ///< this process's CPU time (one core)
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();    ///< object centre at the end
  IntegratorStats stats;
  IntegrateStatus status = IntegrateStatus::kOk;
  std::vector<double> slip_m;                         ///< per contact, the slip distance at the end
  long rows = 0;                                      ///< CSV rows made (sampled runs)
  size_t csv_bytes = 0;
};

SimRun run_sim_scenario(const Scenario& sc, const IntegratorSettings& settings, double t_end_s);

/// As run_sim_scenario, plus a CSV row every output_dt_s > 0 from the steps' interpolants.
SimRun run_sim_scenario_sampled(const Scenario& sc, const IntegratorSettings& settings, double t_end_s,
                                double output_dt_s);

/// The adaptive integrator at position tolerance tol_m (sim/accuracy.hpp) with the scenario's own
/// step cap, as `softgrasp sim --tolerance-m` sets it.
IntegratorSettings scenario_tolerance_settings(const Scenario& sc, double tol_m);

/// The median (the upper one of an even count); v not empty.
double median_of(std::vector<double> v);

}  // namespace softgrasp

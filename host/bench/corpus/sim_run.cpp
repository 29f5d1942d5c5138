#include "corpus/sim_run.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <memory>
#include <string>

#include "softgrasp/sim/accuracy.hpp"
#include "softgrasp/sim/timeseries.hpp"

namespace softgrasp {

namespace {

double process_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

SimRun run(const Scenario& sc, const IntegratorSettings& settings, double t_end_s, double output_dt_s) {
  SimData d = make_sim_data(sc.model, std::make_shared<GripController>(sc.grip));
  d.settings = settings;
  set_state(sc.model, d, sc.initial_object, sc.q0, sc.qd0);
  SimRun r;
  const auto w0 = std::chrono::steady_clock::now();
  const double c0 = process_cpu_s();
  if (output_dt_s > 0) {
    // What cmd_sim.cpp does: the header and first row, then rows from the interpolants on a
    // probe copy of the data (the integration's own evaluations untouched).
    std::string csv = csv_header(timeseries_columns(sc.model, d));
    csv += csv_row(timeseries_row(sc.model, d));
    r.rows = 1;
    SimData probe = d;
    DenseSampler sampler;
    sampler.t0_s = d.t_s;
    sampler.dt_s = output_dt_s;
    sampler.sample = [&](double t_s, const Eigen::VectorXd& y) {
      probe.t_s = t_s;
      probe.y = y;
      probe.caches = d.caches;
      probe.diag = d.diag;
      csv += csv_row(timeseries_row(sc.model, probe));
      ++r.rows;
    };
    r.status = advance_sampled(sc.model, d, t_end_s, sampler);
    r.csv_bytes = csv.size();
  } else {
    r.status = advance_to(sc.model, d, t_end_s);
  }
  r.cpu_s = process_cpu_s() - c0;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  r.p_W_m = object_state(sc.model, d).p_W_m;
  for (size_t i = 0; i < sc.model.hand.fingers.size(); ++i)
    r.slip_m.push_back(slip_distance_m(sc.model, d, static_cast<int>(i)));
  r.stats = d.stats;
  return r;
}

}  // namespace

SimRun run_sim_scenario(const Scenario& sc, const IntegratorSettings& settings, double t_end_s) {
  return run(sc, settings, t_end_s, 0.0);
}

SimRun run_sim_scenario_sampled(const Scenario& sc, const IntegratorSettings& settings, double t_end_s,
                                double output_dt_s) {
  return run(sc, settings, t_end_s, output_dt_s);
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

IntegratorSettings scenario_tolerance_settings(const Scenario& sc, double tol_m) {
  IntegratorSettings s = tolerance_settings(sc.model, tol_m);
  s.h_max_s = sc.integrator.h_max_s;
  return s;
}

}  // namespace softgrasp

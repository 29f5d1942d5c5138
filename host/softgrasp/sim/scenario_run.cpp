#include "softgrasp/sim/scenario_run.hpp"

#include <chrono>
#include <cmath>
#include <memory>

#include "softgrasp/sim/controller.hpp"
#include "softgrasp/sim/timeseries.hpp"

namespace softgrasp {

ScenarioRun run_scenario(const Scenario& sc) {
  ScenarioRun r;
  auto ctl = std::make_shared<GripController>(sc.grip);
  SimData d = make_sim_data(sc.model, ctl);
  d.settings = sc.integrator;
  set_state(sc.model, d, sc.initial_object, sc.q0, sc.qd0);
  r.columns = timeseries_columns(sc.model, d);
  r.rows.push_back(timeseries_row(sc.model, d));
  r.energy_start_J = total_energy(sc.model, d, true);
  const auto t0 = std::chrono::steady_clock::now();
  // Rows from the steps' interpolants (dense output), evaluated on a copy of the data so that
  // the integration's own evaluations are untouched: sampling does not shorten the steps.
  SimData probe = d;
  DenseSampler sampler;
  sampler.t0_s = d.t_s;
  sampler.dt_s = sc.output_dt_s;
  sampler.sample = [&](double t_s, const Eigen::VectorXd& y) {
    probe.t_s = t_s;
    probe.y = y;
    probe.caches = d.caches;
    probe.diag = d.diag;
    r.rows.push_back(timeseries_row(sc.model, probe));
  };
  r.status = advance_sampled(sc.model, d, sc.duration_s, sampler);
  if (r.status == IntegrateStatus::kOk && sampler.t0_s + sampler.delivered * sampler.dt_s < d.t_s - 1e-9 * sampler.dt_s)
    r.rows.push_back(timeseries_row(sc.model, d));  // the end, off the output grid
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.t_end_s = d.t_s;
  r.object_end = object_state(sc.model, d);
  r.energy_end_J = total_energy(sc.model, d);
  r.stats = d.stats;
  r.first_contact_s = d.diag.first_contact_s;
  r.max_penetration_m = d.diag.max_penetration_m;
  r.slip_events = d.diag.slip_events;
  return r;
}

namespace {
nlohmann::json vec3(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
}  // namespace

nlohmann::json scenario_run_json(const Scenario& sc, const ScenarioRun& run) {
  nlohmann::json j;
  j["format"] = "softgrasp.sim/1";
  j["hand"] = sc.hand_name;
  j["object"] = sc.object_name;
  j["duration_s"] = sc.duration_s;
  j["t_end_s"] = run.t_end_s;
  j["status"] = to_string(run.status);
  j["integrator"] = {{"method", sc.integrator.method == IntegratorMethod::kRk4Fixed ? "rk4" : "dopri5"},
                     {"accepted_steps", run.stats.accepted},
                     {"rejected_steps", run.stats.rejected},
                     {"evaluations", run.stats.rhs_evals},
                     {"events", run.stats.events}};
  if (sc.tolerance_m > 0) j["integrator"]["tolerance_m"] = sc.tolerance_m;
  const Eigen::Vector4d q_end(run.object_end.q_WB.w(), run.object_end.q_WB.x(), run.object_end.q_WB.y(),
                              run.object_end.q_WB.z());
  j["object_start_m"] = vec3(sc.initial_object.p_W_m);
  j["object_end_m"] = vec3(run.object_end.p_W_m);
  j["object_end_quat_wxyz"] = {q_end[0], q_end[1], q_end[2], q_end[3]};
  j["target_m"] = vec3(sc.grip.target_p_W_m);
  j["first_contact_s"] = run.first_contact_s;
  j["max_penetration_m"] = run.max_penetration_m;
  j["slip_events"] = run.slip_events;
  j["energy_start_J"] = run.energy_start_J;
  j["energy_end_J"] = run.energy_end_J;
  j["samples"] = run.rows.size();
  j["columns"] = run.columns;
  return j;
}

}  // namespace softgrasp

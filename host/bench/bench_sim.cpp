// Benchmark of the dynamic grasp simulator on the proposal's scenario (appendix A.5,
// examples/sim_proposal_llr.yaml): real-time factor of 5 s simulated (median of runs, one core),
// against the goal of 200x; and a step-size convergence figure: with fixed RK4 steps, the error
// of the object's position at t_conv against a tight adaptive reference, at dt and dt/2 (the
// ratio shows the order), plus the adaptive integrator's accepted steps.
// Usage: bench_sim [SCENARIO] [RUNS]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "softgrasp/io/document.hpp"
#include "softgrasp/sim/scenario_input.hpp"

using namespace softgrasp;

namespace {

double cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Result {
  double wall_s = 0, cpu_s = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  IntegratorStats stats;
};

Result simulate(const Scenario& sc, const IntegratorSettings& set, double T) {
  auto ctl = std::make_shared<GripController>(sc.grip);
  SimData d = make_sim_data(sc.model, ctl);
  d.settings = set;
  set_state(sc.model, d, sc.initial_object, sc.q0, sc.qd0);
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_s();
  const IntegrateStatus st = advance_to(sc.model, d, T);
  Result r;
  r.cpu_s = cpu_s() - c0;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (st != IntegrateStatus::kOk) std::fprintf(stderr, "integration stopped: %s\n", to_string(st));
  r.p = object_state(sc.model, d).p_W_m;
  r.stats = d.stats;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : std::string("examples/sim_proposal_llr.yaml");
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const Scenario sc = read_scenario(load_document(file), "");
  const double T = 5.0;

  std::vector<double> walls, cpus;
  Result last;
  for (int i = 0; i < runs; ++i) {
    last = simulate(sc, sc.integrator, T);
    walls.push_back(last.wall_s);
    cpus.push_back(last.cpu_s);
  }
  std::sort(walls.begin(), walls.end());
  std::sort(cpus.begin(), cpus.end());
  const double med = walls[walls.size() / 2], med_cpu = cpus[cpus.size() / 2];
  std::printf("proposal scenario (%s), %.0f s simulated, %d runs\n", file.c_str(), T, runs);
  std::printf("  adaptive Dormand-Prince 5(4), tolerance %g m: median %.4f s wall, %.4f s CPU\n", sc.tolerance_m, med, med_cpu);
  std::printf("  real-time factor %.1fx wall, %.1fx CPU (goal 200x on one core: %s)\n", T / med, T / med_cpu,
              T / med_cpu >= 200 ? "met" : "NOT met");
  std::printf("  steps %ld accepted, %ld rejected, %ld evaluations (%.2f us per evaluation)\n", last.stats.accepted,
              last.stats.rejected, last.stats.rhs_evals, 1e6 * med_cpu / static_cast<double>(last.stats.rhs_evals));
  std::printf("  object at t = 5 s: (%.5f, %.5f, %.5f) m\n\n", last.p.x(), last.p.y(), last.p.z());

  // Step-size convergence over the approach and first contact (t = 1.5 s): the error of a
  // fixed RK4 step dt estimated against dt/2, e(dt) = |x(dt) - x(dt/2)|; for a 4th-order
  // method e(dt)/e(dt/2) -> 16 while the solution is smooth (contact onsets and the stick-slip
  // switches lower it: they are where the adaptive control spends its steps).
  const double Tc = 1.5;
  std::printf("step-size convergence: object position at t = %.1f s, fixed RK4, error at dt against dt/2\n", Tc);
  std::printf("  %-12s %-16s %-18s %-10s\n", "dt [s]", "|x(dt)-x(dt/2)|", "ratio to next dt", "CPU [s]");
  std::vector<double> dts = {1.6e-3, 8e-4, 4e-4, 2e-4, 1e-4};
  std::vector<Result> rs;
  for (double dt : dts) {
    IntegratorSettings f = sc.integrator;
    f.method = IntegratorMethod::kRk4Fixed;
    f.fixed_dt_s = dt;
    rs.push_back(simulate(sc, f, Tc));
  }
  std::vector<double> err;
  for (size_t i = 0; i + 1 < rs.size(); ++i) err.push_back((rs[i].p - rs[i + 1].p).norm());
  for (size_t i = 0; i < err.size(); ++i) {
    if (i + 1 < err.size() && err[i + 1] > 0)
      std::printf("  %-12.1e %-16.3e %-18.2f %-10.4f\n", dts[i], err[i], err[i] / err[i + 1], rs[i].cpu_s);
    else
      std::printf("  %-12.1e %-16.3e %-18s %-10.4f\n", dts[i], err[i], "-", rs[i].cpu_s);
  }
  const Result r_ad = simulate(sc, sc.integrator, Tc);
  std::printf("  adaptive (tolerance %g m): |x - x(RK4 %.0e)| = %.3e m with %ld accepted steps (%ld rejected), %.4f s CPU\n",
              sc.tolerance_m, dts.back(), (r_ad.p - rs.back().p).norm(), r_ad.stats.accepted, r_ad.stats.rejected,
              r_ad.cpu_s);
  return 0;
}

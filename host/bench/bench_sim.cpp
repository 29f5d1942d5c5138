// Speed at a stated accuracy of the dynamic grasp simulator on the proposal's scenario
// (appendix A.5, examples/sim_proposal_llr.yaml, 5 s simulated; issue 22).
//
// The accuracy is the end point's error (the object's centre at t_end) against a converged
// reference measured here: the adaptive integrator at the smallest tolerance (accuracy.hpp's
// kMinTolerance_m), its spread shown against 10 x that. Per method: error, accepted steps,
// evaluations, the integrator's CPU (median of RUNS) as a real-time factor, and its ratio to the
// baseline measured in the same run: fixed RK4 at 1.6 ms, the route to ~1e-5 m before issue 22.
// Goal (issue 22): >= 300 x real time at 1e-5 m for the integrator alone.
//
// With SOFTGRASP_BIN, the whole `softgrasp sim` process at the 1e-5 m tolerance (CPU of the
// child, median of RUNS; wall beside it) against the integrator alone (goal: within 2 x), and
// what it spends outside the integrator: the rows of the CSV (the in-process sampled run, as
// cmd_sim.cpp makes them), the fixed cost of a process (start-up, scenario, writing: the same
// command at --duration 1e-3) and the figure (with it, 3 runs).
// Usage: bench_sim [SCENARIO] [RUNS] [SOFTGRASP_BIN]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "corpus/sim_run.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/sim/accuracy.hpp"

using namespace softgrasp;

namespace {

constexpr double kGoalTolerance_m = 1e-5;
constexpr double kGoalRealTime = 300.0;

struct Timed {
  SimRun last;
  double cpu_s = 0, wall_s = 0;  // medians
};

Timed timed(const std::vector<SimRun>& rs) {
  Timed t;
  std::vector<double> c, w;
  for (const SimRun& r : rs) {
    c.push_back(r.cpu_s);
    w.push_back(r.wall_s);
  }
  t.last = rs.back();
  t.cpu_s = median_of(c);
  t.wall_s = median_of(w);
  if (t.last.status != IntegrateStatus::kOk) std::fprintf(stderr, "integration stopped: %s\n", to_string(t.last.status));
  return t;
}

template <class F>
Timed repeat(int runs, F f) {
  std::vector<SimRun> rs;
  for (int i = 0; i < runs; ++i) rs.push_back(f());
  return timed(rs);
}

double children_cpu_s() {
  rusage u;
  getrusage(RUSAGE_CHILDREN, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Proc {
  double cpu_s = 0, wall_s = 0;  // medians
};

// The command's wall time and the CPU of everything it ran (the shell, softgrasp, the plot
// child: RUSAGE_CHILDREN counts the waited-for descendants), median of runs.
Proc process(const std::string& cmd, int runs) {
  std::vector<double> c, w;
  for (int i = 0; i < runs; ++i) {
    const double c0 = children_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = std::system(cmd.c_str());
    w.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    c.push_back(children_cpu_s() - c0);
    if (rc != 0) std::fprintf(stderr, "'%s' exited %d\n", cmd.c_str(), WIFEXITED(rc) ? WEXITSTATUS(rc) : rc);
  }
  return {median_of(c), median_of(w)};
}

}  // namespace

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : std::string("examples/sim_proposal_llr.yaml");
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const std::string bin = argc > 3 ? argv[3] : std::string();
  const Scenario sc = read_scenario(load_document(file), "");
  const double T = sc.duration_s;
  auto at = [&](double tol) { return scenario_tolerance_settings(sc, tol); };

  const SimRun ref = run_sim_scenario(sc, at(kMinTolerance_m), T);
  const SimRun ref10 = run_sim_scenario(sc, at(10 * kMinTolerance_m), T);
  const double spread = (ref10.p_W_m - ref.p_W_m).norm();
  std::printf("sim: speed at accuracy, proposal scenario (%s), %.3g s simulated, median of %d runs\n", file.c_str(), T,
              runs);
  std::printf("  reference: adaptive at %g m (%ld steps), object at (%.6f, %.6f, %.6f) mm; at %g m it differs by %.2e m\n",
              kMinTolerance_m, ref.stats.accepted, 1e3 * ref.p_W_m.x(), 1e3 * ref.p_W_m.y(), 1e3 * ref.p_W_m.z(),
              10 * kMinTolerance_m, spread);

  IntegratorSettings rk4 = sc.integrator;
  rk4.method = IntegratorMethod::kRk4Fixed;
  rk4.fixed_dt_s = 1.6e-3;
  const Timed base = repeat(runs, [&] { return run_sim_scenario(sc, rk4, T); });
  std::printf("  %-36s %-11s %-8s %-11s %-10s %-10s %-10s %s\n", "integrator alone", "error [m]", "steps", "evaluations",
              "CPU [s]", "real time", "wall", "speed vs baseline");
  auto row = [&](const char* name, const Timed& r) {
    std::printf("  %-36s %-11.3e %-8ld %-11ld %-10.4f %-10s %-10s %.2fx\n", name, (r.last.p_W_m - ref.p_W_m).norm(),
                r.last.stats.accepted, r.last.stats.rhs_evals, r.cpu_s, (std::to_string(static_cast<long>(T / r.cpu_s)) + "x").c_str(),
                (std::to_string(static_cast<long>(T / r.wall_s)) + "x").c_str(), base.cpu_s / r.cpu_s);
  };
  row("baseline: fixed RK4, 1.6 ms", base);
  std::vector<std::pair<double, Timed>> ad;
  for (double tol : {1e-3, 1e-4, kGoalTolerance_m, sc.tolerance_m > 0 ? sc.tolerance_m : 1e-6}) {
    bool seen = false;
    for (const auto& a : ad) seen = seen || a.first == tol;
    if (seen) continue;
    ad.emplace_back(tol, repeat(runs, [&] { return run_sim_scenario(sc, at(tol), T); }));
    char name[64];
    std::snprintf(name, sizeof name, "adaptive DP5(4), tolerance %.0e m%s", tol, tol == sc.tolerance_m ? "*" : "");
    row(name, ad.back().second);
  }
  std::printf("  (* the scenario file's tolerance)\n");
  const Timed* goal = nullptr;
  for (const auto& a : ad)
    if (a.first == kGoalTolerance_m) goal = &a.second;
  const double goal_rt = T / goal->cpu_s, goal_err = (goal->last.p_W_m - ref.p_W_m).norm();
  std::printf("sim: integrator at tolerance %.0e m: %.0fx real time (CPU), end-point error %.2e m "
              "(goal %.0fx: %s); %.2fx the baseline's speed at %.2fx its error\n",
              kGoalTolerance_m, goal_rt, goal_err, kGoalRealTime, goal_rt >= kGoalRealTime ? "met" : "NOT met",
              base.cpu_s / goal->cpu_s, goal_err / (base.last.p_W_m - ref.p_W_m).norm());
  // The loosest tolerance whose measured error is within 1e-5 m: the speed at that accuracy.
  const Timed* loosest = nullptr;
  double loosest_tol = 0;
  for (const auto& a : ad)
    if ((a.second.last.p_W_m - ref.p_W_m).norm() <= kGoalTolerance_m && a.first > loosest_tol) {
      loosest = &a.second;
      loosest_tol = a.first;
    }
  if (loosest)
    std::printf("sim: error <= %.0e m measured from tolerance %.0e m on: %.0fx real time (CPU, goal %.0fx: %s)\n",
                kGoalTolerance_m, loosest_tol, T / loosest->cpu_s, kGoalRealTime,
                T / loosest->cpu_s >= kGoalRealTime ? "met" : "NOT met");

  if (bin.empty()) return 0;
  // The whole process at the goal tolerance, and its parts.
  const Timed rows = repeat(runs, [&] { return run_sim_scenario_sampled(sc, at(kGoalTolerance_m), T, sc.output_dt_s); });
  const std::string dir = "/tmp/bench_sim." + std::to_string(getpid());
  char tol_arg[32];
  std::snprintf(tol_arg, sizeof tol_arg, "%g", kGoalTolerance_m);
  const std::string cmd = bin + " sim " + file + " --out " + dir + " --tolerance-m " + tol_arg;
  const Proc plain = process(cmd + " --no-figure > /dev/null", runs);
  const Proc fixed = process(cmd + " --no-figure --duration 1e-3 > /dev/null", runs);
  const Proc fig = process(cmd + " > /dev/null", std::min(runs, 3));
  std::system(("rm -rf " + dir).c_str());
  std::printf("sim: whole process (`softgrasp sim --tolerance-m %s`, CSV every %g s), CPU (wall) medians\n", tol_arg,
              sc.output_dt_s);
  std::printf("  %-44s %-10s %-10s %-10s %s\n", "", "CPU [s]", "real time", "wall [s]", "vs integrator alone");
  auto prow = [&](const char* name, double cpu, double wall) {
    std::printf("  %-44s %-10.4f %-10s %-10.4f %.2fx its CPU\n", name, cpu,
                (std::to_string(static_cast<long>(T / cpu)) + "x").c_str(), wall, cpu / goal->cpu_s);
  };
  prow("integrator alone (in-process)", goal->cpu_s, goal->wall_s);
  prow("integrator + CSV rows (in-process)", rows.cpu_s, rows.wall_s);
  prow("process, --duration 1e-3 (the fixed cost)", fixed.cpu_s, fixed.wall_s);
  prow("process, --no-figure", plain.cpu_s, plain.wall_s);
  prow("process, with the figure (python3 child)", fig.cpu_s, fig.wall_s);
  std::printf("  (rows: %ld, %.0f kB of CSV; %.1f us per row)\n", rows.last.rows, 1e-3 * static_cast<double>(rows.last.csv_bytes),
              1e6 * (rows.cpu_s - goal->cpu_s) / static_cast<double>(std::max(1L, rows.last.rows)));
  std::printf("sim: whole process without the figure %.0fx real time against the integrator's %.0fx: %.2fx "
              "(goal within 2x: %s)\n",
              T / plain.cpu_s, goal_rt, plain.cpu_s / goal->cpu_s, plain.cpu_s <= 2.0 * goal->cpu_s ? "met" : "NOT met");
  return 0;
}

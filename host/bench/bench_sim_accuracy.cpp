// Accuracy against cost of the dynamic simulator on the proposal's scenario (appendix A.5,
// examples/sim_proposal_llr.yaml, 5 s simulated; issue 22): per tolerance (accuracy.hpp's
// tolerance_m) the end-point error of the object's centre against a converged reference, the
// accepted steps and the integrator's real-time factor (median of RUNS, CPU time, one core).
// The reference is the adaptive integrator at the smallest tolerance (kMinTolerance_m), checked
// against a second method (fixed RK4 at 2.5e-5 s, with the same located events).
// tools/plot_sim_convergence.py reads the table (README's convergence figure); bench_sim is the
// speed at 1e-5 m and the whole `softgrasp sim` process.
// Usage: bench_sim_accuracy [SCENARIO] [RUNS]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "corpus/sim_run.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/sim/accuracy.hpp"

using namespace softgrasp;

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : std::string("examples/sim_proposal_llr.yaml");
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const Scenario sc = read_scenario(load_document(file), "");
  const double T = sc.duration_s;
  auto at = [&](double tol) { return scenario_tolerance_settings(sc, tol); };

  const SimRun ref = run_sim_scenario(sc, at(kMinTolerance_m), T);
  IntegratorSettings rk4 = sc.integrator;
  rk4.method = IntegratorMethod::kRk4Fixed;
  rk4.fixed_dt_s = 2.5e-5;
  const SimRun ref2 = run_sim_scenario(sc, rk4, T);
  std::printf("sim: proposal scenario (%s), %.3g s simulated; reference: adaptive at %g m (%ld steps), object at\n"
              "  (%.6f, %.6f, %.6f) mm; fixed RK4 at 2.5e-5 s differs from it by %.2e m\n",
              file.c_str(), T, kMinTolerance_m, ref.stats.accepted, 1e3 * ref.p_W_m.x(), 1e3 * ref.p_W_m.y(), 1e3 * ref.p_W_m.z(),
              (ref2.p_W_m - ref.p_W_m).norm());
  // The baseline: fixed RK4 at 1.6 ms, the route to ~1e-5 m before issue 22.
  IntegratorSettings base_set = rk4;
  base_set.fixed_dt_s = 1.6e-3;
  std::vector<double> base_cpu;
  SimRun base;
  for (int i = 0; i < runs; ++i) {
    base = run_sim_scenario(sc, base_set, T);
    base_cpu.push_back(base.cpu_s);
  }
  const double cb = median_of(base_cpu);
  std::printf("sim: error vs reference, steps, real-time factor (integrator alone, CPU, median of %d runs)\n", runs);
  std::printf("  %-14s %-14s %-10s %-10s %-8s %-10s %s\n", "tolerance [m]", "error [m]", "steps", "rejected", "events",
              "real time", "CPU vs baseline");
  std::printf("  baseline: fixed RK4 at 1.6 ms: error %.3e m, %ld steps, %.0fx real time\n", (base.p_W_m - ref.p_W_m).norm(),
              base.stats.accepted, T / cb);
  for (double tol : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
    std::vector<double> cpu;
    SimRun r;
    for (int i = 0; i < runs; ++i) {
      r = run_sim_scenario(sc, at(tol), T);
      cpu.push_back(r.cpu_s);
    }
    const double c = median_of(cpu);
    std::printf("  %-14.0e %-14.3e %-10ld %-10ld %-8ld %-10s %.2fx%s\n", tol, (r.p_W_m - ref.p_W_m).norm(), r.stats.accepted,
                r.stats.rejected, r.stats.events, (std::to_string(static_cast<long>(T / c)) + "x").c_str(), c / cb,
                r.status == IntegrateStatus::kOk ? "" : " (stopped)");
  }
  // Between the decades (2 and 5 per decade, one run each; not in the table above, which the
  // convergence figure reads): until the contact onset was integrated on its regular solution,
  // 3 of these 10 ended 1.5-2.2e-4 m off. The proposal scenario is mirror-symmetric about the
  // object's y-z plane, so its two contacts slide the same distance; their difference is a
  // second, reference-free check of the integration. A point is an outlier when its error exceeds
  // its tolerance (an accuracy the decades keep by 10-100 x) or 20 x the error at the next
  // tighter decade, and is above the reference's own spread (3 x its change at 10 x its
  // tolerance).
  std::printf("sim: between the decades (one run each): tolerance, error, error / tolerance, |slip0 - slip1| of the\n"
              "  mirror-image contacts (the reference: %.2e m)\n",
              ref.slip_m.size() == 2 ? std::fabs(ref.slip_m[0] - ref.slip_m[1]) : 0.0);
  const double floor_m = 3.0 * (run_sim_scenario(sc, at(10 * kMinTolerance_m), T).p_W_m - ref.p_W_m).norm();
  int outliers = 0, points = 0;
  for (double decade : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
    const double bound = 20.0 * (run_sim_scenario(sc, at(decade), T).p_W_m - ref.p_W_m).norm();
    for (double f : {2.0, 5.0}) {
      const double tol = f * decade;
      const SimRun r = run_sim_scenario(sc, at(tol), T);
      const double err = (r.p_W_m - ref.p_W_m).norm();
      const double asym = r.slip_m.size() == 2 ? std::fabs(r.slip_m[0] - r.slip_m[1]) : 0.0;
      const bool out = (err > tol || err > bound) && err > floor_m;
      outliers += out ? 1 : 0;
      ++points;
      std::printf("    between %-8.0e %-11.3e %-9.3f %-11.2e %s\n", tol, err, err / tol, asym, out ? "OUTLIER" : "");
    }
  }
  std::printf("sim: %d of %d in-between tolerances are outliers (floor %.1e m)%s\n", outliers, points, floor_m,
              outliers ? " (the error no longer follows the tolerance: docs/sim.md, \"Accuracy\")" : "");
  return 0;
}

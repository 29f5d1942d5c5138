// Accuracy against cost of the dynamic simulator on the proposal's scenario (appendix A.5,
// examples/sim_proposal_llr.yaml, 5 s simulated; issue 22): per tolerance (accuracy.hpp's
// tolerance_m) the end-point error of the object's centre against a converged reference, the
// accepted steps and the integrator's real-time factor (median of RUNS, CPU time, one core).
// The reference is the adaptive integrator at 1e-11 m, checked against a second method (fixed
// RK4 at 2.5e-5 s, with the same located latch events). With SOFTGRASP_BIN the whole
// `softgrasp sim` process too (median wall time, --no-figure and with the figure).
// Usage: bench_sim_accuracy [SCENARIO] [RUNS] [SOFTGRASP_BIN]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "softgrasp/io/document.hpp"
#include "softgrasp/sim/accuracy.hpp"
#include "softgrasp/sim/scenario_input.hpp"

using namespace softgrasp;

namespace {

double cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Run {
  double cpu_s = 0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  IntegratorStats stats;
  IntegrateStatus status = IntegrateStatus::kOk;
};

Run simulate(const Scenario& sc, const IntegratorSettings& set, double T) {
  auto ctl = std::make_shared<GripController>(sc.grip);
  SimData d = make_sim_data(sc.model, ctl);
  d.settings = set;
  set_state(sc.model, d, sc.initial_object, sc.q0, sc.qd0);
  const double c0 = cpu_s();
  Run r;
  r.status = advance_to(sc.model, d, T);
  r.cpu_s = cpu_s() - c0;
  r.p = object_state(sc.model, d).p_W_m;
  r.stats = d.stats;
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double process_wall_s(const std::string& cmd) {
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != 0) std::fprintf(stderr, "'%s' exited %d\n", cmd.c_str(), WIFEXITED(rc) ? WEXITSTATUS(rc) : rc);
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : std::string("examples/sim_proposal_llr.yaml");
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const std::string bin = argc > 3 ? argv[3] : std::string();
  const Scenario sc = read_scenario(load_document(file), "");
  const double T = sc.duration_s;
  const double h_max = sc.integrator.h_max_s;
  auto at = [&](double tol) {
    IntegratorSettings s = tolerance_settings(sc.model, tol);
    s.h_max_s = h_max;
    return s;
  };

  const Run ref = simulate(sc, at(1e-11), T);
  IntegratorSettings rk4 = sc.integrator;
  rk4.method = IntegratorMethod::kRk4Fixed;
  rk4.fixed_dt_s = 2.5e-5;
  const Run ref2 = simulate(sc, rk4, T);
  std::printf("sim: proposal scenario (%s), %.3g s simulated; reference: adaptive at 1e-11 m (%ld steps), object at\n"
              "  (%.6f, %.6f, %.6f) mm; fixed RK4 at 2.5e-5 s differs from it by %.2e m\n",
              file.c_str(), T, ref.stats.accepted, 1e3 * ref.p.x(), 1e3 * ref.p.y(), 1e3 * ref.p.z(),
              (ref2.p - ref.p).norm());
  std::printf("sim: error vs reference, steps, real-time factor (integrator alone, CPU, median of %d runs)\n", runs);
  std::printf("  %-14s %-14s %-10s %-10s %-8s %-12s\n", "tolerance [m]", "error [m]", "steps", "rejected", "events",
              "real time");
  for (double tol : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
    std::vector<double> cpu;
    Run r;
    for (int i = 0; i < runs; ++i) {
      r = simulate(sc, at(tol), T);
      cpu.push_back(r.cpu_s);
    }
    const double c = median(cpu);
    std::printf("  %-14.0e %-14.3e %-10ld %-10ld %-8ld %.0fx%s\n", tol, (r.p - ref.p).norm(), r.stats.accepted,
                r.stats.rejected, r.stats.events, T / c, r.status == IntegrateStatus::kOk ? "" : " (stopped)");
  }
  if (!bin.empty()) {
    const std::string dir = "/tmp/bench_sim_accuracy." + std::to_string(getpid());
    const std::string base = bin + " sim " + file + " --out " + dir + " > /dev/null";
    std::vector<double> plain, fig;
    for (int i = 0; i < runs; ++i) plain.push_back(process_wall_s(base + " --no-figure"));
    for (int i = 0; i < std::min(runs, 3); ++i) fig.push_back(process_wall_s(base));
    std::system(("rm -rf " + dir).c_str());
    std::printf("sim: whole process (`softgrasp sim`, default tolerance %g m, CSV every %g s): median %.4f s wall "
                "(%.0fx real time) without the figure, %.3f s (%.1fx) with it\n",
                sc.tolerance_m, sc.output_dt_s, median(plain), T / median(plain), median(fig), T / median(fig));
  }
  return 0;
}

// Benchmark of continuous grasp synthesis (issue 16: interactive speed, every start converged).
// Each case is planned in the same run by
//   baseline   the method before issue 16: one Ipopt program holding every load's forces,
//              Ipopt's limited-memory (L-BFGS) Hessian, 400 iterations per program;
//   exchange   the exact Hessian of the Lagrangian and the load exchange (only the active loads
//              in the program; continuous_synthesis.hpp), 150 iterations per program, restarts.
// Cases:
//   ellipsoid  3 point contacts on a 40/40/38 mm, 0.23 kg ellipsoid, mu 0.5, its weight in 26
//              directions (goal: <= 2.2180 N in <= 1 s; 2.2180 N is the best a CasADi + Ipopt
//              multi-start with exact Hessian reached, 60 starts);
//   apple demo examples/apple_plan.yaml as `make demo` plans it (criterion preload; goal <= 1 s);
//   k = 5      the ellipsoid with 5 contacts and 416 directions (goal <= 5 s; one run, exchange
//              only unless --all: the baseline took 150 s).
// Prints per row: the plan's value [N] (eq. 3.4; preload: the executable preload value), the
// starts that converged, the median wall and CPU time of RUNS runs (1 thread), and the time ratio
// to the baseline measured here. Timings are medians of this run; nothing passes or fails on time.
//   bench_synthesis [RUNS] [--all]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "softgrasp/grasp/loads.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/plan_input.hpp"
#include "softgrasp/synthesis/planner.hpp"

using namespace softgrasp;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

SynthesisProblem ellipsoid(int k, int directions) {
  SynthesisProblem p;
  p.object.shape = make_superquadric({0.040, 0.040, 0.038}, 1.0, 1.0);
  p.mu = 0.5;
  p.k = k;
  p.loads = gravity_loads(0.23, kStandardGravity_m_s2, directions, Eigen::Vector3d::Zero());
  return p;
}

PlanOptions baseline(PlanOptions o) {
  o.continuous.exact_hessian = false;
  o.continuous.exchange = false;
  o.continuous.max_iterations = 400;
  o.continuous.max_restarts = 0;
  return o;
}

struct Row {
  double value_N = 0, wall_s = 0, cpu_s = 0;
  int converged = 0, starts = 0, iterations = 0;
};

Row run(const SynthesisProblem& p, const PlanOptions& o, int runs) {
  std::vector<double> wall, cpu;
  Plan plan;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    plan = plan_grasp(p, o);
    cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  Row row;
  row.value_N = o.objective == PlanObjective::kPreload ? plan.hold.value_N : plan.evaluation.quality;
  row.wall_s = median(wall);
  row.cpu_s = median(cpu);
  row.starts = static_cast<int>(plan.local_optima.size());
  for (const auto& lo : plan.local_optima) { row.converged += lo.converged ? 1 : 0; row.iterations += lo.iterations; }
  return row;
}

void print(const char* label, const Row& r, const Row* base) {
  std::printf("  %-44s %10.5f %6d/%-3d %7d %9.3f %9.3f", label, r.value_N, r.converged, r.starts, r.iterations, r.wall_s, r.cpu_s);
  if (base) std::printf("   x%.1f faster", base->wall_s / r.wall_s);
  std::printf("\n");
}

void header(const char* title) {
  std::printf("\n%s\n  %-44s %10s %10s %7s %9s %9s\n", title, "method", "value_N", "converged", "iters", "wall_s", "cpu_s");
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  bool all = false;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--all") == 0) all = true;
    else runs = std::max(1, std::atoi(argv[a]));
  }
  std::printf("continuous synthesis (issue 16): medians of %d runs, 1 thread; value_N: eq. 3.4 (the apple demo: its\n"
              "executable preload value); converged: starts that ended optimal; iters: Ipopt iterations over all starts\n", runs);

  PlanOptions o;
  o.threads = 1;
  header("ellipsoid 40/40/38 mm, 0.23 kg, k = 3 point contacts, mu 0.5, weight in 26 directions (goal <= 2.2180 N in <= 1 s)");
  const SynthesisProblem e = ellipsoid(3, 26);
  const Row b6 = run(e, baseline(o), runs);
  print("baseline (L-BFGS, all loads), 6 starts", b6, nullptr);
  print("exchange + exact Hessian, 6 starts", run(e, o, runs), &b6);
  PlanOptions o12 = o;
  o12.starts = 12;
  print("exchange + exact Hessian, 12 starts", run(e, o12, runs), &b6);

  header("apple demo: examples/apple_plan.yaml (criterion preload, 52 loads, spacing and exclusions; goal <= 1 s)");
  PlanSetup demo = read_plan_input(load_document("examples/apple_plan.yaml"));
  demo.options.threads = 1;
  demo.options.quiet = true;
  const Row bd = run(demo.problem, baseline(demo.options), runs);
  print("baseline (L-BFGS, all loads), 6 starts", bd, nullptr);
  print("exchange + exact Hessian, 6 starts", run(demo.problem, demo.options, runs), &bd);

  header("ellipsoid, k = 5 point contacts, weight in 416 directions (goal <= 5 s; one run)");
  const SynthesisProblem e5 = ellipsoid(5, 416);
  Row b5;
  if (all) {
    b5 = run(e5, baseline(o), 1);
    print("baseline (L-BFGS, all loads), 6 starts", b5, nullptr);
  }
  print("exchange + exact Hessian, 6 starts", run(e5, o, 1), all ? &b5 : nullptr);
  if (!all) std::printf("  (baseline skipped: 150 s on main before issue 16; run with --all to measure it here)\n");
  return 0;
}

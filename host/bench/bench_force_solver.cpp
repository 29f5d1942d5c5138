// Benchmark of the force-distribution solvers: the dedicated interior-point solver
// (force_solver.hpp) against the Ipopt reference (ipopt_force_solver.hpp) on the same fixed,
// seeded random feasible problems (linf, point contacts with friction, finite damage limits),
// k = 2..6 contacts. Prints medians over batches, thread CPU time and wall clock (steady_clock),
// and a line with issue 16's goal (<= 10 us CPU per solve at k = 5) and the measured value;
// no pass/fail exit status.
//
// Instruction-count mode (stable on a noisy machine):
//   bench_force_solver --count SET      SET = 2..6 (linf, k contacts), l2 or ms (k = 5)
// solves each of the same 100 problems once and prints the mean iterations; run it under
//   valgrind --tool=callgrind --toggle-collect='softgrasp::solve_*' bench_force_solver --count 5
// and divide the reported instructions by 100 for instructions per solve.
// bench_force_solver --values K N prints the optima of the first N timed problems of row K.

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <ctime>
#include <vector>

#include "softgrasp/grasp/force_solver.hpp"
#include "softgrasp/grasp/random_force_problem.hpp"
#include "softgrasp/grasp/ipopt_force_solver.hpp"

using namespace softgrasp;

namespace {

constexpr double kPi = 3.14159265358979323846;
using Clock = std::chrono::steady_clock;

/// The shared generator with damage limits and point contacts (random_force_problem.hpp).
ForceProblem random_problem(std::mt19937& rng, int k, Criterion crit) {
  return random_feasible_problem(rng, k, crit, /*soft=*/false, /*damage=*/true);
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// CPU time of this thread [us] (the goal is stated in CPU time: on these shared machines the
/// wall clock also counts the other engineers' builds).
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * double(ts.tv_sec) + 1e-3 * double(ts.tv_nsec);
}

/// Medians over batches of the mean wall and CPU time per solve [us]; each batch solves every
/// problem once.
struct BatchTimes {
  double wall_us = 0, cpu_us = 0;
};
template <class F>
BatchTimes time_batches(const std::vector<ForceProblem>& probs, int batches, F&& solve_one) {
  std::vector<double> wall, cpu;
  for (int b = 0; b < batches; ++b) {
    const auto t0 = Clock::now();
    const double c0 = thread_cpu_us();
    for (const ForceProblem& p : probs) solve_one(p);
    const double c1 = thread_cpu_us();
    const auto t1 = Clock::now();
    wall.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / probs.size());
    cpu.push_back((c1 - c0) / probs.size());
  }
  return {median(wall), median(cpu)};
}

/// --count mode: one solve per problem of the named set, no timing, no Ipopt.
int count_mode(const char* set) {
  constexpr int kProblems = 100;
  const std::string name(set);
  std::vector<ForceProblem> probs;
  bool ms = false;
  if (name == "l2" || name == "ms") {
    std::mt19937 rng(555u);  // the same problems as the timed l2 / max-scale rows
    std::vector<ForceProblem> l2, lin;
    for (int i = 0; i < kProblems; ++i) l2.push_back(random_problem(rng, 5, Criterion::kL2));
    for (int i = 0; i < kProblems; ++i) lin.push_back(random_problem(rng, 5, Criterion::kLinf));
    ms = name == "ms";
    probs = ms ? lin : l2;
  } else {
    const int k = std::atoi(set);
    if (k < 1 || k > 8) return 2;
    std::mt19937 rng(1000u + k);
    for (int i = 0; i < kProblems; ++i) probs.push_back(random_problem(rng, k, Criterion::kLinf));
  }
  ForceSolverWorkspace ws(8);
  const ForceSolverSettings st;
  ForceSolution sol;
  ScaleSolution ssol;
  int fails = 0;
  double iters = 0;
  for (const ForceProblem& p : probs) {
    if (ms) {
      fails += solve_max_scale(p, st, ws, ssol) != SolveStatus::kOptimal;
      iters += ssol.iterations;
    } else {
      fails += solve_forces(p, st, ws, sol) != SolveStatus::kOptimal;
      iters += sol.iterations;
    }
  }
  std::printf("set %s: %d solves, mean %.2f iterations, %d not optimal\n", set, kProblems, iters / kProblems, fails);
  return 0;
}

/// --values K N: the optimal linf values of the first N problems of row k (the timed set), one
/// per line at full precision (the Python suite solves the same problems through numpy).
int values_mode(int k, int n) {
  if (k < 1 || k > 8 || n < 1 || n > 100000) return 2;
  std::mt19937 rng(1000u + k);
  ForceSolverWorkspace ws(8);
  ForceSolution sol;
  for (int i = 0; i < n; ++i) {
    const SolveStatus s = solve_forces(random_problem(rng, k, Criterion::kLinf), ForceSolverSettings{}, ws, sol);
    std::printf("%.17g %s\n", s == SolveStatus::kOptimal ? sol.value : std::nan(""), to_string(s));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--count") return count_mode(argv[2]);
  if (argc == 4 && std::string(argv[1]) == "--values") return values_mode(std::atoi(argv[2]), std::atoi(argv[3]));
  const int kProblems = 100, kBatches = 200, kIpoptSolves = 30;
  ForceSolverWorkspace ws(8);
  const ForceSolverSettings st;
  IpoptSettings ist;
  ForceSolution sol;
  ScaleSolution ssol;
  std::printf("force-distribution solvers: linf, point contacts with friction, finite damage limits\n");
  std::printf("%d problems per k; dedicated: median of %d batches; Ipopt: median of %d single solves\n"
              "(max_rel_diff over the problems both solved; ded_fail of %d, ipopt_fail of %d)\n\n",
              kProblems, kBatches, kIpoptSolves, kProblems, kIpoptSolves);
  std::printf("%3s %13s %13s %12s %8s %12s %10s %9s %9s\n", "k", "ded_cpu_us", "ded_wall_us", "ipopt_us", "ratio",
              "max_rel_diff", "mean_iter", "ded_fail", "ipopt_fail");
  double cpu_k5 = 0, wall_k5 = 0, worst_rel = 0;
  for (int k = 2; k <= 6; ++k) {
    std::mt19937 rng(1000u + k);
    std::vector<ForceProblem> probs;
    for (int i = 0; i < kProblems; ++i) probs.push_back(random_problem(rng, k, Criterion::kLinf));
    int failures = 0, ip_failures = 0;
    double iters = 0;
    for (const auto& p : probs) {
      if (solve_forces(p, st, ws, sol) != SolveStatus::kOptimal) ++failures;
      iters += sol.iterations;
    }
    const BatchTimes ded = time_batches(probs, kBatches, [&](const ForceProblem& p) { solve_forces(p, st, ws, sol); });
    // Ipopt on the first kIpoptSolves problems, timed one by one; values compared.
    std::vector<double> ip_times;
    double max_rel = 0;
    for (int i = 0; i < kIpoptSolves; ++i) {
      ForceSolution a, b;
      solve_forces(probs[i], st, ws, a);
      const auto t0 = Clock::now();
      const SolveStatus sb = solve_forces_ipopt(probs[i], ist, b);
      const auto t1 = Clock::now();
      ip_times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      if (sb != SolveStatus::kOptimal || a.status != SolveStatus::kOptimal) {
        ip_failures += sb != SolveStatus::kOptimal;
        continue;
      }
      max_rel = std::max(max_rel, std::fabs(a.value - b.value) / std::max(std::fabs(a.value), 1e-300));
    }
    const double ip = median(ip_times);
    // ratio: Ipopt's wall time over the dedicated solver's (both measured the same way).
    std::printf("%3d %13.2f %13.2f %12.1f %8.0f %12.2e %10.2f %9d %9d\n", k, ded.cpu_us, ded.wall_us, ip,
                ip / ded.wall_us, max_rel, iters / kProblems, failures, ip_failures);
    worst_rel = std::max(worst_rel, max_rel);
    if (k == 5) cpu_k5 = ded.cpu_us, wall_k5 = ded.wall_us;
  }

  // Dedicated solver only, k = 5: the l2 criterion and the max-scale problem.
  std::mt19937 rng(555u);
  std::vector<ForceProblem> l2, lin;
  for (int i = 0; i < kProblems; ++i) l2.push_back(random_problem(rng, 5, Criterion::kL2));
  for (int i = 0; i < kProblems; ++i) lin.push_back(random_problem(rng, 5, Criterion::kLinf));
  const double t_l2 = time_batches(l2, kBatches, [&](const ForceProblem& p) { solve_forces(p, st, ws, sol); }).cpu_us;
  const double t_ms =
      time_batches(lin, kBatches, [&](const ForceProblem& p) { solve_max_scale(p, st, ws, ssol); }).cpu_us;
  int l2_fail = 0, ms_fail = 0;
  for (const auto& p : l2) l2_fail += solve_forces(p, st, ws, sol) != SolveStatus::kOptimal;
  for (const auto& p : lin) ms_fail += solve_max_scale(p, st, ws, ssol) != SolveStatus::kOptimal;
  std::printf("\nk = 5, dedicated (CPU): l2 criterion %.2f us/solve (%d not optimal), max-scale %.2f us/solve (%d not optimal)\n",
              t_l2, l2_fail, t_ms, ms_fail);
  // Issue 16's goal, stated on the linf k = 5 row; the optima must agree with Ipopt to 1e-8.
  std::printf("goal: <= 10 us per solve at k = 5 (linf, CPU): measured %.2f us CPU (%.2f us wall): %s; "
              "largest relative difference of optima from Ipopt %.2e (limit 1e-8): %s\n",
              cpu_k5, wall_k5, cpu_k5 <= 10 ? "met" : "NOT met", worst_rel, worst_rel <= 1e-8 ? "ok" : "EXCEEDED");
  return 0;
}

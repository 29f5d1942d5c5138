// Benchmark of the search methods of `softgrasp plan` (issue 16; proposal section 3.4) on the
// synthesis corpus (corpus/synthesis_corpus.hpp): continuous (coarse starts + Ipopt), exhaustive
// (every k-subset of n nodes, n per k printed), fd (finite-difference gradient descent from the
// same starts) and stochastic (simulated annealing from the same starts, seed 1). Every method
// runs through plan_grasp on one thread with its defaults but 3 starts (kStarts: the whole run
// stays near 10 minutes; the 416-load case dominates), and every plan is re-evaluated
// exactly (eq. 3.4's worst load, stable grasps only), so the values compare.
// Per case and method: value reached [N], wall time [s], starts converged / starts (local
// methods), then the best value any method found and each method's gap to it [%]. Summary: per
// method, the cases where it found the best known value (within 0.1 %) and its median time.
// Timings are wall-clock on this machine; nothing here passes or fails on time.
//
//   bench_synthesis_methods [EXAMPLES_DIR] [CASE...]     (default examples; all cases)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "corpus/synthesis_corpus.hpp"
#include "softgrasp/synthesis/planner.hpp"

using namespace softgrasp;

namespace {

constexpr PlanMethod kMethods[] = {PlanMethod::kContinuous, PlanMethod::kExhaustive, PlanMethod::kFd, PlanMethod::kStochastic};
constexpr int kNumMethods = 4;
constexpr int kStarts = 3;  // of every local method (plan's default is 6): keeps the run to ~10 minutes

struct Run {
  double value_N = kInf;
  double seconds = 0;
  int converged = 0, starts = 0;
  long long evaluations = 0;  // fd, stochastic: value evaluations over all starts
};

Run run_method(const SynthesisCase& c, PlanMethod m) {
  PlanOptions o;
  o.method = m;
  o.threads = 1;
  o.starts = kStarts;
  o.exhaustive_nodes = c.exhaustive_nodes;
  const auto t0 = std::chrono::steady_clock::now();
  const Plan plan = plan_grasp(c.problem, o);
  Run r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (plan.found) r.value_N = plan.evaluation.quality;
  r.starts = static_cast<int>(plan.local_optima.size());
  for (const auto& lo : plan.local_optima) {
    r.converged += lo.converged;
    r.evaluations += lo.iterations;
  }
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string examples = argc > 1 ? argv[1] : "examples";
  std::vector<std::string> only(argv + std::min(argc, 2), argv + argc);
  std::vector<SynthesisCase> corpus = synthesis_corpus(examples);
  if (!only.empty())
    corpus.erase(std::remove_if(corpus.begin(), corpus.end(),
                                [&](const SynthesisCase& c) { return std::find(only.begin(), only.end(), c.name) == only.end(); }),
                 corpus.end());
  std::printf("search methods of softgrasp plan on %zu cases (criterion linf, one thread, %d starts, otherwise defaults: "
              "fd <= %d and stochastic %d evaluations per start, seed 1; value = exact worst-load quality of the plan)\n",
              corpus.size(), kStarts, FdOptions{}.max_evaluations, StochasticOptions{}.max_evaluations);
  std::vector<int> wins(kNumMethods, 0);
  std::vector<std::vector<double>> times(kNumMethods);
  for (const SynthesisCase& c : corpus) {
    std::printf("\n%s: %s; exhaustive n = %d\n", c.name.c_str(), c.description.c_str(), c.exhaustive_nodes);
    std::printf("  %-11s %12s %10s %9s %12s\n", "method", "value_N", "seconds", "converged", "evaluations");
    Run runs[kNumMethods];
    double best = kInf;
    for (int m = 0; m < kNumMethods; ++m) {
      runs[m] = run_method(c, kMethods[m]);
      best = std::fmin(best, runs[m].value_N);
      times[static_cast<size_t>(m)].push_back(runs[m].seconds);
      const Run& r = runs[m];
      char conv[32] = "-", ev[32] = "-";
      if (kMethods[m] != PlanMethod::kExhaustive) std::snprintf(conv, sizeof conv, "%d/%d", r.converged, r.starts);
      if (kMethods[m] == PlanMethod::kFd || kMethods[m] == PlanMethod::kStochastic) std::snprintf(ev, sizeof ev, "%lld", r.evaluations);
      std::printf("  %-11s %12.6f %10.3f %9s %12s\n", to_string(kMethods[m]), r.value_N, r.seconds, conv, ev);
      std::fflush(stdout);
    }
    std::printf("  best %.6f N; gap to it:", best);
    for (int m = 0; m < kNumMethods; ++m) {
      std::printf("  %s %.3f %%", to_string(kMethods[m]), 100 * (runs[m].value_N / best - 1));
      if (runs[m].value_N <= best * 1.001) ++wins[static_cast<size_t>(m)];
    }
    std::printf("\n");
  }
  std::printf("\nsummary over %zu cases\n  %-11s %22s %16s\n", corpus.size(), "method", "best known (0.1 %)", "median seconds");
  for (int m = 0; m < kNumMethods; ++m)
    std::printf("  %-11s %17d/%-4zu %16.3f\n", to_string(kMethods[m]), wins[static_cast<size_t>(m)], corpus.size(),
                median(times[static_cast<size_t>(m)]));
  return 0;
}

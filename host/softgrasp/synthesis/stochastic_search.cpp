#include "softgrasp/synthesis/stochastic_search.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "softgrasp/synthesis/layout_value.hpp"

namespace softgrasp {
namespace {

// Draws defined here rather than by <random>'s distributions, whose algorithms the standard
// leaves to the library: the same seed gives the same plan on every toolchain.
struct Draws {
  std::mt19937_64 rng;
  double uniform() { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();  // u1 in (0, 1]
    return std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
};

void check_options(const StochasticOptions& o) {
  if (o.max_evaluations < 1) throw std::invalid_argument("stochastic: max_evaluations must be >= 1");
  if (!(o.sigma_start > 0) || !(o.sigma_end > 0))
    throw std::invalid_argument("stochastic: sigma_start and sigma_end must be > 0 (chart units)");
  if (!(o.temperature_start > 0) || !(o.temperature_end > 0))
    throw std::invalid_argument("stochastic: temperature_start and temperature_end must be > 0 (fractions of the start value)");
}

}  // namespace

LocalOptimum stochastic_search(const SynthesisProblem& pr, const std::vector<SurfacePoint>& start,
                               const StochasticOptions& o, ForceSolverWorkspace& ws) {
  check_options(o);
  if (static_cast<int>(start.size()) != pr.k)
    throw std::invalid_argument("stochastic: start has " + std::to_string(start.size()) + " points, give k = " +
                                std::to_string(pr.k));
  const std::shared_ptr<const Surface> surf = object_surface(pr.object);
  const std::vector<int> free = free_contacts(pr);
  LocalOptimum lo;
  lo.points = start;
  lo.nlp_value = exact_quality(pr, start, ws);
  lo.iterations = 1;
  if (!std::isfinite(lo.nlp_value)) { lo.status = "infeasible-start"; return lo; }
  lo.status = "cooled";
  lo.converged = true;
  if (free.empty()) return lo;
  Draws d{std::mt19937_64(o.seed)};
  const double v0 = lo.nlp_value;
  std::vector<SurfacePoint> x = start;
  double v = v0;
  const double n = o.max_evaluations;
  for (; lo.iterations < o.max_evaluations; ++lo.iterations) {
    const double u = lo.iterations / n;
    const double sigma = o.sigma_start * std::pow(o.sigma_end / o.sigma_start, u);
    const double T = v0 * o.temperature_start * std::pow(o.temperature_end / o.temperature_start, u);
    const size_t i = static_cast<size_t>(free[static_cast<size_t>(d.uniform() * static_cast<double>(free.size()))]);
    const double a = sigma * d.normal(), b = sigma * d.normal();
    const double r = d.uniform();  // drawn for every move, so the sequence does not depend on the values
    std::vector<SurfacePoint> y = x;
    y[i] = moved_point(*surf, x[i], a, b);
    const double vy = exact_quality(pr, y, ws);
    if (!std::isfinite(vy)) continue;
    if (vy > v && !(r < std::exp(-(vy - v) / T))) continue;
    x = std::move(y);
    v = vy;
    ++lo.recentres;
    if (o.on_accept) o.on_accept(x, v);
    if (v < lo.nlp_value) { lo.nlp_value = v; lo.points = x; }
  }
  return lo;
}

}  // namespace softgrasp

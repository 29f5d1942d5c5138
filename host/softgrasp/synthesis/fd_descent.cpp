#include "softgrasp/synthesis/fd_descent.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "softgrasp/synthesis/layout_value.hpp"

namespace softgrasp {
namespace {

void check_options(const FdOptions& o) {
  if (!(o.difference_step > 0) || !(o.min_difference_step > 0) || o.min_difference_step > o.difference_step)
    throw std::invalid_argument("fd: difference_step and min_difference_step must be > 0, min <= difference_step");
  if (!(o.initial_step > 0) || !(o.max_step >= o.initial_step) || !(o.step_tol > 0))
    throw std::invalid_argument("fd: give 0 < step_tol, 0 < initial_step <= max_step");
  if (!(o.gradient_tol >= 0) || !(o.armijo > 0 && o.armijo < 1))
    throw std::invalid_argument("fd: gradient_tol must be >= 0 and armijo in (0, 1)");
  if (o.max_evaluations < 1) throw std::invalid_argument("fd: max_evaluations must be >= 1");
}

// The least-norm point of the convex hull of the vectors (Frank-Wolfe with exact line search:
// the bundle is small, a few hundred iterations settle it to far below the step tolerance).
std::vector<double> least_norm_combination(const std::vector<std::vector<double>>& G) {
  std::vector<double> w = G.front();
  for (int it = 0; it < 300; ++it) {
    size_t best = 0;
    double best_dot = 0;
    for (size_t j = 0; j < G.size(); ++j) {
      double d = 0;
      for (size_t c = 0; c < w.size(); ++c) d += G[j][c] * w[c];
      if (j == 0 || d < best_dot) { best_dot = d; best = j; }
    }
    double ww = 0, gg = 0;
    for (size_t c = 0; c < w.size(); ++c) {
      ww += w[c] * w[c];
      gg += (G[best][c] - w[c]) * (G[best][c] - w[c]);
    }
    if (!(gg > 0) || ww - best_dot <= 1e-15 * ww) break;  // w is already the least-norm point
    const double t = std::clamp((ww - best_dot) / gg, 0.0, 1.0);
    for (size_t c = 0; c < w.size(); ++c) w[c] += t * (G[best][c] - w[c]);
  }
  return w;
}

}  // namespace

LocalOptimum fd_descent(const SynthesisProblem& pr, const std::vector<SurfacePoint>& start, const FdOptions& o,
                        ForceSolverWorkspace& ws) {
  check_options(o);
  if (static_cast<int>(start.size()) != pr.k)
    throw std::invalid_argument("fd: start has " + std::to_string(start.size()) + " points, give k = " + std::to_string(pr.k));
  const std::shared_ptr<const Surface> surf = object_surface(pr.object);
  const std::vector<int> free = free_contacts(pr);
  const size_t n = 2 * free.size();
  LocalOptimum lo;
  lo.points = start;
  lo.nlp_value = exact_quality(pr, start, ws);
  lo.iterations = 1;
  auto value = [&](const std::vector<SurfacePoint>& x) {
    ++lo.iterations;
    return exact_quality(pr, x, ws);
  };
  // x moved by step[c] along every chart coordinate c (charts centred at x's points).
  auto moved = [&](const std::vector<SurfacePoint>& x, const std::vector<double>& step) {
    std::vector<SurfacePoint> y = x;
    for (size_t j = 0; j < free.size(); ++j) {
      if (step[2 * j] == 0 && step[2 * j + 1] == 0) continue;
      const size_t i = static_cast<size_t>(free[j]);
      y[i] = moved_point(*surf, x[i], step[2 * j], step[2 * j + 1]);
    }
    return y;
  };
  if (!std::isfinite(lo.nlp_value)) { lo.status = "infeasible-start"; return lo; }
  if (n == 0) { lo.status = "converged"; lo.converged = true; return lo; }
  double h = o.difference_step, alpha = o.initial_step;
  std::vector<double> g(n), g_prev(n, 0.0), e(n, 0.0);
  bool have_prev = false;
  // Backtracking from min(2 alpha, max_step) along the unit direction dir, slope = its
  // directional derivative estimate (< 0). True when a step was accepted.
  bool out_of_budget = false;
  auto line_search = [&](const std::vector<double>& dir, double slope) {
    const double f = lo.nlp_value;
    for (double a = std::fmin(2 * alpha, o.max_step); a >= o.step_tol; a *= 0.5) {
      if (lo.iterations >= o.max_evaluations) { out_of_budget = true; return false; }
      std::vector<double> step(n);
      for (size_t c = 0; c < n; ++c) step[c] = a * dir[c];
      std::vector<SurfacePoint> x = moved(lo.points, step);
      const double ft = value(x);
      if (ft <= f + o.armijo * a * slope) {
        lo.points = std::move(x);
        lo.nlp_value = ft;
        alpha = a;
        ++lo.recentres;
        if (o.on_step) o.on_step(lo.points, lo.nlp_value);
        return true;
      }
    }
    return false;
  };
  // Central differences at x (value fx) with step h; the lowest difference point, when lower
  // than fx, as c (x + h e_c) or n + c (x - h e_c), else 2n.
  auto gradient = [&](const std::vector<SurfacePoint>& x, double fx, std::vector<double>& gr, double& f_low, size_t& c_low) {
    f_low = fx;
    c_low = 2 * n;
    for (size_t c = 0; c < n; ++c) {
      e[c] = h;
      const double fp = value(moved(x, e));
      e[c] = -h;
      const double fm = value(moved(x, e));
      e[c] = 0;
      const bool p = std::isfinite(fp), m = std::isfinite(fm);
      gr[c] = p && m ? (fp - fm) / (2 * h) : p ? (fp - fx) / h : m ? (fx - fm) / h : 0.0;
      if (fp < f_low) { f_low = fp; c_low = c; }
      if (fm < f_low) { f_low = fm; c_low = c + n; }
    }
  };
  auto norm = [](const std::vector<double>& v) {
    double s2 = 0;
    for (double x : v) s2 += x * x;
    return std::sqrt(s2);
  };
  std::mt19937_64 rng(1);  // the sampling below: deterministic
  for (;;) {
    if (lo.iterations + static_cast<int>(2 * n) > o.max_evaluations) { lo.status = "budget"; break; }
    const double f = lo.nlp_value;
    double f_best;
    size_t c_best;
    gradient(lo.points, f, g, f_best, c_best);
    const double gn = norm(g);
    if (gn <= o.gradient_tol * f) { lo.status = "converged"; lo.converged = true; break; }
    std::vector<double> d(n);
    // Zigzag across a kink (this gradient and the last point apart, as those of the two sides
    // of max(V1, V2) do): first along the least-norm convex combination of the two, which points
    // along the kink (a two-element bundle). The previous gradient is in the previous charts,
    // which turn little over a step.
    double gg = 0;
    for (size_t c = 0; c < n; ++c) gg += g[c] * g_prev[c];
    const bool zigzag = have_prev && gg < 0;
    const std::vector<double> g_last = g_prev;
    g_prev = g;
    have_prev = true;
    if (zigzag) {
      const std::vector<double> w = least_norm_combination({g, g_last});
      const double wn = norm(w);
      if (wn > o.gradient_tol * f) {
        for (size_t c = 0; c < n; ++c) d[c] = -w[c] / wn;
        if (line_search(d, -wn)) continue;
        if (out_of_budget) { lo.status = "budget"; break; }
      }
    }
    for (size_t c = 0; c < n; ++c) d[c] = -g[c] / gn;
    if (line_search(d, -gn)) continue;
    if (out_of_budget) { lo.status = "budget"; break; }
    // No decrease along the estimate: V has a kink here (loads or contacts tied for worst),
    // where the central difference averages the sides. A difference point lower than V(x) is a
    // descent direction by itself: search along that coordinate.
    if (c_best < 2 * n) {
      std::fill(d.begin(), d.end(), 0.0);
      d[c_best % n] = c_best < n ? 1.0 : -1.0;
      if (line_search(d, (f_best - f) / h)) continue;
      if (out_of_budget) { lo.status = "budget"; break; }
    }
    // Gradient sampling (Burke, Lewis & Overton, SIAM J. Optim. 15(3), 2005): gradients at n
    // points at distance 4 h from x; the least-norm element of their convex hull (with x's) is a
    // descent direction of the nonsmooth V where no single gradient is.
    if (lo.iterations + static_cast<int>(2 * n * (n + 1)) <= o.max_evaluations) {
      std::vector<std::vector<double>> bundle{g};
      for (size_t j = 0; j < n; ++j) {
        std::vector<double> u(n);
        for (double& v : u) v = static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5;
        const double un = norm(u);
        for (double& v : u) v *= 4 * h / un;
        const std::vector<SurfacePoint> y = moved(lo.points, u);
        const double fy = value(y);
        if (!std::isfinite(fy)) continue;
        std::vector<double> gy(n);
        double fl;
        size_t cl;
        gradient(y, fy, gy, fl, cl);
        bundle.push_back(gy);
      }
      const std::vector<double> w = least_norm_combination(bundle);
      const double wn = norm(w);
      if (wn > o.gradient_tol * f) {
        for (size_t c = 0; c < n; ++c) d[c] = -w[c] / wn;
        if (line_search(d, -wn)) continue;
        if (out_of_budget) { lo.status = "budget"; break; }
      }
    }
    // Nothing lower within h: refine the differences, else stop.
    if (h > o.min_difference_step) {
      h = std::fmax(h / 4, o.min_difference_step);
      alpha = o.initial_step;
      continue;
    }
    lo.status = "stationary";
    lo.converged = true;
    break;
  }
  return lo;
}

}  // namespace softgrasp

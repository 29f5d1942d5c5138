#include "softgrasp/fit/least_squares.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace softgrasp {
namespace {

// Continued fraction of the regularised incomplete beta function I_x(a, b), modified Lentz
// (Press et al., Numerical Recipes 3rd ed., section 6.4); converges for x < (a+1)/(a+b+2).
double beta_cf(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a - 1.0 + m2) * (a + m2));
    d = 1.0 + aa * d; if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c; if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d; h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + 1.0 + m2));
    d = 1.0 + aa * d; if (std::fabs(d) < tiny) d = tiny;
    c = 1.0 + aa / c; if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < 1e-15) break;
  }
  return h;
}

double incomplete_beta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double lbt = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(lbt) * beta_cf(a, b, x) / a;
  return 1.0 - std::exp(lbt) * beta_cf(b, a, 1.0 - x) / b;
}

FitStatistics statistics(const Eigen::VectorXd& r, const Eigen::VectorXd& data, int n_params) {
  FitStatistics s;
  s.n = static_cast<int>(r.size());
  s.n_params = n_params;
  s.sse = r.squaredNorm();
  s.rmse = s.n > 0 ? std::sqrt(s.sse / s.n) : 0.0;
  s.s = s.n > n_params ? std::sqrt(s.sse / (s.n - n_params)) : std::numeric_limits<double>::quiet_NaN();
  const double sst = data.size() > 0 ? (data.array() - data.mean()).square().sum() : 0.0;
  s.r2 = sst > 0 ? 1.0 - s.sse / sst : std::numeric_limits<double>::quiet_NaN();
  return s;
}

std::vector<ParamEstimate> estimates(const Eigen::VectorXd& p, const Eigen::MatrixXd& cov, int dof, double level) {
  const double t = dof > 0 ? student_t_quantile(0.5 * (1.0 + level), dof) : std::numeric_limits<double>::infinity();
  std::vector<ParamEstimate> out;
  for (int i = 0; i < p.size(); ++i) {
    ParamEstimate e;
    e.value = p[i];
    e.std_error = std::sqrt(std::fmax(0.0, cov(i, i)));
    e.ci_low = e.value - t * e.std_error;
    e.ci_high = e.value + t * e.std_error;
    out.push_back(e);
  }
  return out;
}

}  // namespace

double student_t_cdf(double t, double dof) {
  if (!(dof > 0)) throw std::invalid_argument("Student's t needs dof > 0");
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double x = dof / (dof + t * t);
  const double tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, x);  // P(T > |t|)
  return t > 0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("Student's t quantile needs 0 < p < 1");
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -student_t_quantile(1.0 - p, dof);
  // Bracket, then bisect on the monotone CDF (60 halvings: double precision).
  double lo = 0.0, hi = 1.0;
  while (student_t_cdf(hi, dof) < p && hi < 1e12) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (student_t_cdf(mid, dof) < p) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

LmResult levenberg_marquardt(const ResidualFn& f, const Eigen::VectorXd& p0, const Eigen::VectorXd& data,
                             const LmOptions& opt) {
  const int np = static_cast<int>(p0.size());
  LmResult res;
  Eigen::VectorXd p = p0, r, r_try;
  Eigen::MatrixXd J, J_try;
  f(p, r, J);
  double sse = r.squaredNorm();
  double lambda = 1e-3;
  for (int it = 0; it < opt.max_iterations; ++it) {
    res.iterations = it + 1;
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    Eigen::VectorXd D = JtJ.diagonal().cwiseMax(1e-300);
    bool improved = false;
    for (int tries = 0; tries < 40; ++tries) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() += lambda * D;
      const Eigen::VectorXd step = A.ldlt().solve(-g);
      if (!step.allFinite()) { lambda *= 10.0; continue; }
      const Eigen::VectorXd p_try = p + step;
      f(p_try, r_try, J_try);
      const double sse_try = r_try.allFinite() ? r_try.squaredNorm() : std::numeric_limits<double>::infinity();
      if (sse_try <= sse) {
        const double rel_drop = (sse - sse_try) / std::fmax(sse, 1e-300);
        const double rel_step = (step.cwiseAbs().array() / (p.cwiseAbs().array() + 1e-300)).maxCoeff();
        p = p_try; r = r_try; J = J_try; sse = sse_try;
        lambda = std::fmax(lambda / 10.0, 1e-12);
        improved = true;
        if (rel_drop < opt.rel_tolerance && rel_step < 1e-9) res.converged = true;
        break;
      }
      lambda *= 10.0;
    }
    if (!improved) { res.converged = true; break; }  // no descent left: at the minimum (to rounding)
    if (res.converged) break;
  }
  res.p = p;
  res.stats = statistics(r, data, np);
  // (J^T J)^-1 through its unit-diagonal scaling D (J^T J) D, so parameters of very different
  // magnitude do not look singular to the rank test.
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const Eigen::VectorXd dinv = JtJ.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = dinv.asDiagonal() * JtJ * dinv.asDiagonal();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(scaled);
  if (lu.isInvertible() && res.stats.n > np) {
    res.covariance = res.stats.s * res.stats.s * (dinv.asDiagonal() * lu.inverse() * dinv.asDiagonal());
  } else {
    res.covariance = Eigen::MatrixXd::Constant(np, np, std::numeric_limits<double>::infinity());
  }
  res.params = estimates(p, res.covariance, res.stats.n - np, opt.confidence);
  return res;
}

ResidualFn with_numeric_jacobian(std::function<Eigen::VectorXd(const Eigen::VectorXd&)> residual) {
  return [residual](const Eigen::VectorXd& p, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r = residual(p);
    J.resize(r.size(), p.size());
    for (int k = 0; k < p.size(); ++k) {
      const double h = 1e-6 * std::fmax(std::fabs(p[k]), 1e-12);
      Eigen::VectorXd pp = p, pm = p;
      pp[k] += h;
      pm[k] -= h;
      J.col(k) = (residual(pp) - residual(pm)) / (2.0 * h);
    }
  };
}

LinearFit linear_fit(const Eigen::VectorXd& x, const Eigen::VectorXd& y, double confidence) {
  const int n = static_cast<int>(x.size());
  if (n != y.size()) throw std::invalid_argument("linear_fit: x and y differ in size");
  if (n < 3) throw std::invalid_argument("linear_fit: needs at least 3 points");
  const double xm = x.mean(), ym = y.mean();
  const double sxx = (x.array() - xm).square().sum();
  if (!(sxx > 0)) throw std::invalid_argument("linear_fit: every x is the same");
  const double sxy = ((x.array() - xm) * (y.array() - ym)).sum();
  const double b = sxy / sxx, a = ym - b * xm;
  const Eigen::VectorXd r = (a + b * x.array()).matrix() - y;
  LinearFit lf;
  lf.stats = statistics(r, y, 2);
  const double s2 = lf.stats.s * lf.stats.s;
  Eigen::Matrix2d cov;
  cov << s2 * (1.0 / n + xm * xm / sxx), -s2 * xm / sxx, -s2 * xm / sxx, s2 / sxx;
  const auto e = estimates(Eigen::Vector2d(a, b), cov, n - 2, confidence);
  lf.intercept = e[0];
  lf.slope = e[1];
  return lf;
}

}  // namespace softgrasp

#pragma once
// Least squares with confidence intervals, shared by every `softgrasp fit` model.
//
// Nonlinear: Levenberg-Marquardt with Marquardt's diagonal scaling (so parameters of very
// different magnitude, E* ~ 1e6 Pa and an onset ~ 1e-3 m, need no manual scaling).
// Linear: ordinary least squares y = a + b x.
// Uncertainty (both): covariance s^2 (J^T J)^-1 with s^2 = SSE / (n - p), and two-sided
// intervals value +- t_{(1+level)/2, n-p} se (Student's t; Seber & Wild, Nonlinear
// Regression, 1989, section 5.1: the linearisation intervals).

#include <Eigen/Dense>
#include <functional>
#include <vector>

namespace softgrasp {

/// Student's t distribution: P(T <= t) for `dof` degrees of freedom (dof > 0, real).
double student_t_cdf(double t, double dof);
/// Its quantile: the t with P(T <= t) = p, 0 < p < 1.
double student_t_quantile(double p, double dof);

/// One fitted parameter with its standard error and confidence interval.
struct ParamEstimate {
  double value = 0;
  double std_error = 0;
  double ci_low = 0;
  double ci_high = 0;
  bool contains(double x) const { return ci_low <= x && x <= ci_high; }
};

/// Goodness of fit.
struct FitStatistics {
  int n = 0;          ///< data points used
  int n_params = 0;
  double sse = 0;     ///< sum of squared residuals
  double rmse = 0;    ///< sqrt(SSE / n)
  double s = 0;       ///< residual standard deviation sqrt(SSE / (n - p))
  double r2 = 0;      ///< 1 - SSE / SST
};

/// Residuals r(p) = model(p) - data (size n) and their Jacobian dr/dp (n x p).
using ResidualFn = std::function<void(const Eigen::VectorXd& p, Eigen::VectorXd& r, Eigen::MatrixXd& J)>;

struct LmOptions {
  int max_iterations = 200;
  double rel_tolerance = 1e-12;  ///< stop when the relative SSE decrease and step are below this
  double confidence = 0.95;
};

struct LmResult {
  Eigen::VectorXd p;
  Eigen::MatrixXd covariance;
  std::vector<ParamEstimate> params;
  FitStatistics stats;
  int iterations = 0;
  bool converged = false;
};

/// Minimises ||r(p)||^2 from p0. `data` (the observations) only serves R^2.
LmResult levenberg_marquardt(const ResidualFn& f, const Eigen::VectorXd& p0, const Eigen::VectorXd& data,
                             const LmOptions& opt = {});

/// Central-difference Jacobian of a residual function without one (relative step 1e-6).
ResidualFn with_numeric_jacobian(std::function<Eigen::VectorXd(const Eigen::VectorXd&)> residual);

/// y = intercept + slope x.
struct LinearFit {
  ParamEstimate intercept;
  ParamEstimate slope;
  FitStatistics stats;
};
LinearFit linear_fit(const Eigen::VectorXd& x, const Eigen::VectorXd& y, double confidence = 0.95);

}  // namespace softgrasp

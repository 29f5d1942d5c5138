#include "softgrasp/fit/power_law_fit.hpp"

#include <cmath>
#include <sstream>

#include "softgrasp/common/error.hpp"

namespace softgrasp {

PowerLawFit fit_power_law(const Eigen::VectorXd& a, const Eigen::VectorXd& N, const PowerLawFitOptions& opt) {
  const Eigen::Index n = a.size();
  if (N.size() != n) throw InputError("", "columns of different lengths");
  if (n < 4) throw InputError("", "only " + std::to_string(n) + " rows: the power-law fit needs at least 4");
  Eigen::VectorXd la(n), lN(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(a[i] > 0))
      throw InputError("data row " + std::to_string(i + 1) + ", column 'contact_radius_m'", "must be > 0 m");
    if (!(N[i] > 0))
      throw InputError("data row " + std::to_string(i + 1) + ", column 'normal_force_N'", "must be > 0 N");
    la[i] = std::log(a[i]);
    lN[i] = std::log(N[i]);
  }
  if (!(lN.maxCoeff() > lN.minCoeff()))
    throw InputError("column 'normal_force_N'", "every force is the same: vary the load to fit an exponent");
  PowerLawFit out;
  const LinearFit lf = linear_fit(lN, la, opt.confidence);
  out.gamma = lf.slope;
  out.log_c = lf.intercept;
  out.c = ParamEstimate{std::exp(lf.intercept.value), std::exp(lf.intercept.value) * lf.intercept.std_error,
                        std::exp(lf.intercept.ci_low), std::exp(lf.intercept.ci_high)};
  out.stats = lf.stats;
  out.model_radius_m = (out.log_c.value + out.gamma.value * lN.array()).exp().matrix();
  const double third = 1.0 / 3.0;
  if (out.gamma.ci_low > third || out.gamma.ci_high < 0.0) {
    std::ostringstream m;
    m << "gamma = " << out.gamma.value << " [" << out.gamma.ci_low << ", " << out.gamma.ci_high
      << "] lies outside the soft-finger range [0, 1/3]";
    out.warnings.push_back(m.str());
  }
  if (opt.fingertip_radius_m) {
    if (!out.gamma.contains(third)) {
      std::ostringstream m;
      m << "gamma's interval excludes the Hertz 1/3: the Hertz modulus below (gamma fixed at 1/3) is an approximation";
      out.warnings.push_back(m.str());
    }
    const Eigen::VectorXd r = la - lN / 3.0;
    const double lc3 = r.mean();
    const double s = std::sqrt((r.array() - lc3).square().sum() / static_cast<double>(n - 1));
    const double se = s / std::sqrt(static_cast<double>(n));
    const double t = student_t_quantile(0.5 * (1.0 + opt.confidence), static_cast<double>(n - 1));
    const double R = *opt.fingertip_radius_m;
    auto E_star_of = [&](double lc) { return 3.0 * R / (4.0 * std::exp(3.0 * lc)); };
    ParamEstimate Es;
    Es.value = E_star_of(lc3);
    Es.ci_low = E_star_of(lc3 + t * se);   // E* decreases as c grows
    Es.ci_high = E_star_of(lc3 - t * se);
    Es.std_error = 3.0 * se * Es.value;     // d ln E* = -3 d ln c
    out.E_star_Pa = Es;
    const double k = 1.0 - opt.nu * opt.nu;
    out.E_Pa = ParamEstimate{Es.value * k, Es.std_error * k, Es.ci_low * k, Es.ci_high * k};
  }
  return out;
}

}  // namespace softgrasp

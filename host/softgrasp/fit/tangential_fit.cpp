#include "softgrasp/fit/tangential_fit.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "softgrasp/common/error.hpp"
#include "softgrasp/contact/tangential.hpp"

namespace softgrasp {
namespace {

constexpr const char* kQCol = "column 'tangential_force_N'";
constexpr const char* kPCol = "column 'normal_force_N'";

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(m), v.end());
  return v[m];
}

}  // namespace

TangentialFit fit_tangential(const Eigen::VectorXd& P, const Eigen::VectorXd& dt, const Eigen::VectorXd& Q,
                             const Eigen::VectorXd& dn, const IndentationGeometry& geometry,
                             const TangentialFitOptions& opt) {
  const Eigen::Index n = Q.size();
  if (P.size() != n || dt.size() != n || (dn.size() != 0 && dn.size() != n))
    throw InputError("", "columns of different lengths");
  if (n < 10) throw InputError("", "only " + std::to_string(n) + " rows: the tangential fit needs at least 10");
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(P[i] > 0))
      throw InputError(kPCol, "data row " + std::to_string(i + 1) + ": the normal preload must be > 0 N throughout "
                              "(negate a sensor axis with --columns normal_force_N=-HEADER)");
  if (!(Q.maxCoeff() > 0))
    throw InputError(kQCol, "no positive tangential force (negate with --columns tangential_force_N=-HEADER)");
  const HertzGap gap = indentation_gap(geometry);
  TangentialFit out;

  // Slip onset: smoothed force, noise from first differences.
  const int w = std::max(3, static_cast<int>(n / 50)) | 1;
  Eigen::VectorXd Qs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index a = std::max<Eigen::Index>(0, i - w / 2), b = std::min<Eigen::Index>(n - 1, i + w / 2);
    Qs[i] = Q.segment(a, b - a + 1).mean();
  }
  std::vector<double> diffs;
  for (Eigen::Index i = 1; i < n; ++i) diffs.push_back(std::fabs(Q[i] - Q[i - 1]));
  out.noise_N = median(diffs) / 0.6745 / std::sqrt(2.0);
  Eigen::Index ipk = 0;
  Qs.maxCoeff(&ipk);
  const double thresh = Qs[ipk] - 2.0 * out.noise_N / std::sqrt(static_cast<double>(w));
  Eigen::Index islip = ipk;
  for (Eigen::Index i = 0; i <= ipk; ++i)
    if (Qs[i] >= thresh) { islip = i; break; }
  out.peak_row = static_cast<size_t>(ipk);
  out.slip_row = static_cast<size_t>(islip);
  out.mu_slip = Qs[islip] / P[islip];
  out.mu_slip_std = out.noise_N / std::sqrt(static_cast<double>(w)) / P[islip];
  if (ipk == n - 1 || ipk + w >= n)
    out.warnings.push_back("the tangential force still rises at the last rows: slip was not reached, mu is a lower bound");
  if (ipk + w + 5 <= n - 1) {
    double s = 0;
    int k = 0;
    for (Eigen::Index i = ipk + w; i < n; ++i) { s += Q[i] / P[i]; ++k; }
    out.mu_kinetic = s / k;
  }

  // Contact radius per row.
  std::vector<double> a_e(static_cast<size_t>(n));
  out.contact_radius_known = dn.size() == n || opt.E_star_Pa.has_value();
  std::optional<HertzModel> hm;
  if (opt.E_star_Pa) hm = make_hertz(gap, *opt.E_star_Pa);
  double Pmean = 0;
  for (Eigen::Index i = 0; i <= ipk; ++i) Pmean += P[i];
  Pmean /= static_cast<double>(ipk + 1);
  out.preload_N = Pmean;
  for (Eigen::Index i = 0; i < n; ++i) {
    double a = 0, b = 0;
    if (dn.size() == n) {
      if (!(dn[i] > 0))
        throw InputError("column 'normal_displacement_m'", "data row " + std::to_string(i + 1) +
                                                               ": the normal penetration must be > 0 m during the tangential test");
      contact_semi_axes_m(gap, dn[i], a, b);
    } else if (hm) {
      const HertzState s = hertz_at_force(*hm, P[i]);
      a = s.a_m;
      b = s.b_m;
    } else {
      a = b = std::cbrt(P[i] / Pmean);  // unit radius at the mean preload: the parameter is k_t / 8
    }
    a_e[static_cast<size_t>(i)] = std::sqrt(a * b);
  }
  double a_mean = 0;
  for (Eigen::Index i = 0; i <= ipk; ++i) a_mean += a_e[static_cast<size_t>(i)];
  a_mean /= static_cast<double>(ipk + 1);
  out.contact_radius_m = out.contact_radius_known ? a_mean : 0.0;

  // Partial-slip fit on the rows up to the peak.
  const double x0 = dt[0];
  const int m = static_cast<int>(ipk + 1);
  if (m < 6) throw InputError(kQCol, "the tangential force peaks at data row " + std::to_string(ipk + 1) +
                                         ": too few rows before slip to fit the stiffness");
  out.used.assign(static_cast<size_t>(n), 0);
  for (int i = 0; i < m; ++i) out.used[static_cast<size_t>(i)] = 1;
  auto model_at = [&](double Gs, double mu, Eigen::Index i) {
    HertzState s;
    s.P_N = P[i];
    s.a_m = s.b_m = a_e[static_cast<size_t>(i)];
    return partial_slip_force_N(Gs, mu, s, std::fmax(0.0, dt[i] - x0));
  };
  // Start: mu from the peak, k_t from the rows below 30 % of it.
  const double mu0 = Qs[ipk] / P[ipk];
  double k0 = 0;
  {
    std::vector<double> xs, ys;
    for (int i = 0; i < m; ++i)
      if (Q[i] <= 0.3 * Qs[ipk] && dt[i] - x0 > 0) { xs.push_back(dt[i] - x0); ys.push_back(Q[i]); }
    double sxy = 0, sxx = 0;
    for (size_t j = 0; j < xs.size(); ++j) { sxy += xs[j] * ys[j]; sxx += xs[j] * xs[j]; }
    k0 = sxx > 0 && sxy > 0 ? sxy / sxx : Qs[ipk] / std::fmax(dt[ipk] - x0, 1e-12) * 1.5;
  }
  Eigen::VectorXd data = Q.head(m);
  const ResidualFn f = with_numeric_jacobian([&](const Eigen::VectorXd& p) {
    Eigen::VectorXd r(m);
    for (int i = 0; i < m; ++i) r[i] = model_at(std::fabs(p[0]), std::fabs(p[1]), i) - Q[i];
    return r;
  });
  LmOptions lo;
  lo.confidence = opt.confidence;
  const LmResult lm = levenberg_marquardt(f, Eigen::Vector2d(k0 / (8.0 * a_mean), mu0), data, lo);
  out.stats = lm.stats;
  ParamEstimate Gs = lm.params[0];
  out.mu = lm.params[1];
  out.kt_N_per_m = ParamEstimate{8 * Gs.value * a_mean, 8 * Gs.std_error * a_mean, 8 * Gs.ci_low * a_mean, 8 * Gs.ci_high * a_mean};
  out.model_force_N.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) out.model_force_N[i] = model_at(Gs.value, out.mu.value, i);
  if (out.contact_radius_known) {
    out.G_star_Pa = Gs;
    auto to_G = [&](double g) { return g > 0 ? object_G_from_G_star_Pa(g, opt.nu, geometry.indenter) : 0.0; };
    out.G_Pa.value = to_G(Gs.value);
    out.G_Pa.ci_low = to_G(Gs.ci_low);
    out.G_Pa.ci_high = to_G(Gs.ci_high);
    out.G_Pa.std_error = 0.5 * (out.G_Pa.ci_high - out.G_Pa.ci_low) / std::fmax(1e-300, (Gs.ci_high - Gs.ci_low) / (2 * Gs.std_error));
    if (opt.E_star_Pa) {
      const double E = object_E_from_E_star_Pa(*opt.E_star_Pa, opt.nu, geometry.indenter);
      const double Gs_pred = effective_shear_modulus_Pa(make_elastic(E, opt.nu), geometry.indenter);
      out.G_star_ratio = ParamEstimate{Gs.value / Gs_pred, Gs.std_error / Gs_pred, Gs.ci_low / Gs_pred, Gs.ci_high / Gs_pred};
      if (!out.G_star_ratio->contains(1.0)) {
        std::ostringstream msg;
        msg << "tangential stiffness inconsistent with the normal fit for nu = " << opt.nu << ": G* = " << Gs.value
            << " Pa is " << out.G_star_ratio->value << " times the " << Gs_pred << " Pa that E* = " << *opt.E_star_Pa
            << " Pa predicts";
        out.warnings.push_back(msg.str());
      }
      if (geometry.indenter.rigid()) {
        auto nu_of = [&](double g) { const double r = *opt.E_star_Pa / g; return (r - 4.0) / (r - 2.0); };
        ParamEstimate nu;
        nu.value = nu_of(Gs.value);
        nu.ci_low = Gs.ci_high > 0 ? nu_of(Gs.ci_high) : -1.0;   // nu decreases as G* grows
        nu.ci_high = Gs.ci_low > 0 ? nu_of(Gs.ci_low) : 1.0;
        nu.std_error = 0.5 * (nu.ci_high - nu.ci_low) / std::fmax(1e-300, (Gs.ci_high - Gs.ci_low) / (2 * Gs.std_error));
        out.implied_nu = nu;
      }
    }
  }
  if (std::fabs(out.mu.value - out.mu_slip) > 0.05 * out.mu.value + 3 * (out.mu.std_error + out.mu_slip_std)) {
    std::ostringstream msg;
    msg << "friction at slip onset (" << out.mu_slip << ") and from the partial-slip fit (" << out.mu.value
        << ") differ: the curve is not Cattaneo-Mindlin (a static peak, creep or a changing preload)";
    out.warnings.push_back(msg.str());
  }
  const double Pdev = (P.head(m).array() - Pmean).abs().maxCoeff() / Pmean;
  if (Pdev > 0.1) {
    std::ostringstream msg;
    msg << "the normal force varies by " << 100 * Pdev << " % before slip: the partial-slip law assumes a constant preload";
    out.warnings.push_back(msg.str());
  }
  return out;
}

}  // namespace softgrasp

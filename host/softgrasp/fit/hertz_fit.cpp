#include "softgrasp/fit/hertz_fit.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "softgrasp/common/error.hpp"

namespace softgrasp {
namespace {

constexpr const char* kDispCol = "column 'displacement_m'";
constexpr const char* kForceCol = "column 'force_N'";

std::vector<int> indices_of(const std::vector<char>& used) {
  std::vector<int> idx;
  for (size_t i = 0; i < used.size(); ++i)
    if (used[i]) idx.push_back(static_cast<int>(i));
  return idx;
}

// Closed-form best E* at a given onset and its SSE (the profile of step 1).
double profile_sse(const Eigen::VectorXd& d, const Eigen::VectorXd& F, const std::vector<int>& idx, double kappa,
                   double d0, double* E_out) {
  double sfg = 0, sgg = 0, sff = 0;
  for (int i : idx) {
    const double x = d[i] - d0;
    const double g = x > 0 ? kappa * x * std::sqrt(x) : 0.0;
    sfg += F[i] * g;
    sgg += g * g;
    sff += F[i] * F[i];
  }
  const double E = sgg > 0 ? sfg / sgg : 0.0;
  if (E_out) *E_out = E;
  return sgg > 0 ? sff - sfg * sfg / sgg : sff;
}

struct HertzFitCore {
  LmResult lm;
  double E_star = 0, d0 = 0;
};

HertzFitCore fit_hertz_rows(const Eigen::VectorXd& d, const Eigen::VectorXd& F, const std::vector<char>& used,
                            double kappa, double confidence) {
  const std::vector<int> idx = indices_of(used);
  double dmin = d[idx[0]], dmax = d[idx[0]], Fmax = F[idx[0]];
  for (int i : idx) { dmin = std::min(dmin, d[i]); dmax = std::max(dmax, d[i]); Fmax = std::max(Fmax, F[i]); }
  // Onset bracket: from one data range before the first row (a curve recorded in contact
  // already) to the first displacement where the force reaches half its peak.
  double hi = dmax;
  for (int i : idx) if (F[i] >= 0.5 * Fmax) { hi = std::min(hi, d[i]); }
  const double lo = dmin - (dmax - dmin);
  const int n_grid = 400;
  double best = std::numeric_limits<double>::infinity(), best_d0 = lo;
  int best_k = 0;
  for (int k = 0; k <= n_grid; ++k) {
    const double d0 = lo + (hi - lo) * k / n_grid;
    const double s = profile_sse(d, F, idx, kappa, d0, nullptr);
    if (s < best) { best = s; best_d0 = d0; best_k = k; }
  }
  // Golden section on the grid cell pair around the minimum.
  double a = lo + (hi - lo) * std::max(0, best_k - 1) / n_grid, b = lo + (hi - lo) * std::min(n_grid, best_k + 1) / n_grid;
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - phi * (b - a), e = a + phi * (b - a);
  double fc = profile_sse(d, F, idx, kappa, c, nullptr), fe = profile_sse(d, F, idx, kappa, e, nullptr);
  for (int it = 0; it < 80 && b - a > 1e-15 * std::fmax(1.0, std::fabs(b)); ++it) {
    if (fc < fe) { b = e; e = c; fe = fc; c = b - phi * (b - a); fc = profile_sse(d, F, idx, kappa, c, nullptr); }
    else { a = c; c = e; fc = fe; e = a + phi * (b - a); fe = profile_sse(d, F, idx, kappa, e, nullptr); }
  }
  double d0 = 0.5 * (a + b);
  if (profile_sse(d, F, idx, kappa, d0, nullptr) > best) d0 = best_d0;
  double E0 = 0;
  profile_sse(d, F, idx, kappa, d0, &E0);

  // Joint Levenberg-Marquardt on (E*, d0).
  Eigen::VectorXd data(static_cast<Eigen::Index>(idx.size()));
  for (size_t j = 0; j < idx.size(); ++j) data[static_cast<Eigen::Index>(j)] = F[idx[j]];
  const ResidualFn f = [&](const Eigen::VectorXd& p, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r.resize(static_cast<Eigen::Index>(idx.size()));
    J.setZero(static_cast<Eigen::Index>(idx.size()), 2);
    for (size_t j = 0; j < idx.size(); ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const double x = d[idx[j]] - p[1];
      const double sx = x > 0 ? std::sqrt(x) : 0.0;
      r[jj] = p[0] * kappa * x * sx * (x > 0) - F[idx[j]];
      J(jj, 0) = x > 0 ? kappa * x * sx : 0.0;
      J(jj, 1) = x > 0 ? -1.5 * p[0] * kappa * sx : 0.0;
    }
  };
  LmOptions lo_opt;
  lo_opt.confidence = confidence;
  HertzFitCore out;
  out.lm = levenberg_marquardt(f, Eigen::Vector2d(E0, d0), data, lo_opt);
  out.E_star = out.lm.p[0];
  out.d0 = out.lm.p[1];
  return out;
}

}  // namespace

std::optional<YieldKnee> find_yield_knee(const Eigen::VectorXd& d, const Eigen::VectorXd& F,
                                         const std::vector<char>& used, double onset_m, double knee_exponent,
                                         double confidence) {
  std::vector<int> contact;
  double Fmax = 0;
  for (size_t i = 0; i < used.size(); ++i)
    if (used[i] && d[static_cast<Eigen::Index>(i)] > onset_m) {
      contact.push_back(static_cast<int>(i));
      Fmax = std::max(Fmax, F[static_cast<Eigen::Index>(i)]);
    }
  const int nc = static_cast<int>(contact.size());
  const int w = std::max(7, nc / 10);
  for (int s = 0; s + w <= nc; ++s) {
    bool ok = true;
    Eigen::VectorXd lx(w), lf(w);
    for (int k = 0; k < w; ++k) {
      const int i = contact[static_cast<size_t>(s + k)];
      if (!(F[i] >= 0.2 * Fmax)) { ok = false; break; }
      lx[k] = std::log(d[i] - onset_m);
      lf[k] = std::log(F[i]);
    }
    if (!ok) continue;
    if (lx.maxCoeff() - lx.minCoeff() <= 0) continue;
    const LinearFit lin = linear_fit(lx, lf, confidence);
    if (lin.slope.ci_high < knee_exponent) {
      const int i = contact[static_cast<size_t>(s)];
      return YieldKnee{static_cast<size_t>(i), d[i], F[i], lin.slope.value};
    }
  }
  return std::nullopt;
}

NormalFit fit_normal(const Eigen::VectorXd& d, const Eigen::VectorXd& F, const IndentationGeometry& geometry,
                     const NormalFitOptions& opt) {
  const Eigen::Index n = d.size();
  if (F.size() != n) throw InputError(kForceCol, "not as many values as displacement_m");
  if (n < 8) throw InputError("", "only " + std::to_string(n) + " rows: a Hertz fit needs at least 8 (better 50+)");
  if (!(F.maxCoeff() > 0))
    throw InputError(kForceCol, "no positive force: compression must be positive (negate a sensor axis with "
                                "--columns force_N=-HEADER)");
  NormalFit out;
  out.kappa = hertz_geometry_factor(indentation_gap(geometry));

  // Loading branch: rows up to the largest displacement.
  Eigen::Index imax = 0;
  d.maxCoeff(&imax);
  out.rows_unloading = static_cast<size_t>(n - 1 - imax);
  if (out.rows_unloading > 0)
    out.warnings.push_back(std::to_string(out.rows_unloading) + " rows after the largest displacement (unloading) are not fitted");
  if (imax < 7)
    throw InputError(kDispCol, "the largest displacement is at data row " + std::to_string(imax + 1) +
                                   ": the loading branch must increase the displacement (negate it with "
                                   "--columns displacement_m=-HEADER)");
  std::vector<char> base(static_cast<size_t>(n), 0);
  for (Eigen::Index i = 0; i <= imax; ++i) base[static_cast<size_t>(i)] = d[i] <= opt.max_displacement_m;
  if (std::count(base.begin(), base.end(), 1) < 8)
    throw InputError(kDispCol, "fewer than 8 loading rows at or below --max-displacement-m");

  std::vector<char> used = base;
  HertzFitCore core = fit_hertz_rows(d, F, used, out.kappa, opt.confidence);
  for (int pass = 0; pass < 3; ++pass) {
    const std::optional<YieldKnee> knee = find_yield_knee(d, F, base, core.d0, opt.knee_exponent, opt.confidence);
    if (!knee) { out.knee.reset(); break; }
    const bool same = out.knee && out.knee->row == knee->row;
    out.knee = knee;
    if (!opt.trim_at_knee || same) break;
    used = base;
    for (size_t i = knee->row; i < used.size(); ++i) used[i] = 0;
    if (std::count(used.begin(), used.end(), 1) < 8)
      throw InputError(kForceCol, "the curve leaves the Hertz regime at data row " + std::to_string(knee->row + 1) + ", leaving fewer than 8 rows to fit");
    core = fit_hertz_rows(d, F, used, out.kappa, opt.confidence);
  }
  out.used = used;
  out.rows_used = static_cast<size_t>(std::count(used.begin(), used.end(), 1));
  size_t in_contact = 0;
  for (size_t i = 0; i < used.size(); ++i) in_contact += used[i] && d[static_cast<Eigen::Index>(i)] > core.d0;
  if (in_contact < 5)
    throw InputError(kForceCol, "only " + std::to_string(in_contact) + " rows in contact after the onset found at d0 = " +
                                    std::to_string(core.d0) + " m: record more of the loading curve");
  if (!(core.E_star > 0)) throw InputError(kForceCol, "the fitted E* is not positive: is the force in N and the displacement in m?");

  out.stats = core.lm.stats;
  out.E_star_Pa = core.lm.params[0];
  out.onset_m = core.lm.params[1];
  // E and G are monotone in E*: map the interval's ends (exact for a monotone transform).
  auto to_E = [&](double Es) { return object_E_from_E_star_Pa(Es, opt.nu, geometry.indenter); };
  out.E_Pa.value = to_E(out.E_star_Pa.value);
  out.E_Pa.ci_low = out.E_star_Pa.ci_low > 0 ? to_E(out.E_star_Pa.ci_low) : 0.0;
  out.E_Pa.ci_high = to_E(out.E_star_Pa.ci_high);
  out.E_Pa.std_error = out.E_star_Pa.std_error * out.E_Pa.value / out.E_star_Pa.value *
                       (out.E_Pa.value / ((1 - opt.nu * opt.nu) * out.E_star_Pa.value));
  const double g = 1.0 / (2.0 * (1.0 + opt.nu));
  out.G_Pa = ParamEstimate{out.E_Pa.value * g, out.E_Pa.std_error * g, out.E_Pa.ci_low * g, out.E_Pa.ci_high * g};

  out.model_force_N.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = d[i] - core.d0;
    out.model_force_N[i] = x > 0 ? core.E_star * out.kappa * x * std::sqrt(x) : 0.0;
  }

  // Free exponent: F = K (d - d0)^n.
  {
    const std::vector<int> idx = indices_of(used);
    Eigen::VectorXd data(static_cast<Eigen::Index>(idx.size()));
    for (size_t j = 0; j < idx.size(); ++j) data[static_cast<Eigen::Index>(j)] = F[idx[j]];
    // Scale x by the contact range so K stays of the order of the forces.
    const double xs = std::fmax(d[imax] - core.d0, 1e-12);
    const ResidualFn f = [&](const Eigen::VectorXd& p, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
      r.resize(static_cast<Eigen::Index>(idx.size()));
      J.setZero(static_cast<Eigen::Index>(idx.size()), 3);
      for (size_t j = 0; j < idx.size(); ++j) {
        const auto jj = static_cast<Eigen::Index>(j);
        const double x = (d[idx[j]] - p[2]) / xs;
        if (x > 0) {
          const double xn = std::pow(x, p[1]);
          r[jj] = p[0] * xn - F[idx[j]];
          J(jj, 0) = xn;
          J(jj, 1) = p[0] * xn * std::log(x);
          J(jj, 2) = -p[0] * p[1] * xn / x / xs;
        } else {
          r[jj] = -F[idx[j]];
        }
      }
    };
    LmOptions o;
    o.confidence = opt.confidence;
    const LmResult lm = levenberg_marquardt(
        f, Eigen::Vector3d(core.E_star * out.kappa * xs * std::sqrt(xs), 1.5, core.d0), data, o);
    out.exponent = lm.params[1];
    if (!out.exponent.contains(1.5)) {
      std::ostringstream m;
      m << "not Hertzian: the free-exponent fit gives n = " << out.exponent.value << " ["
        << out.exponent.ci_low << ", " << out.exponent.ci_high << "], which excludes 3/2 "
        << "(check the indenter geometry, or fit a smaller range with --max-displacement-m)";
      out.warnings.push_back(m.str());
    }
  }
  if (out.knee) {
    std::ostringstream m;
    m << "yield knee: the local exponent falls to " << out.knee->local_exponent << " from d = " << out.knee->displacement_m
      << " m (F = " << out.knee->force_N << " N); "
      << (opt.trim_at_knee ? "rows from there on are not fitted" : "rows beyond it are fitted anyway (--no-trim)");
    out.warnings.push_back(m.str());
  }
  // Force before contact.
  {
    double s = 0;
    int k = 0;
    for (size_t i = 0; i < used.size(); ++i)
      if (used[i] && d[static_cast<Eigen::Index>(i)] <= core.d0) { s += F[static_cast<Eigen::Index>(i)]; ++k; }
    out.force_offset_N = k > 0 ? s / k : 0.0;
    if (k >= 3 && std::fabs(out.force_offset_N) > 3.0 * out.stats.s / std::sqrt(k)) {
      std::ostringstream m;
      m << "force offset before contact: mean " << out.force_offset_N << " N over " << k
        << " rows (tare the sensor; the fit assumes zero force before contact)";
      out.warnings.push_back(m.str());
    }
  }
  if (!(out.E_star_Pa.ci_low > 0))
    out.warnings.push_back("E*'s confidence interval reaches zero: the data hardly constrain the modulus");
  return out;
}

}  // namespace softgrasp

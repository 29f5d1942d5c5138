#include "softgrasp/fit/path_check.hpp"

#include <algorithm>
#include <cmath>

#include "softgrasp/common/error.hpp"
#include "softgrasp/contact/hertz.hpp"
#include "softgrasp/contact/tangential.hpp"

namespace softgrasp {
namespace {

int sign_with_deadband(double x, double band) { return x > band ? 1 : (x < -band ? -1 : 0); }

std::string direction_label(int sn, int st) {
  auto s = [](int v) { return v > 0 ? "+" : "-"; };
  if (sn == 0 && st == 0) return "hold";
  if (st == 0) return std::string("normal") + s(sn);
  if (sn == 0) return std::string("tangential") + s(st);
  return std::string("oblique") + s(sn) + s(st);
}

}  // namespace

void predict_path(const PathModel& m, const HertzGap& gap, const Eigen::VectorXd& dn, const Eigen::VectorXd& dt,
                  Eigen::VectorXd& Pn, Eigen::VectorXd& Q, std::vector<char>& sliding) {
  const Eigen::Index n = dn.size();
  const HertzModel hm = make_hertz(gap, m.E_star_Pa);
  Pn.resize(n);
  Q.resize(n);
  sliding.assign(static_cast<size_t>(n), 0);
  double q = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const HertzState s = hertz_at_penetration(hm, dn[i]);
    Pn[i] = s.P_N;
    if (i > 0 && s.P_N > 0) q += mindlin_stiffness_N_per_m(m.G_star_Pa, s) * (dt[i] - dt[i - 1]);
    const double cap = m.mu * s.P_N;
    if (std::fabs(q) >= cap) {
      q = std::copysign(cap, q);
      sliding[static_cast<size_t>(i)] = 1;
    }
    Q[i] = q;
  }
}

PathCheck check_path(const PathModel& m, const IndentationGeometry& geometry, const Eigen::VectorXd& dn,
                     const Eigen::VectorXd& dt, const Eigen::VectorXd& Pn, const Eigen::VectorXd& Q,
                     const Eigen::VectorXd& labels, double tolerance) {
  const Eigen::Index n = dn.size();
  if (dt.size() != n || Pn.size() != n || Q.size() != n || (labels.size() != 0 && labels.size() != n))
    throw InputError("", "columns of different lengths");
  if (n < 3) throw InputError("", "a load path needs at least 3 rows");
  PathCheck out;
  out.tolerance = tolerance;
  predict_path(m, indentation_gap(geometry), dn, dt, out.model_normal_N, out.model_tangential_N, out.sliding);

  // Segment boundaries.
  std::vector<std::pair<size_t, std::string>> starts;  // first row, label
  if (labels.size() == n) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (labels[i] != std::round(labels[i]))
        throw InputError("data row " + std::to_string(i + 1) + ", column 'segment'", "segment labels must be integers");
      if (i == 0 || labels[i] != labels[i - 1])
        starts.push_back({static_cast<size_t>(i), "segment " + std::to_string(static_cast<long long>(labels[i]))});
    }
  } else {
    double mn = 0, mt = 0;
    for (Eigen::Index i = 1; i < n; ++i) {
      mn = std::max(mn, std::fabs(dn[i] - dn[i - 1]));
      mt = std::max(mt, std::fabs(dt[i] - dt[i - 1]));
    }
    std::string prev;
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Index k = std::max<Eigen::Index>(i, 1);  // row 0 takes the direction of the first step
      const std::string lab = direction_label(sign_with_deadband(dn[k] - dn[k - 1], 0.02 * mn),
                                              sign_with_deadband(dt[k] - dt[k - 1], 0.02 * mt));
      if (i == 0 || lab != prev) starts.push_back({static_cast<size_t>(i), lab});
      prev = lab;
    }
    // Merge runs shorter than 3 rows into the previous segment.
    std::vector<std::pair<size_t, std::string>> merged;
    for (size_t s = 0; s < starts.size(); ++s) {
      const size_t end = s + 1 < starts.size() ? starts[s + 1].first : static_cast<size_t>(n);
      if (end - starts[s].first < 3 && !merged.empty()) continue;
      if (!merged.empty() && merged.back().second == starts[s].second) continue;
      merged.push_back(starts[s]);
    }
    starts = merged;
  }
  const double scale_n = std::fmax(Pn.cwiseAbs().maxCoeff(), 1e-12);
  const double scale_t = std::fmax(Q.cwiseAbs().maxCoeff(), 0.05 * scale_n);
  const Eigen::VectorXd rn = out.model_normal_N - Pn, rt = out.model_tangential_N - Q;
  for (size_t s = 0; s < starts.size(); ++s) {
    PathSegment seg;
    seg.label = starts[s].second;
    seg.first_row = starts[s].first;
    seg.last_row = (s + 1 < starts.size() ? starts[s + 1].first : static_cast<size_t>(n)) - 1;
    const auto a = static_cast<Eigen::Index>(seg.first_row);
    const Eigen::Index len = static_cast<Eigen::Index>(seg.last_row - seg.first_row + 1);
    seg.rms_normal_N = std::sqrt(rn.segment(a, len).squaredNorm() / static_cast<double>(len));
    seg.mean_normal_N = rn.segment(a, len).mean();
    seg.max_normal_N = rn.segment(a, len).cwiseAbs().maxCoeff();
    seg.rms_tangential_N = std::sqrt(rt.segment(a, len).squaredNorm() / static_cast<double>(len));
    seg.mean_tangential_N = rt.segment(a, len).mean();
    seg.max_tangential_N = rt.segment(a, len).cwiseAbs().maxCoeff();
    seg.rel_rms_normal = seg.rms_normal_N / scale_n;
    seg.rel_rms_tangential = seg.rms_tangential_N / scale_t;
    out.worst_rel_rms = std::max({out.worst_rel_rms, seg.rel_rms_normal, seg.rel_rms_tangential});
    out.segments.push_back(seg);
  }
  out.rel_rms_normal = std::sqrt(rn.squaredNorm() / static_cast<double>(n)) / scale_n;
  out.rel_rms_tangential = std::sqrt(rt.squaredNorm() / static_cast<double>(n)) / scale_t;
  out.pass = out.worst_rel_rms <= tolerance;
  return out;
}

}  // namespace softgrasp

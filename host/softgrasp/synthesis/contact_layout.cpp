#include "softgrasp/synthesis/contact_layout.hpp"

#include <cmath>

namespace softgrasp {
namespace {

constexpr double kChartBound = 0.9;    // |a|, |b| <= 0.9: within ~52 degrees of the centre
constexpr double kChartActive = 0.85;  // a coordinate beyond this at the end: re-centre
constexpr double kFdStep = 1e-6;       // central difference step of the scalars in chart units

}  // namespace

ContactLayout::ContactLayout(const SynthesisProblem& pr, const std::vector<SurfacePoint>& start, int first_col,
                             Scalars scalars, bool differentiate)
    : pr_(pr), surf_(object_surface(pr.object)), scalars_(std::move(scalars)), differentiate_(differentiate), start_(start),
      first_col_(first_col) {
  const size_t k = static_cast<size_t>(pr.k);
  std::vector<bool> fixed(k, false);
  for (const auto& f : pr.fixed) fixed[static_cast<size_t>(f.index)] = true;
  charts_.resize(k);
  col_.assign(k, -1);
  contacts_.resize(k);
  int c = first_col;
  for (size_t i = 0; i < k; ++i) {
    charts_[i] = surf_->chart_at(start[i].p_B_m);
    if (!fixed[i]) { col_[i] = c; c += 2; }
  }
  n_cols_ = c - first_col;
}

void ContactLayout::update(const double* x) {
  // Ipopt evaluates the constraints, the Jacobian and the Hessian at the same iterate: the
  // geometry (and the scalars, Hertz contact ellipses with elliptic integrals) once per iterate.
  bool same = cached_;
  for (int i = 0; i < k() && same; ++i) {
    const int c = col(i);
    if (c >= 0) same = x[c] == last_[static_cast<size_t>(c - first_col_)] && x[c + 1] == last_[static_cast<size_t>(c + 1 - first_col_)];
  }
  if (same) return;
  last_.assign(static_cast<size_t>(n_cols_), 0.0);
  for (int i = 0; i < k(); ++i) {
    update_contact(i, x);
    const int c = col(i);
    if (c >= 0) { last_[static_cast<size_t>(c - first_col_)] = x[c]; last_[static_cast<size_t>(c + 1 - first_col_)] = x[c + 1]; }
  }
  cached_ = true;
}

void ContactLayout::update_contact(int i, const double* x, bool differentiate) {
  LayoutContact& s = contacts_[static_cast<size_t>(i)];
  const int c = col(i);
  if (c < 0) {
    s.sp = start_[static_cast<size_t>(i)];
    s.dp.setZero();
    s.dnu.setZero();
  } else {
    const SurfaceChart& ch = charts_[static_cast<size_t>(i)];
    const ChartPoint cp = surf_->chart_point(ch, x[c], x[c + 1]);
    s.sp = cp.sp;
    s.dp = cp.dp_dab;
    s.dnu = -cp.dn_dab;
  }
  s.p = s.sp.p_B_m;
  s.nu = -s.sp.n_B;
  s.s = scalars_ ? scalars_(s.sp) : Eigen::VectorXd();
  s.ds.setZero(s.s.size(), 2);
  if (c >= 0 && differentiate_ && differentiate) {
    const SurfaceChart& ch = charts_[static_cast<size_t>(i)];
    for (int d = 0; d < 2; ++d) {
      const double h = kFdStep;
      const Eigen::VectorXd up = scalars_(surf_->chart_point(ch, x[c] + (d == 0 ? h : 0), x[c + 1] + (d == 1 ? h : 0)).sp);
      const Eigen::VectorXd dn = scalars_(surf_->chart_point(ch, x[c] - (d == 0 ? h : 0), x[c + 1] - (d == 1 ? h : 0)).sp);
      s.ds.col(d) = (up - dn) / (2 * h);
    }
  }
}

void ContactLayout::restore_contact(int i, const LayoutContact& saved) { contacts_[static_cast<size_t>(i)] = saved; }

Eigen::Matrix2d ContactLayout::scalar_hessian(int i, int q, const double* x) const {
  Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
  const int c = col(i);
  if (c < 0 || !scalars_) return h;
  // Second differences need a larger step than the first ones (rounding ~ eps / h^2).
  constexpr double d = 1e-4;
  const SurfaceChart& ch = charts_[static_cast<size_t>(i)];
  auto s = [&](double da, double db) { return scalars_(surf_->chart_point(ch, x[c] + da, x[c + 1] + db).sp)[q]; };
  const double s0 = (*this)[i].s[q];
  h(0, 0) = (s(d, 0) - 2 * s0 + s(-d, 0)) / (d * d);
  h(1, 1) = (s(0, d) - 2 * s0 + s(0, -d)) / (d * d);
  h(0, 1) = h(1, 0) = (s(d, d) - s(d, -d) - s(-d, d) + s(-d, -d)) / (4 * d * d);
  return h;
}

std::vector<SurfacePoint> ContactLayout::points() const {
  std::vector<SurfacePoint> pts;
  for (const auto& s : contacts_) pts.push_back(s.sp);
  return pts;
}

void ContactLayout::set_bounds(double* xl, double* xu) const {
  for (int i = 0; i < k(); ++i) {
    const int c = col(i);
    if (c < 0) continue;
    xl[c] = xl[c + 1] = -kChartBound;
    xu[c] = xu[c + 1] = kChartBound;
  }
}

bool ContactLayout::chart_active(const double* x) const {
  for (int i = 0; i < k(); ++i) {
    const int c = col(i);
    if (c >= 0 && (std::fabs(x[c]) > kChartActive || std::fabs(x[c + 1]) > kChartActive)) return true;
  }
  return false;
}

int ContactLayout::n_rows() const {
  int n = pr_.min_distance_m > 0 ? k() * (k() - 1) / 2 : 0;
  for (int i = 0; i < k(); ++i) n += static_cast<int>(pr_.exclusions.size()) + (has_patch(i) ? 1 : 0);
  return n;
}

void ContactLayout::rows(double* g) const {
  int r = 0;
  if (pr_.min_distance_m > 0)
    for (int i = 0; i < k(); ++i)
      for (int l = 0; l < i; ++l) g[r++] = ((*this)[i].p - (*this)[l].p).squaredNorm() / (pr_.min_distance_m * pr_.min_distance_m) - 1;
  for (int i = 0; i < k(); ++i) {
    const Eigen::Vector3d n = -(*this)[i].nu;
    for (const auto& z : pr_.exclusions) g[r++] = std::cos(z.half_angle_rad) - n.dot(z.axis_B);
    if (has_patch(i)) {
      const FingerPatch& fp = *pr_.patches[static_cast<size_t>(i)];
      g[r++] = n.dot(fp.axis_B) - std::cos(fp.half_angle_rad);
    }
  }
}

void ContactLayout::jacobian(int r, bool have, const Triplets& t) const {
  if (pr_.min_distance_m > 0) {
    for (int i = 0; i < k(); ++i)
      for (int l = 0; l < i; ++l) {
        Eigen::Vector3d dpl = Eigen::Vector3d::Zero();
        if (have) dpl = (*this)[i].p - (*this)[l].p;
        for (int who : {i, l}) {
          const int ac = col(who);
          if (ac < 0) continue;
          const double sgn = (who == i ? 2.0 : -2.0) / (pr_.min_distance_m * pr_.min_distance_m);
          for (int d = 0; d < 2; ++d) t.put(r, ac + d, have ? sgn * dpl.dot((*this)[who].dp.col(d)) : 0.0);
        }
        ++r;
      }
  }
  for (int i = 0; i < k(); ++i) {
    const int ac = col(i);
    Eigen::Matrix<double, 3, 2> dn = Eigen::Matrix<double, 3, 2>::Zero();
    if (have) dn = -(*this)[i].dnu;
    for (const auto& z : pr_.exclusions) {
      if (ac >= 0) for (int d = 0; d < 2; ++d) t.put(r, ac + d, -z.axis_B.dot(dn.col(d)));
      ++r;
    }
    if (has_patch(i)) {
      const FingerPatch& fp = *pr_.patches[static_cast<size_t>(i)];
      if (ac >= 0) for (int d = 0; d < 2; ++d) t.put(r, ac + d, fp.axis_B.dot(dn.col(d)));
      ++r;
    }
  }
}

}  // namespace softgrasp

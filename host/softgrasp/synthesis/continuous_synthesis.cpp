#include "softgrasp/synthesis/continuous_synthesis.hpp"

#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "softgrasp/contact/tangential.hpp"
#include "softgrasp/grasp/force_solver.hpp"
#include "softgrasp/synthesis/contact_layout.hpp"
#include "softgrasp/synthesis/ipopt_app.hpp"
#include "softgrasp/synthesis/synthesis_tnlp.hpp"

namespace softgrasp {
namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr double kIpoptInf = 1e19;         // Ipopt's "infinity" for bounds
// Central-difference step of the Hessian's chart columns [chart units, ~rad]: the truncation
// error (h^2 ~ 1e-10) and the rounding error (eps/h ~ 1e-11) are balanced near here.
constexpr double kHessianStep = 1e-5;

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

class SynthesisNlp : public SynthesisTnlp<SynthesisNlp> {
  friend class SynthesisTnlp<SynthesisNlp>;

 public:
  SynthesisNlp(const SynthesisProblem& pr, const std::vector<SurfacePoint>& start, std::vector<Vector6d> loads)
      : pr_(pr), k_(pr.k), L_(static_cast<int>(loads.size())), loads_(std::move(loads)),
        damage_(std::isfinite(pr.object.damage.max_pressure_Pa) || std::isfinite(pr.object.damage.max_normal_force_N)),
        layout_(pr, start, 0, damage_ ? ContactLayout::Scalars([this](const SurfacePoint& sp) {
                  return Eigen::VectorXd::Constant(1, fn_max_at(sp));
                }) : ContactLayout::Scalars(), damage_),
        mu_t_(static_cast<size_t>(pr.k), 0.0) {
    soft_ = pr.model == ContactModel::kSoft;
    l2_ = pr.criterion == Criterion::kL2;
    df_ = 3 + (soft_ ? 1 : 0) + (l2_ ? 1 : 0);
    f0_ = layout_.n_cols();
    t_ = f0_ + L_ * k_ * df_;
    n_ = t_ + 1;
    pc_ = 3 + (damage_ ? 1 : 0) + (soft_ ? 2 : 0);
    block_ = 6 + k_ * pc_ + (l2_ ? 1 : 0);
    x0_.assign(static_cast<size_t>(n_), 0.0);
    jacobian(nullptr, &jac_r_, &jac_c_, nullptr);
  }

  /// Torsion coefficients of soft contacts [m], frozen for this solve.
  void set_torsion_coefficients(const std::vector<double>& mu_t) { mu_t_ = mu_t; }
  int fcol(int j, int i) const { return f0_ + (j * k_ + i) * df_; }
  const std::vector<double>& x0() const { return x0_; }
  std::vector<double>& x0() { return x0_; }
  int n() const { return n_; }
  int t_index() const { return t_; }

  ContactLayout& layout() const { return layout_; }  ///< SynthesisTnlp's points_at, chart_active

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = n_;
    m = count_rows();
    nnz_jac = static_cast<Index>(jac_r_.size());
    std::vector<Index> hr, hc;
    hessian(nullptr, nullptr, &hr, &hc, nullptr);
    nnz_h = static_cast<Index>(hr.size());
    style = TNLP::C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) { xl[i] = -kIpoptInf; xu[i] = kIpoptInf; }
    layout_.set_bounds(xl, xu);
    if (l2_) for (int j = 0; j < L_; ++j) for (int i = 0; i < k_; ++i) xl[fcol(j, i) + df_ - 1] = 0.0;
    xl[t_] = 0.0;
    // Equality rows first in each load block: see constraints(); bounds mirror the row kinds.
    std::vector<char> kind;
    row_kinds(kind);
    for (Index r = 0; r < m; ++r) {
      gl[r] = 0.0;
      gu[r] = kind[static_cast<size_t>(r)] == 'e' ? 0.0 : kIpoptInf;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    for (Index i = 0; i < n; ++i) x[i] = x0_[static_cast<size_t>(i)];
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj) override { obj = x[t_]; return true; }

  bool eval_grad_f(Index n, const Number*, bool, Number* g) override {
    for (Index i = 0; i < n; ++i) g[i] = 0.0;
    g[t_] = 1.0;
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    layout_.update(x);
    constraints(x, g, m);
    return true;
  }

  /// The contact layout at x (SynthesisTnlp's hook before the Jacobian's values).
  void prepare(const Number* x) { layout_.update(x); }

  // The exact Hessian of the Lagrangian sum_r lambda_r g_r (the objective t is linear).
  bool eval_h(Index, const Number* x, bool, Number, Index, const Number* lambda, bool, Index nele, Index* iRow,
              Index* jCol, Number* values) override {
    std::vector<Index> r, c;
    std::vector<Number> v;
    if (!values) {
      hessian(nullptr, nullptr, &r, &c, nullptr);
      for (Index e = 0; e < nele; ++e) { iRow[e] = r[static_cast<size_t>(e)]; jCol[e] = c[static_cast<size_t>(e)]; }
      return true;
    }
    hessian(x, lambda, nullptr, nullptr, &v);
    for (Index e = 0; e < nele; ++e) values[e] = v[static_cast<size_t>(e)];
    return true;
  }

 private:
  double fn_max_at(const SurfacePoint& sp) const {
    return make_surface_contact(pr_.object, pr_.tip, sp, pr_.mu, ContactModel::kPoint).frame.fn_max_N;
  }
  double fn_max(int i) const { return layout_[i].s[0]; }
  double dfn_max(int i, int d) const { return layout_[i].ds(0, d); }

  // Row layout (must match constraints() and jacobian()):
  //  per load j: 6 equilibrium ('e'); per contact i: cone, fn >= 0, [damage], linf | l2-sigma,
  //  [soft: 2]; then l2: sum row. Then the layout's designer rows (distance, exclusions, patches).
  void row_kinds(std::vector<char>& kind) const {
    kind.clear();
    for (int j = 0; j < L_; ++j) {
      for (int r = 0; r < 6; ++r) kind.push_back('e');
      for (int i = 0; i < k_; ++i) {
        kind.push_back('i');
        kind.push_back('i');
        if (damage_) kind.push_back('i');
        kind.push_back('i');
        if (soft_) { kind.push_back('i'); kind.push_back('i'); }
      }
      if (l2_) kind.push_back('i');
    }
    for (int r = 0; r < layout_.n_rows(); ++r) kind.push_back('i');
  }
  Index count_rows() const {
    std::vector<char> k;
    row_kinds(k);
    return static_cast<Index>(k.size());
  }

  void constraints(const double* x, double* g, Index m) const {
    Index r = 0;
    for (int j = 0; j < L_; ++j) {
      const Vector6d& w = loads_[static_cast<size_t>(j)];
      Eigen::Vector3d F = w.head<3>(), T = w.tail<3>();
      for (int i = 0; i < k_; ++i) {
        const LayoutContact& s = layout_[i];
        const Eigen::Map<const Eigen::Vector3d> f(x + fcol(j, i));
        F += f;
        T += s.p.cross(f);
        if (soft_) T += x[fcol(j, i) + 3] * s.nu;
      }
      for (int q = 0; q < 3; ++q) g[r++] = F[q];
      for (int q = 0; q < 3; ++q) g[r++] = T[q];
      double sum_sigma = 0;
      for (int i = 0; i < k_; ++i) {
        const LayoutContact& s = layout_[i];
        const Eigen::Map<const Eigen::Vector3d> f(x + fcol(j, i));
        const double fn = s.nu.dot(f);
        g[r++] = (1 + pr_.mu * pr_.mu) * fn * fn - f.squaredNorm();
        g[r++] = fn;
        if (damage_) g[r++] = (std::isfinite(fn_max(i)) ? fn_max(i) : 1e9) - fn;
        if (l2_) {
          const double sg = x[fcol(j, i) + df_ - 1];
          g[r++] = sg * sg - f.squaredNorm();
          sum_sigma += sg;
        } else {
          g[r++] = x[t_] - fn;
        }
        if (soft_) {
          const double mt = mu_t_[static_cast<size_t>(i)], mm = x[fcol(j, i) + 3];
          g[r++] = mt * fn - mm;
          g[r++] = mt * fn + mm;
        }
      }
      if (l2_) g[r++] = x[t_] - sum_sigma;
    }
    layout_.rows(g + r);
    (void)m;
  }

  // Triplets in one fixed order; x == nullptr: structure only.
  void jacobian(const double* x, std::vector<Index>* rows, std::vector<Index>* cols, std::vector<Number>* vals) const {
    const Triplets tr{rows, cols, vals};
    auto put = [&](Index r, int c, double v) { tr.put(r, c, v); };
    const bool have = x != nullptr;
    Index r = 0;
    for (int j = 0; j < L_; ++j) {
      // Force rows: d/df = I.
      for (int q = 0; q < 3; ++q) {
        for (int i = 0; i < k_; ++i) put(r, fcol(j, i) + q, 1.0);
        ++r;
      }
      // Torque rows: d/df = skew(p); d/d(a,b) = dp x f + m dnu; d/dm = nu.
      for (int q = 0; q < 3; ++q) {
        for (int i = 0; i < k_; ++i) {
          const int fc = fcol(j, i), ac = layout_.col(i);
          Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
          Eigen::Vector3d f = Eigen::Vector3d::Zero();
          double mm = 0;
          const LayoutContact* s = have ? &layout_[i] : nullptr;
          if (have) { S = skew(s->p); f = Eigen::Vector3d(x[fc], x[fc + 1], x[fc + 2]); if (soft_) mm = x[fc + 3]; }
          for (int c = 0; c < 3; ++c) put(r, fc + c, S(q, c));
          if (soft_) put(r, fc + 3, have ? s->nu[q] : 0.0);
          if (ac >= 0)
            for (int d = 0; d < 2; ++d)
              put(r, ac + d, have ? (Eigen::Vector3d(s->dp.col(d)).cross(f)[q] + mm * s->dnu(q, d)) : 0.0);
        }
        ++r;
      }
      for (int i = 0; i < k_; ++i) {
        const int fc = fcol(j, i), ac = layout_.col(i);
        const LayoutContact* s = have ? &layout_[i] : nullptr;
        Eigen::Vector3d f = Eigen::Vector3d::Zero(), nu = Eigen::Vector3d::Zero();
        double fn = 0;
        Eigen::Vector2d f_dnu = Eigen::Vector2d::Zero();
        if (have) {
          f = Eigen::Vector3d(x[fc], x[fc + 1], x[fc + 2]);
          nu = s->nu;
          fn = nu.dot(f);
          f_dnu = s->dnu.transpose() * f;
        }
        const double c1 = 1 + pr_.mu * pr_.mu;
        // cone
        for (int c = 0; c < 3; ++c) put(r, fc + c, 2 * c1 * fn * nu[c] - 2 * f[c]);
        if (ac >= 0) for (int d = 0; d < 2; ++d) put(r, ac + d, 2 * c1 * fn * f_dnu[d]);
        ++r;
        // fn >= 0
        for (int c = 0; c < 3; ++c) put(r, fc + c, nu[c]);
        if (ac >= 0) for (int d = 0; d < 2; ++d) put(r, ac + d, f_dnu[d]);
        ++r;
        if (damage_) {
          for (int c = 0; c < 3; ++c) put(r, fc + c, -nu[c]);
          if (ac >= 0)
            for (int d = 0; d < 2; ++d)
              put(r, ac + d, have ? ((std::isfinite(fn_max(i)) ? dfn_max(i, d) : 0.0) - f_dnu[d]) : 0.0);
          ++r;
        }
        if (l2_) {
          const double sg = have ? x[fc + df_ - 1] : 0.0;
          for (int c = 0; c < 3; ++c) put(r, fc + c, -2 * f[c]);
          put(r, fc + df_ - 1, 2 * sg);
          ++r;
        } else {
          put(r, t_, 1.0);
          for (int c = 0; c < 3; ++c) put(r, fc + c, -nu[c]);
          if (ac >= 0) for (int d = 0; d < 2; ++d) put(r, ac + d, -f_dnu[d]);
          ++r;
        }
        if (soft_) {
          const double mt = mu_t_[static_cast<size_t>(i)];
          for (int sgn : {-1, 1}) {
            for (int c = 0; c < 3; ++c) put(r, fc + c, mt * nu[c]);
            put(r, fc + 3, static_cast<double>(sgn));
            if (ac >= 0) for (int d = 0; d < 2; ++d) put(r, ac + d, mt * f_dnu[d]);
            ++r;
          }
        }
      }
      if (l2_) {
        put(r, t_, 1.0);
        for (int i = 0; i < k_; ++i) put(r, fcol(j, i) + df_ - 1, -1.0);
        ++r;
      }
    }
    layout_.jacobian(static_cast<int>(r), have, tr);
  }

  int cone_row(int j, int i) const { return j * block_ + 6 + i * pc_; }
  int sigma_row(int j, int i) const { return cone_row(j, i) + 2 + (damage_ ? 1 : 0); }

  // The Lagrangian's Hessian, lower triangle, triplets in one fixed order (x == nullptr:
  // structure only). Its blocks:
  //  - forces x forces, exact: the cone rows (1 + mu^2)(nu.f)^2 - |f|^2 give
  //    lambda (2 (1 + mu^2) nu nu^T - 2 I); l2: sigma^2 - |f|^2 gives 2 lambda and -2 lambda I;
  //    every other row is linear in the forces.
  //  - the columns of the chart coordinates (a_i, b_i) against every variable: central
  //    differences of J(x)^T lambda along (a_i, b_i), J the exact Jacobian above. The geometry's
  //    second derivatives (d2p, d2nu, the damage limit's curvature dependence) enter only here,
  //    and the coupling of (a_i, b_i) reaches only contact i's own forces and the chart block.
  void hessian(const double* x, const double* lambda, std::vector<Index>* rows, std::vector<Index>* cols,
               std::vector<Number>* vals) {
    const Triplets tr{rows, cols, vals};
    const bool have = x != nullptr;
    std::vector<double> dcol;  // f0_ columns of n_: d(J^T lambda)/d x_c
    if (have && f0_ > 0) {
      dcol.assign(static_cast<size_t>(f0_) * static_cast<size_t>(n_), 0.0);
      std::vector<double> xp(x, x + n_);
      std::vector<Number> v;
      layout_.update(x);
      for (int i = 0; i < k_; ++i) {
        const int ac = layout_.col(i);
        if (ac < 0) continue;
        const LayoutContact saved = layout_[i];
        for (int c = ac; c < ac + 2; ++c) {
          for (const double sgn : {1.0, -1.0}) {
            xp[static_cast<size_t>(c)] = x[c] + sgn * kHessianStep;
            // Only contact i moves along x_c; the damage limit's derivative is left out of the
            // probe (its curvature term is added below from second differences).
            layout_.update_contact(i, xp.data(), false);
            v.clear();
            jacobian(xp.data(), nullptr, nullptr, &v);
            double* col = dcol.data() + static_cast<size_t>(c) * static_cast<size_t>(n_);
            const double w = sgn / (2 * kHessianStep);
            for (size_t e = 0; e < v.size(); ++e) col[jac_c_[e]] += w * v[e] * lambda[jac_r_[e]];
          }
          xp[static_cast<size_t>(c)] = x[c];
        }
        layout_.restore_contact(i, saved);
        // The damage rows fn_max(a_i, b_i) - nu_i . f: lambda d^2 fn_max / d(a, b)^2.
        if (damage_ && std::isfinite(fn_max(i))) {
          double lsum = 0;
          for (int j = 0; j < L_; ++j) lsum += lambda[cone_row(j, i) + 2];
          const Eigen::Matrix2d hf = layout_.scalar_hessian(i, 0, x);
          for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b) dcol[static_cast<size_t>(ac + b) * static_cast<size_t>(n_) + static_cast<size_t>(ac + a)] += lsum * hf(a, b);
        }
      }
    }
    auto fd = [&](int r, int c) { return have ? dcol[static_cast<size_t>(c) * static_cast<size_t>(n_) + static_cast<size_t>(r)] : 0.0; };
    for (int c = 0; c < f0_; ++c)
      for (int r = c; r < f0_; ++r) tr.put(r, c, have ? 0.5 * (fd(r, c) + fd(c, r)) : 0.0);
    const int nf = 3 + (soft_ ? 1 : 0);
    for (int i = 0; i < k_; ++i) {
      const int ac = layout_.col(i);
      if (ac < 0) continue;
      for (int d = 0; d < 2; ++d)
        for (int j = 0; j < L_; ++j)
          for (int q = 0; q < nf; ++q) tr.put(fcol(j, i) + q, ac + d, fd(fcol(j, i) + q, ac + d));
    }
    const double c1 = 1 + pr_.mu * pr_.mu;
    for (int j = 0; j < L_; ++j)
      for (int i = 0; i < k_; ++i) {
        const int fc = fcol(j, i);
        const double lc = have ? lambda[cone_row(j, i)] : 0.0, ls = have && l2_ ? lambda[sigma_row(j, i)] : 0.0;
        const Eigen::Vector3d nu = have ? layout_[i].nu : Eigen::Vector3d::Zero();
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b <= a; ++b)
            tr.put(fc + a, fc + b, lc * (2 * c1 * nu[a] * nu[b] - (a == b ? 2.0 : 0.0)) - (a == b ? 2 * ls : 0.0));
        if (l2_) tr.put(fc + df_ - 1, fc + df_ - 1, 2 * ls);
      }
  }

  const SynthesisProblem& pr_;
  int k_, L_;
  std::vector<Vector6d> loads_;
  bool damage_ = false;
  mutable ContactLayout layout_;
  std::vector<double> mu_t_;
  bool soft_ = false, l2_ = false;
  int df_ = 3, f0_ = 0, t_ = 0, n_ = 0, pc_ = 3, block_ = 6;
  std::vector<double> x0_;
  std::vector<Index> jac_r_, jac_c_;  ///< the Jacobian's pattern, in jacobian()'s order
};

// Eq. 3.4's inner problem, load by load, at one layout (the dedicated solver, soft contacts
// through their fixed point, no margin).
struct LayoutLoads {
  LayoutLoads(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts) : model(make_grasp_model(pr, pts)), ws(pr.k) {
    eo.compute_margin = false;
  }
  SolveStatus solve(const Vector6d& w_B) { return solve_load(model, w_B, eo, ws, scratch, sol); }
  GraspModel model;
  ForceSolverWorkspace ws;
  EvalOptions eo;
  ForceProblem scratch;
  ForceSolution sol;
};

// Start forces: each active load's optimal forces at the start grasp (dedicated solver), so the
// NLP starts feasible wherever the start is; torsion coefficients from those forces.
void start_forces(const SynthesisProblem& pr, const std::vector<Vector6d>& loads, const std::vector<SurfacePoint>& pts,
                  SynthesisNlp& nlp, std::vector<double>& mu_t, double& t0) {
  LayoutLoads ll(pr, pts);
  const GraspModel& model = ll.model;
  const ForceSolution& sol = ll.sol;
  std::vector<double>& x = nlp.x0();
  std::vector<double> fn_peak(static_cast<size_t>(pr.k), 0.0);
  t0 = 0;
  for (size_t j = 0; j < loads.size(); ++j) {
    const SolveStatus st = ll.solve(loads[j]);
    double sum = 0;
    for (int i = 0; i < pr.k; ++i) {
      const int c = nlp.fcol(static_cast<int>(j), i);
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
      double m = 0;
      if (st == SolveStatus::kOptimal) { f = sol.f_B_N[static_cast<size_t>(i)]; m = sol.m_n_Nm[static_cast<size_t>(i)]; }
      for (int q = 0; q < 3; ++q) x[static_cast<size_t>(c + q)] = f[q];
      int extra = 3;
      if (pr.model == ContactModel::kSoft) x[static_cast<size_t>(c + extra++)] = m;
      if (pr.criterion == Criterion::kL2) x[static_cast<size_t>(c + extra)] = f.norm();
      sum += f.norm();
      fn_peak[static_cast<size_t>(i)] = std::max(fn_peak[static_cast<size_t>(i)], st == SolveStatus::kOptimal ? sol.fn_N[static_cast<size_t>(i)] : 0.0);
      if (pr.criterion == Criterion::kLinf && st == SolveStatus::kOptimal) t0 = std::max(t0, sol.fn_N[static_cast<size_t>(i)]);
    }
    if (pr.criterion == Criterion::kL2) t0 = std::max(t0, sum);
  }
  mu_t.assign(static_cast<size_t>(pr.k), 0.0);
  if (pr.model == ContactModel::kSoft)
    for (int i = 0; i < pr.k; ++i) {
      const GraspContact& c = model.contacts[static_cast<size_t>(i)];
      mu_t[static_cast<size_t>(i)] = torsion_coefficient_m(c.hertz, c.frame.mu, std::max(fn_peak[static_cast<size_t>(i)], 1e-3));
    }
  x[static_cast<size_t>(nlp.t_index())] = t0;
}

}  // namespace

std::vector<double> load_values_N(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts) {
  LayoutLoads ll(pr, pts);
  std::vector<double> v(pr.loads.size(), kInf);
  for (size_t j = 0; j < pr.loads.size(); ++j)
    if (ll.solve(pr.loads[j].w_B) == SolveStatus::kOptimal) v[j] = ll.sol.value;
  return v;
}

namespace {

// Loads by decreasing value (an unresisted load first).
std::vector<int> by_value(const std::vector<double>& v) {
  std::vector<int> order(v.size());
  for (size_t j = 0; j < v.size(); ++j) order[j] = static_cast<int>(j);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return v[static_cast<size_t>(a)] > v[static_cast<size_t>(b)]; });
  return order;
}

}  // namespace

LocalOptimum optimise_contacts(const SynthesisProblem& problem, const std::vector<SurfacePoint>& start,
                               const ContinuousOptions& options) {
  check_synthesis_problem(problem);
  LocalOptimum best;
  best.points = start;
  std::vector<SurfacePoint> pts = start;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app =
      make_synthesis_ipopt(options.max_iterations, options.tol, options.print_level, options.exact_hessian);
  if (!Ipopt::IsValid(app)) { best.status = "ipopt-init-failed"; return best; }
  const int L = static_cast<int>(problem.loads.size());
  // The starting active set: the worst loads at the start grasp (2 k_free + 1 of them at most
  // bind at a vertex of the min-max in 2 k_free chart coordinates), or every load.
  std::vector<char> in(static_cast<size_t>(L), 0);
  std::vector<int> active;
  {
    const std::vector<double> v = load_values_N(problem, pts);
    const std::vector<int> order = by_value(v);
    const int n0 = options.exchange ? std::min(L, std::max(options.initial_active_loads, 1)) : L;
    const double vmax = v[static_cast<size_t>(order.front())];
    for (int q = 0; q < L; ++q) {
      const int j = order[static_cast<size_t>(q)];
      if (q >= n0 && !(v[static_cast<size_t>(j)] >= options.initial_active_fraction * vmax)) break;
      active.push_back(j);
      in[static_cast<size_t>(j)] = 1;
    }
  }
  for (int round = 0; round < options.max_rounds; ++round) {
    std::vector<Vector6d> w;
    for (int j : active) w.push_back(problem.loads[static_cast<size_t>(j)].w_B);
    std::vector<double> mu_t;
    double t0 = 0;
    Ipopt::SmartPtr<SynthesisNlp> nlp = new SynthesisNlp(problem, pts, w);
    start_forces(problem, w, pts, *nlp, mu_t, t0);
    nlp->set_torsion_coefficients(mu_t);
    const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
    const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
    if (Ipopt::IsValid(stats)) best.iterations += stats->IterationCount();
    best.status = ipopt_word(st);
    best.rounds = round + 1;
    best.active_loads = static_cast<int>(active.size());
    if (nlp->solution().empty()) { best.converged = false; return best; }
    if (!ipopt_solved(st)) {
      // A program that stalls (the barrier jams at a kink of the chart or of the min-max) is
      // restarted from its last iterate, with charts centred there and the load set refreshed,
      // when that iterate holds its active loads; else the start ends unconverged.
      const std::vector<SurfacePoint> last = nlp->points_at(nlp->solution().data());
      if (best.restarts >= options.max_restarts || !layout_admissible(problem, last)) { best.converged = false; return best; }
      ++best.restarts;
      pts = last;
      best.points = pts;
      continue;
    }
    pts = nlp->points_at(nlp->solution().data());
    best.points = pts;
    best.nlp_value = nlp->final_value();
    // The exchange (semi-infinite programming, Hettich & Kortanek, SIAM Review 35(3), 1993):
    // the program over the active loads is a relaxation; every load is evaluated exactly at its
    // solution, and the loads it violates join the active set for the next round.
    std::vector<int> add;
    if (options.exchange && static_cast<int>(active.size()) < L) {
      const std::vector<double> v = load_values_N(problem, pts);
      const double bar = best.nlp_value * (1 + options.exchange_tol) + 1e-9;
      for (int j : by_value(v)) {
        if (!(v[static_cast<size_t>(j)] > bar)) break;
        if (!in[static_cast<size_t>(j)] && static_cast<int>(add.size()) < options.max_added_loads) add.push_back(j);
      }
    }
    for (int j : add) { active.push_back(j); in[static_cast<size_t>(j)] = 1; }
    const bool recentre = nlp->chart_active(nlp->solution().data());
    if (recentre) {
      if (best.recentres >= options.max_recentres) { best.converged = add.empty(); if (!add.empty()) best.status = "exchange-unfinished"; return best; }
      ++best.recentres;
      continue;
    }
    if (add.empty()) { best.converged = true; return best; }
  }
  best.converged = false;
  best.status = "exchange-limit";
  return best;
}

}  // namespace softgrasp

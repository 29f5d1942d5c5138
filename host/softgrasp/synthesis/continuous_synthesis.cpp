#include "softgrasp/synthesis/continuous_synthesis.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "softgrasp/contact/tangential.hpp"
#include "softgrasp/grasp/force_solver.hpp"
#include "softgrasp/synthesis/surface_chart.hpp"

namespace softgrasp {
namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr double kChartBound = 0.9;        // |a|, |b| <= 0.9: within ~52 degrees of the centre
constexpr double kChartActive = 0.85;      // a coordinate beyond this at the end: re-centre
constexpr double kFdStep = 1e-6;           // central difference step of fn_max in chart units
constexpr double kIpoptInf = 1e19;         // Ipopt's "infinity" for bounds

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Geometry of one contact at the current iterate.
struct ContactState {
  Eigen::Vector3d p, nu;                 // point, push direction (-outward normal)
  Eigen::Matrix<double, 3, 2> dp, dnu;   // d/d(a, b); zero for fixed contacts
  double fn_max = kInf;
  Eigen::Vector2d dfn_max = Eigen::Vector2d::Zero();
  SurfacePoint sp;
};

class SynthesisNlp : public Ipopt::TNLP {
 public:
  SynthesisNlp(const SynthesisProblem& pr, const std::vector<SurfacePoint>& start)
      : pr_(pr), surf_(object_surface(pr.object)), k_(pr.k), L_(static_cast<int>(pr.loads.size())),
        mu_t_(static_cast<size_t>(pr.k), 0.0) {
    free_.assign(static_cast<size_t>(k_), true);
    for (const auto& f : pr.fixed) free_[static_cast<size_t>(f.index)] = false;
    charts_.resize(static_cast<size_t>(k_));
    fixed_sp_.resize(static_cast<size_t>(k_));
    ab_col_.assign(static_cast<size_t>(k_), -1);
    int col = 0;
    for (int i = 0; i < k_; ++i) {
      charts_[static_cast<size_t>(i)] = surf_->chart_at(start[static_cast<size_t>(i)].p_B_m);
      fixed_sp_[static_cast<size_t>(i)] = start[static_cast<size_t>(i)];
      if (free_[static_cast<size_t>(i)]) { ab_col_[static_cast<size_t>(i)] = col; col += 2; }
    }
    soft_ = pr.model == ContactModel::kSoft;
    l2_ = pr.criterion == Criterion::kL2;
    df_ = 3 + (soft_ ? 1 : 0) + (l2_ ? 1 : 0);
    f0_ = col;
    t_ = f0_ + L_ * k_ * df_;
    n_ = t_ + 1;
    damage_ = std::isfinite(pr.object.damage.max_pressure_Pa) || std::isfinite(pr.object.damage.max_normal_force_N);
    x0_.assign(static_cast<size_t>(n_), 0.0);
    state_.resize(static_cast<size_t>(k_));
  }

  /// Torsion coefficients of soft contacts [m], frozen for this solve.
  void set_torsion_coefficients(const std::vector<double>& mu_t) { mu_t_ = mu_t; }
  int fcol(int j, int i) const { return f0_ + (j * k_ + i) * df_; }
  const std::vector<double>& x0() const { return x0_; }
  std::vector<double>& x0() { return x0_; }
  const std::vector<double>& solution() const { return xs_; }
  int n() const { return n_; }
  int t_index() const { return t_; }
  double final_value() const { return final_value_; }

  // Surface points at x (the chart centres when x is the start).
  std::vector<SurfacePoint> points_at(const double* x) {
    update(x);
    std::vector<SurfacePoint> pts;
    for (const auto& s : state_) pts.push_back(s.sp);
    return pts;
  }
  bool chart_active(const double* x) const {
    for (int i = 0; i < k_; ++i) {
      if (!free_[static_cast<size_t>(i)]) continue;
      const int c = ab_col_[static_cast<size_t>(i)];
      if (std::fabs(x[c]) > kChartActive || std::fabs(x[c + 1]) > kChartActive) return true;
    }
    return false;
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = n_;
    m = count_rows();
    std::vector<Index> r, c;
    std::vector<Number> v;
    jacobian(nullptr, &r, &c, nullptr);
    nnz_jac = static_cast<Index>(r.size());
    nnz_h = 0;
    style = TNLP::C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) { xl[i] = -kIpoptInf; xu[i] = kIpoptInf; }
    for (int i = 0; i < k_; ++i) {
      const int c = ab_col_[static_cast<size_t>(i)];
      if (c < 0) continue;
      xl[c] = xl[c + 1] = -kChartBound;
      xu[c] = xu[c + 1] = kChartBound;
    }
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
    update(x);
    constraints(x, g, m);
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* iRow, Index* jCol, Number* values) override {
    if (!values) {
      std::vector<Index> r, c;
      jacobian(nullptr, &r, &c, nullptr);
      for (Index e = 0; e < nele; ++e) { iRow[e] = r[static_cast<size_t>(e)]; jCol[e] = c[static_cast<size_t>(e)]; }
      return true;
    }
    update(x);
    std::vector<Number> v;
    jacobian(x, nullptr, nullptr, &v);
    for (Index e = 0; e < nele; ++e) values[e] = v[static_cast<size_t>(e)];
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index, const Number*,
                         const Number*, Number obj, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    xs_.assign(x, x + n);
    final_value_ = obj;
  }

 private:
  // Geometry cache at x.
  void update(const double* x) {
    for (int i = 0; i < k_; ++i) {
      ContactState& s = state_[static_cast<size_t>(i)];
      const int c = ab_col_[static_cast<size_t>(i)];
      if (c < 0) {
        s.sp = fixed_sp_[static_cast<size_t>(i)];
        s.p = s.sp.p_B_m;
        s.nu = -s.sp.n_B;
        s.dp.setZero();
        s.dnu.setZero();
        s.fn_max = fn_max_at(s.sp);
        s.dfn_max.setZero();
        continue;
      }
      const SurfaceChart& ch = charts_[static_cast<size_t>(i)];
      const ChartPoint cp = surf_->chart_point(ch, x[c], x[c + 1]);
      s.sp = cp.sp;
      s.p = cp.sp.p_B_m;
      s.nu = -cp.sp.n_B;
      s.dp = cp.dp_dab;
      s.dnu = -cp.dn_dab;
      if (damage_) {
        s.fn_max = fn_max_at(cp.sp);
        for (int d = 0; d < 2; ++d) {
          const double a = x[c] + (d == 0 ? kFdStep : 0), b = x[c + 1] + (d == 1 ? kFdStep : 0);
          const double a2 = x[c] - (d == 0 ? kFdStep : 0), b2 = x[c + 1] - (d == 1 ? kFdStep : 0);
          s.dfn_max[d] = (fn_max_at(surf_->chart_point(ch, a, b).sp) - fn_max_at(surf_->chart_point(ch, a2, b2).sp)) /
                         (2 * kFdStep);
        }
      }
    }
  }

  double fn_max_at(const SurfacePoint& sp) const {
    return make_surface_contact(pr_.object, pr_.tip, sp, pr_.mu, ContactModel::kPoint).frame.fn_max_N;
  }

  bool damage_row(int i) const { return damage_ && std::isfinite(state_[static_cast<size_t>(i)].fn_max); }

  // Row layout (must match constraints() and jacobian()):
  //  per load j: 6 equilibrium ('e'); per contact i: cone, fn >= 0, [damage], linf | l2-sigma,
  //  [soft: 2]; then l2: sum row. Then pairs (distance), then per contact exclusions and patch.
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
    if (pr_.min_distance_m > 0)
      for (int i = 0; i < k_; ++i) for (int l = 0; l < i; ++l) kind.push_back('i');
    for (int i = 0; i < k_; ++i) {
      for (size_t z = 0; z < pr_.exclusions.size(); ++z) kind.push_back('i');
      if (has_patch(i)) kind.push_back('i');
    }
  }
  Index count_rows() const {
    std::vector<char> k;
    row_kinds(k);
    return static_cast<Index>(k.size());
  }
  bool has_patch(int i) const {
    return !pr_.patches.empty() && pr_.patches[static_cast<size_t>(i)].has_value();
  }

  void constraints(const double* x, double* g, Index m) const {
    Index r = 0;
    for (int j = 0; j < L_; ++j) {
      const Vector6d& w = pr_.loads[static_cast<size_t>(j)].w_B;
      Eigen::Vector3d F = w.head<3>(), T = w.tail<3>();
      for (int i = 0; i < k_; ++i) {
        const ContactState& s = state_[static_cast<size_t>(i)];
        const Eigen::Map<const Eigen::Vector3d> f(x + fcol(j, i));
        F += f;
        T += s.p.cross(f);
        if (soft_) T += x[fcol(j, i) + 3] * s.nu;
      }
      for (int q = 0; q < 3; ++q) g[r++] = F[q];
      for (int q = 0; q < 3; ++q) g[r++] = T[q];
      double sum_sigma = 0;
      for (int i = 0; i < k_; ++i) {
        const ContactState& s = state_[static_cast<size_t>(i)];
        const Eigen::Map<const Eigen::Vector3d> f(x + fcol(j, i));
        const double fn = s.nu.dot(f);
        g[r++] = (1 + pr_.mu * pr_.mu) * fn * fn - f.squaredNorm();
        g[r++] = fn;
        if (damage_) g[r++] = (std::isfinite(s.fn_max) ? s.fn_max : 1e9) - fn;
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
    if (pr_.min_distance_m > 0)
      for (int i = 0; i < k_; ++i)
        for (int l = 0; l < i; ++l)
          g[r++] = (state_[static_cast<size_t>(i)].p - state_[static_cast<size_t>(l)].p).squaredNorm() -
                   pr_.min_distance_m * pr_.min_distance_m;
    for (int i = 0; i < k_; ++i) {
      const Eigen::Vector3d n = -state_[static_cast<size_t>(i)].nu;
      for (const auto& z : pr_.exclusions) g[r++] = std::cos(z.half_angle_rad) - n.dot(z.axis_B);
      if (has_patch(i)) {
        const FingerPatch& fp = *pr_.patches[static_cast<size_t>(i)];
        g[r++] = n.dot(fp.axis_B) - std::cos(fp.half_angle_rad);
      }
    }
    (void)m;
  }

  // Triplets in one fixed order; x == nullptr: structure only.
  void jacobian(const double* x, std::vector<Index>* rows, std::vector<Index>* cols, std::vector<Number>* vals) const {
    auto put = [&](Index r, int c, double v) {
      if (rows) { rows->push_back(r); cols->push_back(c); }
      if (vals) vals->push_back(v);
    };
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
          const int fc = fcol(j, i), ac = ab_col_[static_cast<size_t>(i)];
          Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
          Eigen::Vector3d f = Eigen::Vector3d::Zero();
          double mm = 0;
          const ContactState* s = have ? &state_[static_cast<size_t>(i)] : nullptr;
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
        const int fc = fcol(j, i), ac = ab_col_[static_cast<size_t>(i)];
        const ContactState* s = have ? &state_[static_cast<size_t>(i)] : nullptr;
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
              put(r, ac + d, have ? ((std::isfinite(s->fn_max) ? s->dfn_max[d] : 0.0) - f_dnu[d]) : 0.0);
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
    if (pr_.min_distance_m > 0) {
      for (int i = 0; i < k_; ++i)
        for (int l = 0; l < i; ++l) {
          Eigen::Vector3d dpl = Eigen::Vector3d::Zero();
          if (have) dpl = state_[static_cast<size_t>(i)].p - state_[static_cast<size_t>(l)].p;
          for (int who : {i, l}) {
            const int ac = ab_col_[static_cast<size_t>(who)];
            if (ac < 0) continue;
            const double sgn = who == i ? 2.0 : -2.0;
            for (int d = 0; d < 2; ++d)
              put(r, ac + d, have ? sgn * dpl.dot(state_[static_cast<size_t>(who)].dp.col(d)) : 0.0);
          }
          ++r;
        }
    }
    for (int i = 0; i < k_; ++i) {
      const int ac = ab_col_[static_cast<size_t>(i)];
      Eigen::Matrix<double, 3, 2> dn = Eigen::Matrix<double, 3, 2>::Zero();
      if (have) dn = -state_[static_cast<size_t>(i)].dnu;
      for (const auto& z : pr_.exclusions) {
        if (ac >= 0) for (int d = 0; d < 2; ++d) put(r, ac + d, -z.axis_B.dot(dn.col(d)));
        ++r;
      }
      if (has_patch(i)) {
        const FingerPatch& fp = *pr_.patches[static_cast<size_t>(i)];
        if (ac >= 0) for (int d = 0; d < 2; ++d) put(r, ac + d, fp.axis_B.dot(dn.col(d)));
        ++r;
      }
    }
  }

  const SynthesisProblem& pr_;
  std::shared_ptr<const Surface> surf_;
  int k_, L_;
  std::vector<double> mu_t_;
  std::vector<bool> free_;
  std::vector<SurfaceChart> charts_;
  std::vector<SurfacePoint> fixed_sp_;
  std::vector<int> ab_col_;
  bool soft_ = false, l2_ = false, damage_ = false;
  int df_ = 3, f0_ = 0, t_ = 0, n_ = 0;
  std::vector<double> x0_, xs_;
  double final_value_ = kInf;
  mutable std::vector<ContactState> state_;
};

const char* ipopt_word(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "optimal";
    case Ipopt::Solved_To_Acceptable_Level: return "acceptable";
    case Ipopt::Infeasible_Problem_Detected: return "infeasible";
    case Ipopt::Maximum_Iterations_Exceeded: return "max-iterations";
    case Ipopt::Restoration_Failed: return "restoration-failed";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "step-too-small";
    default: return "failed";
  }
}

// Start forces: each load's optimal forces at the start grasp (dedicated solver), so the NLP
// starts feasible wherever the start is; torsion coefficients from those forces.
void start_forces(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts, SynthesisNlp& nlp,
                  std::vector<double>& mu_t, double& t0) {
  const GraspModel model = make_grasp_model(pr, pts);
  ForceSolverWorkspace ws(pr.k);
  EvalOptions eo;
  eo.compute_margin = false;
  ForceProblem scratch;
  ForceSolution sol;
  std::vector<double>& x = nlp.x0();
  std::vector<double> fn_peak(static_cast<size_t>(pr.k), 0.0);
  t0 = 0;
  for (size_t j = 0; j < pr.loads.size(); ++j) {
    const SolveStatus st = solve_load(model, pr.loads[j].w_B, eo, ws, scratch, sol);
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

LocalOptimum optimise_contacts(const SynthesisProblem& problem, const std::vector<SurfacePoint>& start,
                               const ContinuousOptions& options) {
  check_synthesis_problem(problem);
  LocalOptimum best;
  best.points = start;
  std::vector<SurfacePoint> pts = start;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", options.tol);
  app->Options()->SetNumericValue("acceptable_tol", 1e-5);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  // Each L-BFGS pair costs two extra augmented-system solves per iteration (Ipopt's
  // LowRankAugSystemSolver: 86 % of the run time with the default 6); 3 pairs gave the same
  // optima on the apple in 40 % less time (make bench).
  app->Options()->SetIntegerValue("limited_memory_max_history", 3);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  // "": read no ipopt.opt from the working directory (a stray file would change the results).
  if (app->Initialize("") != Ipopt::Solve_Succeeded) { best.status = "ipopt-init-failed"; return best; }
  for (int round = 0; round <= options.max_recentres; ++round) {
    std::vector<double> mu_t;
    double t0 = 0;
    Ipopt::SmartPtr<SynthesisNlp> nlp = new SynthesisNlp(problem, pts);
    start_forces(problem, pts, *nlp, mu_t, t0);
    nlp->set_torsion_coefficients(mu_t);
    const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
    const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
    if (Ipopt::IsValid(stats)) best.iterations += stats->IterationCount();
    best.status = ipopt_word(st);
    const bool ok = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
    if (!ok || nlp->solution().empty()) { best.converged = false; return best; }
    pts = nlp->points_at(nlp->solution().data());
    best.points = pts;
    best.nlp_value = nlp->final_value();
    best.converged = true;
    best.recentres = round;
    if (!nlp->chart_active(nlp->solution().data())) break;
  }
  return best;
}

}  // namespace softgrasp

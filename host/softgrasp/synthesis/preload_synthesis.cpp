#include "softgrasp/synthesis/preload_synthesis.hpp"

#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <Eigen/Geometry>
#include <unsupported/Eigen/AutoDiff>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "softgrasp/synthesis/contact_layout.hpp"
#include "softgrasp/synthesis/ipopt_app.hpp"
#include "softgrasp/synthesis/synthesis_tnlp.hpp"

namespace softgrasp {

ResponseModel preload_response_model(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts) {
  return make_response_model(make_grasp_model(pr, pts), pr.hand);
}

PreloadCandidate judge_preload(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts,
                               const std::vector<double>& preload_N, const PreloadOptions& opt) {
  PreloadCandidate c;
  c.points = pts;
  c.preload_N = preload_N;
  ResponseModel model = preload_response_model(pr, pts);
  model.frame_turning = opt.judge_frame_turning;
  c.prediction = predict_hold(model, preload_N, pr.loads, opt.hold);
  const HoldPrediction& h = c.prediction;
  const double use_max = 1.0 / pr.friction_safety + opt.use_tolerance;
  const double use = std::max(h.max_friction_use, h.unloaded.max_friction_use);
  std::ostringstream why;
  if (!layout_admissible(pr, pts)) why << "the layout breaks a designer constraint; ";
  if (h.unloaded.status != ResponseStatus::kOk || !h.unloaded.stuck) why << "the unloaded grasp does not settle stuck; ";
  if (!h.all_stuck) why << "a load makes a contact slip or open; ";
  if (!h.all_held) why << (h.loads.size() - static_cast<size_t>(h.held)) << " loads not held; ";
  if (!h.all_within_damage) why << "a normal force exceeds its damage limit; ";
  if (!(use <= use_max)) why << "friction use " << use << " above 1/" << pr.friction_safety << "; ";
  c.why = why.str();
  if (c.why.size() >= 2) c.why.resize(c.why.size() - 2);
  c.executable = c.why.empty();
  if (c.executable) c.value_N = *std::max_element(h.peak_fn_N.begin(), h.peak_fn_N.end());
  return c;
}

PreloadCandidate preload_start(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts, const PreloadOptions& opt) {
  const size_t k = pts.size();
  EvalOptions eo;
  eo.compute_margin = false;
  ForceSolverWorkspace ws(pr.k);
  const GraspEvaluation ev = evaluate_grasp(make_grasp_model(pr, pts), eo, ws);
  std::vector<double> base = default_setpoints_N(ev, k);
  double top = *std::max_element(base.begin(), base.end());
  if (!(top > 0)) {  // no feasible load: the largest load force shared by the contacts
    for (const LoadCase& l : pr.loads) top = std::max(top, l.w_B.head<3>().norm() / static_cast<double>(k));
    top = std::max(top, 10 * opt.min_normal_force_N);
  }
  // A contact no load needs still has to stay closed: give it a share of the largest.
  for (double& b : base) b = std::max({b, 0.05 * top, opt.min_normal_force_N});
  // Scale until executable. When no scale holds (e.g. the unloaded grasp slides whatever the
  // preload: friction use there does not change with a common scale), return the scaling with
  // the least friction use among those where every state settled, else scale 1.
  PreloadCandidate best;
  double best_use = kInf, s = 1.0;
  for (int it = 0; it < opt.max_start_scalings; ++it) {
    std::vector<double> p0 = base;
    for (double& v : p0) v *= s;
    PreloadCandidate c = judge_preload(pr, pts, p0, opt);
    if (c.executable) return c;
    const HoldPrediction& h = c.prediction;
    bool settled = h.unloaded.status == ResponseStatus::kOk;
    for (const auto& l : h.loads) settled = settled && l.response.status == ResponseStatus::kOk;
    const double use = std::max(h.max_friction_use, h.unloaded.max_friction_use);
    const bool better = settled && use < best_use * (1 - 1e-2);
    if (it == 0 || better) {
      best = c;
      if (settled) best_use = use;
    }
    if (settled && !better && it > 0) break;  // a larger scale no longer helps
    if (settled && !h.all_within_damage) break;  // stuck enough but crushing: scaling up cannot help
    // Friction use falls about as 1/s: aim just under 1/sf when every state found an
    // equilibrium; double otherwise.
    s *= settled ? std::clamp(use * pr.friction_safety * 1.02, 1.05, 2.0) : 2.0;
    if (s > 1e3) break;
  }
  return best;
}

namespace {

using Ipopt::Index;
using Ipopt::Number;
using Der = Eigen::Matrix<double, 10, 1>;
using AD = Eigen::AutoDiffScalar<Der>;
using V3 = Eigen::Matrix<AD, 3, 1>;

constexpr double kIpoptInf = 1e19;
constexpr double kLength_m = 1e-3;  // u and closure rows in mm
// Derivative slots of one contact's terms.
constexpr int kdP = 0, kdP0 = 1, kdX = 2, kdAB = 8;
// Location-dependent scalars of a contact (ContactLayout::Scalars).
enum Scalar { kFnMax = 0, kCDelta, kCKt, kCKr, kCMmax, kNScalars };

AD seeded(double v, int slot) {
  Der d = Der::Zero();
  d[slot] = 1.0;
  return AD(v, d);
}
AD constant_with(double v, const Eigen::Vector2d& d_ab) {
  Der d = Der::Zero();
  d.segment<2>(kdAB) = d_ab;
  return AD(v, d);
}

// One contact's terms in one load block, as functions of (P, P0, x, a, b).
struct Terms {
  Eigen::Matrix<AD, 6, 1> wrench;  // on the object: force [N], moment / L [N]
  AD closure;                      // position: [mm]; force: P - P0 [N]
  AD stick;                        // 1/sf^2 - use^2
};

class PreloadNlp : public SynthesisTnlp<PreloadNlp> {
  friend class SynthesisTnlp<PreloadNlp>;

 public:
  /// elastic > 0: every stick row gets a slack sigma >= 0, penalised by `elastic` [N] in the
  /// objective (a start that slips becomes feasible; an exact penalty when large enough).
  PreloadNlp(const SynthesisProblem& pr, const std::vector<SurfacePoint>& start, double length_m, double p_min, double elastic = 0)
      : pr_(pr), k_(pr.k), B_(static_cast<int>(pr.loads.size()) + 1),
        damage_(std::isfinite(pr.object.damage.max_pressure_Pa) || std::isfinite(pr.object.damage.max_normal_force_N)),
        layout_(pr, start, 0, [this](const SurfacePoint& sp) { return scalars_at(sp); }, true),
        L_(length_m), s_th_(kLength_m / length_m), p_min_(p_min), sf2inv_(1.0 / (pr.friction_safety * pr.friction_safety)),
        rho_(elastic) {
    c_p0_ = layout_.n_cols();
    t_ = c_p0_ + k_ + B_ * (6 + k_);
    n_ = t_ + 1 + (rho_ > 0 ? B_ * k_ : 0);
    x0_.assign(static_cast<size_t>(n_), 0.0);
  }

  int p0_col(int i) const { return c_p0_ + i; }
  int x_col(int b) const { return c_p0_ + k_ + b * (6 + k_); }
  int p_col(int b, int i) const { return x_col(b) + 6 + i; }
  int t_index() const { return t_; }
  int slack_col(int b, int i) const { return t_ + 1 + b * k_ + i; }
  /// Largest slack at x (0 without the elastic mode).
  double max_slack(const double* x) const {
    double m = 0;
    if (rho_ > 0) for (int b = 0; b < B_; ++b) for (int i = 0; i < k_; ++i) m = std::max(m, x[slack_col(b, i)]);
    return m;
  }
  double twist_scale(int q) const { return q < 3 ? kLength_m : s_th_; }
  std::vector<double>& x0() { return x0_; }
  ContactLayout& layout() const { return layout_; }  ///< SynthesisTnlp's points_at, chart_active

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = n_;
    m = rows_per_block() * B_ + layout_.n_rows();
    std::vector<Index> r, c;
    jacobian(nullptr, &r, &c, nullptr);
    nnz_jac = static_cast<Index>(r.size());
    nnz_h = 0;
    style = TNLP::C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) { xl[i] = -kIpoptInf; xu[i] = kIpoptInf; }
    layout_.set_bounds(xl, xu);
    for (int i = 0; i < k_; ++i) xl[p0_col(i)] = p_min_;
    for (int b = 0; b < B_; ++b) {
      // The response's runaway bounds: |u| <= 20 mm, |theta| <= 0.5 rad (per component).
      for (int q = 0; q < 6; ++q) {
        const double lim = q < 3 ? 0.02 / kLength_m : 0.5 / s_th_;
        xl[x_col(b) + q] = -lim;
        xu[x_col(b) + q] = lim;
      }
      for (int i = 0; i < k_; ++i) xl[p_col(b, i)] = p_min_;
    }
    xl[t_] = 0.0;
    if (rho_ > 0) for (int b = 0; b < B_; ++b) for (int i = 0; i < k_; ++i) xl[slack_col(b, i)] = 0.0;
    Index r = 0;
    for (int b = 0; b < B_; ++b) {
      for (int q = 0; q < 6; ++q) { gl[r] = gu[r] = 0.0; ++r; }
      for (int i = 0; i < k_; ++i) {
        gl[r] = gu[r] = 0.0; ++r;                    // closure
        gl[r] = 0.0; gu[r] = kIpoptInf; ++r;         // stick
        if (damage_) { gl[r] = 0.0; gu[r] = kIpoptInf; ++r; }
        gl[r] = 0.0; gu[r] = kIpoptInf; ++r;         // t - P
      }
    }
    for (; r < m; ++r) { gl[r] = 0.0; gu[r] = kIpoptInf; }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    for (Index i = 0; i < n; ++i) x[i] = x0_[static_cast<size_t>(i)];
    if (rho_ > 0) {  // slacks that make every stick row hold at the start (plus a margin)
      layout_.update(x);
      for (int b = 0; b < B_; ++b)
        for (int i = 0; i < k_; ++i) x[slack_col(b, i)] = std::max(0.0, -terms(x, b, i).stick.value()) + 1e-3;
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    obj = x[t_];
    if (rho_ > 0) for (int b = 0; b < B_; ++b) for (int i = 0; i < k_; ++i) obj += rho_ * x[slack_col(b, i)];
    return true;
  }
  bool eval_grad_f(Index n, const Number*, bool, Number* g) override {
    for (Index i = 0; i < n; ++i) g[i] = 0.0;
    g[t_] = 1.0;
    if (rho_ > 0) for (int b = 0; b < B_; ++b) for (int i = 0; i < k_; ++i) g[slack_col(b, i)] = rho_;
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    layout_.update(x);
    Index r = 0;
    for (int b = 0; b < B_; ++b) {
      Vector6d w = b == 0 ? Vector6d::Zero() : pr_.loads[static_cast<size_t>(b - 1)].w_B;
      w.tail<3>() /= L_;
      std::vector<Terms> tm(static_cast<size_t>(k_));
      for (int i = 0; i < k_; ++i) {
        tm[static_cast<size_t>(i)] = terms(x, b, i);
        for (int q = 0; q < 6; ++q) w[q] += tm[static_cast<size_t>(i)].wrench[q].value();
      }
      for (int q = 0; q < 6; ++q) g[r++] = w[q];
      for (int i = 0; i < k_; ++i) {
        const Terms& t = tm[static_cast<size_t>(i)];
        g[r++] = t.closure.value();
        g[r++] = t.stick.value() + (rho_ > 0 ? x[slack_col(b, i)] : 0.0);
        if (damage_) g[r++] = fn_max(i) - x[p_col(b, i)];
        g[r++] = x[t_] - x[p_col(b, i)];
      }
    }
    layout_.rows(g + r);
    return true;
  }

  /// The contact layout at x (SynthesisTnlp's hook before the Jacobian's values).
  void prepare(const Number* x) { layout_.update(x); }

 private:
  int rows_per_block() const { return 6 + k_ * (damage_ ? 4 : 3); }

  Eigen::VectorXd scalars_at(const SurfacePoint& sp) const {
    const GraspContact g = make_surface_contact(pr_.object, pr_.tip, sp, pr_.mu, pr_.model);
    Eigen::VectorXd s(kNScalars);
    if (!has_response_data(g)) throw std::invalid_argument("preload synthesis: a contact has no Hertz data (give the object's and fingertip's materials)");
    const ResponseContact c = make_response_contact(g, pr_.hand.finger(0));
    s[kFnMax] = std::isfinite(c.fn_max_N) ? c.fn_max_N : 0.0;  // used only with a damage limit
    s[kCDelta] = c.c_delta;
    s[kCKt] = c.c_kt;
    s[kCKr] = c.c_kr;
    s[kCMmax] = c.c_mmax;
    return s;
  }
  double fn_max(int i) const { return layout_[i].s[kFnMax]; }

  AD coefficient(int i, Scalar which) const {
    const LayoutContact& lc = layout_[i];
    return constant_with(lc.s[which], Eigen::Vector2d(lc.ds(which, 0), lc.ds(which, 1)));
  }

  // The contact laws of contact i in block b at x (compliant_response.hpp, stuck state).
  Terms terms(const double* x, int b, int i) const {
    const LayoutContact& lc = layout_[i];
    const FingerCompliance& f = pr_.hand.finger(static_cast<size_t>(i));
    V3 p, nu;
    for (int q = 0; q < 3; ++q) {
      p[q] = constant_with(lc.p[q], Eigen::Vector2d(lc.dp(q, 0), lc.dp(q, 1)));
      nu[q] = constant_with(lc.nu[q], Eigen::Vector2d(lc.dnu(q, 0), lc.dnu(q, 1)));
    }
    const AD P = seeded(x[p_col(b, i)], kdP), P0 = seeded(x[p0_col(i)], kdP0);
    V3 u, th;
    for (int q = 0; q < 3; ++q) {
      u[q] = seeded(x[x_col(b) + q], kdX + q) * kLength_m;
      th[q] = seeded(x[x_col(b) + 3 + q], kdX + 3 + q) * s_th_;
    }
    const V3 e = u + th.cross(p);
    const AD ne = nu.dot(e);
    Terms t;
    if (f.control == FingerControl::kForce) {
      t.closure = P - P0;
    } else {
      const AD cd = coefficient(i, kCDelta);
      const double kn = f.normal_N_per_m;
      AD g0 = cd * pow(P0, 2.0 / 3.0), g = cd * pow(P, 2.0 / 3.0);
      if (std::isfinite(kn)) { g0 += P0 / kn; g += P / kn; }
      t.closure = (g0 - g - ne) / kLength_m;
    }
    V3 F = nu * P;
    AD m = AD(0.0);
    t.stick = AD(sf2inv_);
    if (pr_.mu > 0) {
      const V3 Te = e - nu * ne;
      const AD kc = coefficient(i, kCKt) * pow(P, 1.0 / 3.0);
      const double kf = f.tangential_N_per_m;
      const AD ks = std::isfinite(kf) ? AD(kc * kf / (kc + kf)) : kc;
      F -= Te * ks;
      const AD thn = nu.dot(th);
      m = -coefficient(i, kCKr) * P * thn;
      const AD a = ks / (pr_.mu * P);                                  // |f_t| / (mu P) per |Te|
      const AD c = m / (coefficient(i, kCMmax) * pow(P, 4.0 / 3.0));   // m / m_max
      t.stick = sf2inv_ - a * a * Te.squaredNorm() - c * c;
    }
    const V3 M = p.cross(F) + nu * m;
    for (int q = 0; q < 3; ++q) {
      t.wrench[q] = F[q];
      t.wrench[3 + q] = M[q] / L_;
    }
    return t;
  }

  // Triplets in one fixed order; x == nullptr: structure only.
  void jacobian(const double* x, std::vector<Index>* rows, std::vector<Index>* cols, std::vector<Number>* vals) const {
    const Triplets tr{rows, cols, vals};
    const bool have = x != nullptr;
    Index r = 0;
    std::vector<Terms> tm(static_cast<size_t>(k_));
    auto der = [&](const AD& a, int slot) { return have ? a.derivatives()[slot] : 0.0; };
    for (int b = 0; b < B_; ++b) {
      if (have) for (int i = 0; i < k_; ++i) tm[static_cast<size_t>(i)] = terms(x, b, i);
      // Equilibrium: the twist columns (summed over contacts), then each contact's P and (a, b).
      for (int q = 0; q < 6; ++q) {
        for (int c = 0; c < 6; ++c) {
          double v = 0;
          if (have) for (int i = 0; i < k_; ++i) v += tm[static_cast<size_t>(i)].wrench[q].derivatives()[kdX + c];
          tr.put(r, x_col(b) + c, v);
        }
        for (int i = 0; i < k_; ++i) {
          const AD& w = tm[static_cast<size_t>(i)].wrench[q];
          tr.put(r, p_col(b, i), der(w, kdP));
          if (layout_.col(i) >= 0) for (int d = 0; d < 2; ++d) tr.put(r, layout_.col(i) + d, der(w, kdAB + d));
        }
        ++r;
      }
      for (int i = 0; i < k_; ++i) {
        const Terms& t = tm[static_cast<size_t>(i)];
        const int ac = layout_.col(i);
        // closure
        tr.put(r, p_col(b, i), der(t.closure, kdP));
        tr.put(r, p0_col(i), der(t.closure, kdP0));
        for (int c = 0; c < 6; ++c) tr.put(r, x_col(b) + c, der(t.closure, kdX + c));
        if (ac >= 0) for (int d = 0; d < 2; ++d) tr.put(r, ac + d, der(t.closure, kdAB + d));
        ++r;
        // stick
        tr.put(r, p_col(b, i), der(t.stick, kdP));
        for (int c = 0; c < 6; ++c) tr.put(r, x_col(b) + c, der(t.stick, kdX + c));
        if (ac >= 0) for (int d = 0; d < 2; ++d) tr.put(r, ac + d, der(t.stick, kdAB + d));
        if (rho_ > 0) tr.put(r, slack_col(b, i), 1.0);
        ++r;
        if (damage_) {
          tr.put(r, p_col(b, i), -1.0);
          if (ac >= 0) for (int d = 0; d < 2; ++d) tr.put(r, ac + d, have ? layout_[i].ds(kFnMax, d) : 0.0);
          ++r;
        }
        tr.put(r, t_, 1.0);
        tr.put(r, p_col(b, i), -1.0);
        ++r;
      }
    }
    layout_.jacobian(static_cast<int>(r), have, tr);
  }

  const SynthesisProblem& pr_;
  int k_, B_;
  bool damage_ = false;
  mutable ContactLayout layout_;
  double L_, s_th_, p_min_, sf2inv_, rho_;
  int c_p0_ = 0, t_ = 0, n_ = 0;
  std::vector<double> x0_;
};

// The program's variables at a layout's setpoints and their exact response (the layout's
// chart coordinates 0: the charts are centred on it).
void fill_start(const PreloadNlp& nlp, const SynthesisProblem& pr, const PreloadCandidate& c, double p_min, std::vector<double>& x) {
  const HoldPrediction& h = c.prediction;
  double t = p_min;
  auto block = [&](int b, const LoadResponse& r) {
    // A state without equilibrium (the object ran away): start it at the nominal pose.
    const bool ok = r.status == ResponseStatus::kOk && r.contacts.size() == static_cast<size_t>(pr.k);
    for (int q = 0; q < 6; ++q) x[static_cast<size_t>(nlp.x_col(b) + q)] = ok ? r.xi[q] / nlp.twist_scale(q) : 0.0;
    for (int i = 0; i < pr.k; ++i) {
      const double P = ok ? std::max(r.contacts[static_cast<size_t>(i)].fn_N, p_min) : std::max(c.preload_N[static_cast<size_t>(i)], p_min);
      x[static_cast<size_t>(nlp.p_col(b, i))] = P;
      t = std::max(t, P);
    }
  };
  block(0, h.unloaded);
  for (size_t j = 0; j < pr.loads.size(); ++j) block(static_cast<int>(j) + 1, h.loads[j].response);
  for (int i = 0; i < pr.k; ++i) x[static_cast<size_t>(nlp.p0_col(i))] = std::max(c.preload_N[static_cast<size_t>(i)], p_min);
  x[static_cast<size_t>(nlp.t_index())] = t;
}

}  // namespace

PreloadOptimum optimise_preload(const SynthesisProblem& problem, const std::vector<SurfacePoint>& start,
                                const PreloadOptions& options) {
  check_synthesis_problem(problem);
  SynthesisProblem pr = problem;
  if (!options.move_contacts) {  // every contact fixed at its start point
    pr.fixed.clear();
    for (int i = 0; i < pr.k; ++i) {
      FixedContact f;
      f.index = i;
      f.point_B_m = start[static_cast<size_t>(i)].p_B_m;
      pr.fixed.push_back(f);
    }
  }
  PreloadOptimum best;
  best.start = preload_start(pr, start, options);
  best.result = best.start;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app =
      // L-BFGS needs more iterations than the exact-Hessian eq. 3.4 program: at least 400.
      make_synthesis_ipopt(std::max(options.continuous.max_iterations, 400), options.continuous.tol, options.continuous.print_level);
  if (!Ipopt::IsValid(app)) { best.status = "ipopt-init-failed"; return best; }
  std::vector<SurfacePoint> pts = start;
  std::vector<double> warm;  // the previous round's solution (re-centred charts: a, b = 0)
  const double L = preload_response_model(pr, start).length_m;
  // A start that does not hold first goes through the elastic mode: the slipping stick rows
  // relaxed by penalised slacks, until a layout and setpoints that hold are found.
  bool elastic = !best.start.executable;
  double t_start = 0;
  for (double v : best.start.prediction.peak_fn_N) t_start = std::max(t_start, v);
  for (const double v : best.start.preload_N) t_start = std::max(t_start, v);
  for (int round = 0; round <= 2 * options.continuous.max_recentres + 1; ++round) {
    const double rho = elastic ? 100.0 * std::max(t_start, 1.0) : 0.0;
    Ipopt::SmartPtr<PreloadNlp> nlp = new PreloadNlp(pr, pts, L, options.min_normal_force_N, rho);
    std::vector<double>& x0 = nlp->x0();
    if (warm.empty()) {
      fill_start(*nlp, pr, best.start, options.min_normal_force_N, x0);
    } else {
      const size_t nab = static_cast<size_t>(nlp->p0_col(0)), nt = static_cast<size_t>(nlp->t_index()) + 1;
      std::copy(warm.begin() + static_cast<long>(nab), warm.begin() + static_cast<long>(nt), x0.begin() + static_cast<long>(nab));
    }
    const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
    const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
    if (Ipopt::IsValid(stats)) best.iterations += stats->IterationCount();
    best.status = ipopt_word(st);
    if (!ipopt_solved(st) || nlp->solution().empty()) { best.converged = false; break; }
    warm = nlp->solution();
    pts = nlp->points_at(warm.data());
    if (elastic) {
      // Slacks left: no layout near this start holds; else polish without them.
      if (nlp->max_slack(warm.data()) > 1e-6) {
        if (nlp->chart_active(warm.data())) continue;  // moving on: re-centre and relax again
        best.converged = false;
        best.status = "elastic-infeasible";
        break;
      }
      elastic = false;
      continue;
    }
    best.nlp_value = nlp->final_value();
    best.converged = true;
    best.recentres = round;
    if (!nlp->chart_active(warm.data())) break;
  }
  if (best.converged) {
    PreloadNlp probe(pr, pts, L, options.min_normal_force_N);
    std::vector<double> p0(static_cast<size_t>(pr.k));
    for (int i = 0; i < pr.k; ++i) p0[static_cast<size_t>(i)] = warm[static_cast<size_t>(probe.p0_col(i))];
    PreloadCandidate c = judge_preload(pr, pts, p0, options);
    // The program's kinematics are first order; the exact judge also turns the contact frames
    // with the object (compliant_response.hpp), which costs a per cent or so of friction use on a
    // ball. Raise the setpoints by a common factor until the exact judge takes them.
    for (int it = 0; it < 16 && !c.executable; ++it) {
      const HoldPrediction& h = c.prediction;
      const double use = std::max(h.max_friction_use, h.unloaded.max_friction_use);
      if (!h.all_within_damage || !std::isfinite(use) || !layout_admissible(pr, pts)) break;
      const double grow = std::clamp(use * pr.friction_safety * 1.001, 1.0005, 1.1);
      for (double& v : p0) v *= grow;
      c = judge_preload(pr, pts, p0, options);
    }
    // A solution that does not hold exactly, or holds with more force, keeps the start.
    if (c.executable && (!best.start.executable || c.value_N <= best.start.value_N)) best.result = c;
  }
  return best;
}

}  // namespace softgrasp

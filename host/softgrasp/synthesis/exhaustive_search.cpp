#include "softgrasp/synthesis/exhaustive_search.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <thread>

#include "softgrasp/common/progress_bar.hpp"

namespace softgrasp {
namespace {

constexpr double kPruneSlack = 1e-6;      // relative: prune only above thr (1 + slack)
constexpr double kLoadSymmetryTol = 1e-9; // relative to the load's norm (>= 1)
constexpr double kMirrorTol_m = 1e-12;    // a fixed contact is on a mirror within this
constexpr size_t kSeedListMax = 300000;   // subsets collected by the seeding pass at most
constexpr double kSeedSubsetsTarget = 1.5e5;

// ---------------------------------------------------------------------------------------------
// The lower bound (header, (b)).

struct BoundContact {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // position [m]
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ(); // push direction (cone axis)
  double mu = 0;
  double fmax_N = kInf;
  bool point = true;
};

BoundContact bound_contact(const GraspContact& c) {
  BoundContact b;
  b.p = c.frame.p_B_m;
  b.n = c.frame.n_B;
  b.mu = c.frame.mu;
  b.fmax_N = c.frame.fn_max_N;
  b.point = c.model == ContactModel::kPoint;
  return b;
}

// h(v) = max over the cone slice {s : s.n = 1, |s - n| <= mu} of s.v.
inline double cone_support(const Eigen::Vector3d& n, double mu, const Eigen::Vector3d& v) {
  const double c = n.dot(v);
  return c + mu * std::sqrt(std::max(0.0, v.squaredNorm() - c * c));
}

// C = cos(max(0, angle(n, d) - atan mu)) clipped at 0, d unit: the largest s.d / |s| in the cone.
inline double cone_cosine(const Eigen::Vector3d& n, double mu, const Eigen::Vector3d& d) {
  const double c = n.dot(d), r = std::sqrt(1.0 + mu * mu);
  if (c * r >= 1.0) return 1.0;
  return std::max(0.0, (c + mu * std::sqrt(std::max(0.0, 1.0 - c * c))) / r);
}

struct LoadData {
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), T = Eigen::Vector3d::Zero();
  Eigen::Vector3d d = Eigen::Vector3d::Zero();  // -F / |F| (zero for a pure couple)
  double Fn = 0;                                // |F| [N]
};

LoadData load_data(const Vector6d& w) {
  LoadData l;
  l.F = w.head<3>();
  l.T = w.tail<3>();
  l.Fn = l.F.norm();
  if (l.Fn > 0) l.d = -l.F / l.Fn;
  return l;
}

// Insertion sort of a short array (k <= 8; std::sort trips GCC 12's -Warray-bounds here).
template <class T, class Less>
inline void small_sort(T* a, int n, Less less) {
  for (int i = 1; i < n; ++i) {
    T v = a[i];
    int j = i - 1;
    for (; j >= 0 && less(v, a[j]); --j) a[j + 1] = a[j];
    a[j + 1] = v;
  }
}

// Smallest t with sum_i min(t, fmax_i) h_i >= Fn (h_i >= 0), +inf if none (water filling).
double linf_force_bound(int k, const double* h, const double* fmax, double Fn) {
  if (!(Fn > 0)) return 0.0;
  std::array<int, kExhaustiveMaxContacts> ord{};
  for (int i = 0; i < k; ++i) ord[static_cast<size_t>(i)] = i;
  small_sort(ord.data(), k, [&](int a, int b) { return fmax[a] < fmax[b]; });
  double need = Fn;
  for (int r = 0; r < k; ++r) {
    double rest = 0;
    for (int s = r; s < k; ++s) rest += h[ord[static_cast<size_t>(s)]];
    if (!(rest > 0)) return kInf;
    const int i = ord[static_cast<size_t>(r)];
    const double t = need / rest;
    if (t <= fmax[i]) return t;
    need -= fmax[i] * h[i];
  }
  return kInf;
}

// Moment-about-a-line data of a subset (header, (b)): kind 3 (three point contacts), kind 2
// (two point contacts), 0 (none).
struct LineGeom {
  int kind = 0;
  std::array<Eigen::Vector3d, 3> alpha, beta;  // q = F.alpha + T.beta
  std::array<double, 3> wn{}, hp{}, hm{};      // |w|, h(w), h(-w) (inflated by 1e-12 |w|)
  std::array<bool, 3> ok{};
};

LineGeom line_geometry(const BoundContact* const* c, int k, double scale_m) {
  LineGeom g;
  for (int i = 0; i < k; ++i) if (!c[i]->point) return g;
  if (k == 2) {
    const Eigen::Vector3d e = c[1]->p - c[0]->p;
    const double len = e.norm();
    if (!(len > 0)) return g;
    const Eigen::Vector3d u = e / len;
    g.kind = 2;
    g.alpha[0] = u.cross(c[0]->p);
    g.beta[0] = -u;
    return g;
  }
  if (k != 3) return g;
  g.kind = 3;
  for (int i = 0; i < 3; ++i) {
    const BoundContact& ci = *c[i];
    const BoundContact& ca = *c[(i + 1) % 3];
    const BoundContact& cb = *c[(i + 2) % 3];
    const Eigen::Vector3d e = cb.p - ca.p;
    const double len = e.norm();
    g.ok[static_cast<size_t>(i)] = false;
    if (!(len > 0)) continue;
    const Eigen::Vector3d u = e / len;
    const Eigen::Vector3d w = u.cross(ci.p - ca.p);
    const double wn = w.norm();
    if (!(wn > 1e-9 * scale_m)) continue;
    const double cn = ci.n.dot(w);
    const double tn = std::sqrt(std::max(0.0, wn * wn - cn * cn));
    const double pad = 1e-12 * wn * (1.0 + ci.mu);
    const size_t s = static_cast<size_t>(i);
    g.alpha[s] = u.cross(ca.p);
    g.beta[s] = -u;
    g.wn[s] = wn;
    g.hp[s] = cn + ci.mu * tn + pad;
    g.hm[s] = -cn + ci.mu * tn + pad;
    g.ok[s] = true;
  }
  return g;
}

// Lower bound for one load. h[i] = max(0, h_i(d)), cl2[i] = C_i (l2 only; may be null for linf).
double load_bound(const BoundContact* const* c, int k, const LoadData& L, const double* h, const double* cl2,
                  Criterion crit, const LineGeom& line, double scale_m) {
  std::array<double, kExhaustiveMaxContacts> fmax{};
  for (int i = 0; i < k; ++i) fmax[static_cast<size_t>(i)] = c[i]->fmax_N;
  const double tF = linf_force_bound(k, h, fmax.data(), L.Fn);
  if (!(tF < kInf)) return kInf;  // the damage limits (or the cones) cannot carry |F| at all
  double lb = 0;
  if (crit == Criterion::kLinf) {
    lb = tF;
  } else if (L.Fn > 0) {
    double cm = 0;
    for (int i = 0; i < k; ++i) cm = std::max(cm, cl2[i]);
    if (!(cm > 0)) return kInf;
    lb = L.Fn / cm;
  }
  const double mag = L.Fn * scale_m + L.T.norm();
  if (line.kind == 2) {
    const double q = L.F.dot(line.alpha[0]) + L.T.dot(line.beta[0]);
    if (std::fabs(q) > 1e-6 * mag) return kInf;
  } else if (line.kind == 3) {
    const double tol = 1e-9 * mag;
    double sum_l2 = 0;
    for (size_t i = 0; i < 3; ++i) {
      if (!line.ok[i]) continue;
      const double q = L.F.dot(line.alpha[i]) + L.T.dot(line.beta[i]);
      const double qe = std::fabs(q) - tol;
      if (!(qe > 0)) continue;
      const double hh = q > 0 ? line.hp[i] : line.hm[i];
      if (!(hh > 0)) return kInf;
      const double fn = qe / hh;
      if (fn > c[i]->fmax_N) return kInf;
      if (crit == Criterion::kLinf) lb = std::max(lb, fn);
      else sum_l2 += qe / line.wn[i];
    }
    if (crit == Criterion::kL2) lb = std::max(lb, sum_l2);
  }
  return lb;
}

// Dual ratio (header, (b), "dual bound"): for any y = (y_F, y_T),
//   t* >= r(y) = (-F.y_F - T.y_T) / sum_i max(0, h_i(y_F + y_T x p_i))     (linf, no damage limit)
// since -w.y = sum_i f_i.(y_F + y_T x p_i) <= sum_i fn_i h_i^+(.) <= t sum_i h_i^+(.). r is a
// ratio of a linear and a convex function (quasi-concave), and sup_y r = t* without damage
// limits (strong conic duality), so ascent from the best closed-form y tightens the bound
// towards the exact value. y_T is scaled by the object size R (y = (y_F, R y_T)). Rounding:
// the numerator is reduced and the denominator inflated by 1e-13 of their magnitudes.
// Soft contacts add torsion moments (not in h_i): for them y_T = 0 (force balance only).
double dual_ratio(const BoundContact* const* c, int k, const LoadData& L, const Vector6d& y, double R,
                  bool torque, Vector6d* grad) {
  const Eigen::Vector3d yF = y.head<3>();
  const Eigen::Vector3d yT = torque ? Eigen::Vector3d(y.tail<3>() / R) : Eigen::Vector3d::Zero();
  const double num = -(L.F.dot(yF) + L.T.dot(yT)) - 1e-13 * (L.Fn * yF.norm() + L.T.norm() * yT.norm());
  double den = 0, pad = 0;
  Vector6d gden = Vector6d::Zero();
  for (int i = 0; i < k; ++i) {
    const Eigen::Vector3d v = yF + yT.cross(c[i]->p);
    const double cn = c[i]->n.dot(v);
    const Eigen::Vector3d pv = v - cn * c[i]->n;
    const double pn = pv.norm();
    const double h = cn + c[i]->mu * pn;
    pad += 1e-13 * v.norm() * (1.0 + c[i]->mu);
    if (h > 0) {
      den += h;
      if (grad) {
        const Eigen::Vector3d g = c[i]->n + (pn > 0 ? Eigen::Vector3d(c[i]->mu / pn * pv) : Eigen::Vector3d::Zero());
        gden.head<3>() += g;
        if (torque) gden.tail<3>() += c[i]->p.cross(g) / R;
      }
    }
  }
  den += pad + 1e-300;
  const double r = num / den;
  if (grad) {
    Vector6d gnum;
    gnum.head<3>() = -L.F;
    gnum.tail<3>() = torque ? Eigen::Vector3d(-L.T / R) : Eigen::Vector3d::Zero();
    *grad = (gnum - r * gden) / den;
  }
  return r;
}

// Ascent on r from y0 (normalised steps along the gradient's part orthogonal to y, r being
// scale invariant); stops early once r > stop (the subset is then rejected anyway).
double dual_ascent(const BoundContact* const* c, int k, const LoadData& L, Vector6d y, double R, bool torque,
                   double stop, int max_iterations) {
  y.normalize();
  Vector6d g;
  double r = dual_ratio(c, k, L, y, R, torque, &g);
  double step = 0.2;
  for (int it = 0; it < max_iterations && r <= stop; ++it) {
    Vector6d d = g - g.dot(y) * y;
    const double dn = d.norm();
    if (!(dn > 0)) break;
    const Vector6d yn = (y + (step / dn) * d).normalized();
    const double rn = dual_ratio(c, k, L, yn, R, torque, nullptr);  // gradient only on success
    if (rn > r) { y = yn; r = dual_ratio(c, k, L, y, R, torque, &g); step = std::min(1.0, step * 1.5); }
    else { step *= 0.3; if (step < 1e-5) break; }
  }
  return r;
}

// Dual ascent from the best closed-form y (force direction, or a line of (b)); stop: see
// dual_ascent.
double refined_bound(const BoundContact* const* c, int k, const LoadData& ld, const LineGeom& line, double R,
                     bool torque, double stop, int iterations) {
  Vector6d y0 = Vector6d::Zero();
  y0.head<3>() = ld.d;
  double best = ld.Fn > 0 ? dual_ratio(c, k, ld, y0, R, torque, nullptr) : -kInf;
  if (line.kind == 3 && torque)
    for (size_t i = 0; i < 3; ++i) {
      if (!line.ok[i]) continue;
      const double q = ld.F.dot(line.alpha[i]) + ld.T.dot(line.beta[i]);
      const double sg = q >= 0 ? 1.0 : -1.0;
      Vector6d y;
      y.head<3>() = -sg * line.alpha[i];
      y.tail<3>() = -sg * R * line.beta[i];
      const double r = dual_ratio(c, k, ld, y, R, torque, nullptr);
      if (r > best) { best = r; y0 = y; }
    }
  if (!(y0.norm() > 0)) return 0.0;
  return std::max(0.0, dual_ascent(c, k, ld, y0, R, torque, stop, iterations));
}

double binomial(int n, int r) {
  if (r < 0 || n < r) return 0;
  double v = 1;
  for (int i = 1; i <= r; ++i) v = v * (n - r + i) / i;
  return std::round(v);
}

// ---------------------------------------------------------------------------------------------
// The search.

struct Entry {
  double value = kInf;
  int worst = -1;
  std::array<int, kExhaustiveMaxContacts> tuple{};  // node per slot
};

struct EntryLess {
  int m;
  bool operator()(const Entry& a, const Entry& b) const {
    if (a.value != b.value) return a.value < b.value;
    return std::lexicographical_compare(a.tuple.begin(), a.tuple.begin() + m, b.tuple.begin(), b.tuple.begin() + m);
  }
};

struct TopK {
  size_t K = 1;
  int m = 0;
  std::vector<Entry> v;
  void insert(const Entry& e) {
    EntryLess less{m};
    if (v.size() == K && !less(e, v.back())) return;
    v.insert(std::upper_bound(v.begin(), v.end(), e, less), e);
    if (v.size() > K) v.pop_back();
  }
  double kth() const { return v.size() < K ? kInf : v.back().value; }
};

struct FixedData {
  int index = 0;
  SurfacePoint sp;
  GraspContact contact;
  BoundContact bc;
};

// Everything const during the search.
struct Setup {
  const SynthesisProblem* p = nullptr;
  const SurfaceNodes* nodes = nullptr;
  ExhaustiveOptions opt;
  int k = 0, m = 0, N = 0, L = 0;
  Criterion crit = Criterion::kLinf;
  std::vector<LoadData> loads;
  std::vector<Vector6d> wrench;
  std::vector<GraspContact> node_contact;
  std::vector<BoundContact> node_bc;
  std::vector<double> H;     // N x L: max(0, h_i(d_j))
  std::vector<double> C2;    // N x L: C_ij (l2 only)
  std::vector<FixedData> fixed;
  std::vector<double> fixedH, fixedC2;  // per fixed contact x L
  std::vector<double> stage1_init;      // per load: sum (linf) or max (l2) over fixed contacts
  std::vector<int> slot_contact;
  std::vector<std::vector<int>> cand;
  std::vector<int> prev_same;
  std::vector<std::vector<int>> class_slots;
  bool single_class = true;
  bool need_distinct = false;
  std::vector<int> group;
  std::vector<char> orbit_min;  // per node: <= all its images under group
  double min_d2 = 0;
  double scale_m = 1;
};

bool symmetric_problem(const SynthesisProblem& p, const SurfaceNodes& nodes, int g,
                       const std::vector<std::vector<char>>& allowed) {
  const Eigen::Vector3d s = reflection_signs(g);
  for (const LoadCase& a : p.loads) {
    const Vector6d r = reflect_wrench(g, a.w_B);
    const double tol = kLoadSymmetryTol * std::max(1.0, a.w_B.norm());
    bool found = false;
    for (const LoadCase& b : p.loads)
      if ((b.w_B - r).lpNorm<Eigen::Infinity>() <= tol) { found = true; break; }
    if (!found) return false;
  }
  const std::shared_ptr<const Surface> surf = object_surface(p.object);
  for (const FixedContact& f : p.fixed) {
    const SurfacePoint sp = fixed_contact_point(p, *surf, f);
    if ((sp.p_B_m.cwiseProduct(s) - sp.p_B_m).lpNorm<Eigen::Infinity>() > kMirrorTol_m) return false;
  }
  for (const auto& mask : allowed)
    for (size_t i = 0; i < mask.size(); ++i)
      if (mask[i] != mask[static_cast<size_t>(nodes.image[i][static_cast<size_t>(g)])]) return false;
  return true;
}

// allowed[c][i]: may free contact slot c use node i (contact_allowed and distance to fixed)?
std::vector<std::vector<char>> allowed_masks(const SynthesisProblem& p, const SurfaceNodes& nodes,
                                             const std::vector<int>& slot_contact,
                                             const std::vector<SurfacePoint>& fixed_points) {
  std::vector<std::vector<char>> a(slot_contact.size(), std::vector<char>(nodes.points.size(), 0));
  const std::shared_ptr<const Surface> surf = object_surface(p.object);
  for (size_t s = 0; s < slot_contact.size(); ++s)
    for (size_t i = 0; i < nodes.points.size(); ++i) {
      const SurfacePoint& sp = nodes.points[i];
      bool ok = contact_allowed(p, *surf, slot_contact[s], sp);
      for (const SurfacePoint& f : fixed_points)
        if (ok && p.min_distance_m > 0 && (f.p_B_m - sp.p_B_m).norm() < p.min_distance_m) ok = false;
      a[s][i] = ok ? 1 : 0;
    }
  return a;
}

std::vector<int> free_slots(const SynthesisProblem& p) {
  std::vector<char> is_fixed(static_cast<size_t>(p.k), 0);
  for (const auto& f : p.fixed) is_fixed[static_cast<size_t>(f.index)] = 1;
  std::vector<int> s;
  for (int c = 0; c < p.k; ++c) if (!is_fixed[static_cast<size_t>(c)]) s.push_back(c);
  return s;
}

std::vector<SurfacePoint> fixed_points(const SynthesisProblem& p) {
  std::vector<SurfacePoint> v;
  const std::shared_ptr<const Surface> surf = object_surface(p.object);
  for (const auto& f : p.fixed) v.push_back(fixed_contact_point(p, *surf, f));
  return v;
}

std::vector<int> symmetries_of(const SynthesisProblem& p, const SurfaceNodes& nodes,
                               const std::vector<std::vector<char>>& allowed) {
  std::vector<int> g{0};
  if (!nodes.symmetric || nodes.image.size() != nodes.points.size()) return g;
  for (int r = 1; r < kReflectionCount; ++r)
    if (symmetric_problem(p, nodes, r, allowed)) g.push_back(r);
  return g;
}

// Shared between threads.
struct Shared {
  std::atomic<double> thr{kInf};
  void offer(double v) {
    double cur = thr.load(std::memory_order_relaxed);
    while (v < cur && !thr.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {}
  }
};

class Worker {
 public:
  Worker(const Setup& s, Shared& shared)
      : s_(s), sh_(shared), ws_(std::max(kExhaustiveMaxContacts, s.k)) {
    top_.K = static_cast<size_t>(s.opt.keep_best);
    top_.m = s.m;
    model_.criterion = s.crit;
    model_.contacts.resize(static_cast<size_t>(s.k));
    bc_.resize(static_cast<size_t>(s.k));
    hrow_.resize(static_cast<size_t>(s.k));
    crow_.resize(static_cast<size_t>(s.k));
    for (const FixedData& f : s.fixed) {
      model_.contacts[static_cast<size_t>(f.index)] = f.contact;
      bc_[static_cast<size_t>(f.index)] = &f.bc;
    }
    for (size_t f = 0; f < s.fixed.size(); ++f) {
      const size_t c = static_cast<size_t>(s.fixed[f].index);
      hrow_[c] = &s.fixedH[f * static_cast<size_t>(s.L)];
      crow_[c] = s.C2.empty() ? nullptr : &s.fixedC2[f * static_cast<size_t>(s.L)];
    }
    S_.assign(static_cast<size_t>(s.m + 1) * static_cast<size_t>(s.L), 0.0);
    std::copy(s.stage1_init.begin(), s.stage1_init.end(), S_.begin());
    R_.assign(static_cast<size_t>(s.L), 0.0);
    lb_.resize(static_cast<size_t>(s.L));
    order_.resize(static_cast<size_t>(s.L));
    hbuf_.resize(static_cast<size_t>(s.k));
    cbuf_.resize(static_cast<size_t>(s.k));
    refresh_threshold();
  }

  // Enumerates every subset whose first slot is cand[0][pos] (nodes < limit).
  void run_outer(size_t pos, int limit) {
    limit_ = limit;
    refresh_threshold();
    visit(0, pos, pos + 1);
  }

  // Seeding: collect (max lower bound, tuple) instead of solving.
  void set_collect(std::vector<Entry>* out) { collect_ = out; }

  // Scores one tuple (already checked for constraints and symmetry): bound, then solver.
  void evaluate(const std::array<int, kExhaustiveMaxContacts>& t) { tuple_ = t; score(); }

  TopK& top() { return top_; }
  ExhaustiveCounters& counters() { return cnt_; }
  void refresh_threshold() {
    const double thr = std::min(top_.kth(), sh_.thr.load(std::memory_order_relaxed));
    if (thr == thr_) return;
    thr_ = thr;
    thrp_ = std::isfinite(thr) ? thr * (1.0 + kPruneSlack) : kInf;
    for (int j = 0; j < s_.L; ++j) {
      const double Fn = s_.loads[static_cast<size_t>(j)].Fn;
      R_[static_cast<size_t>(j)] = !(Fn > 0) ? 0.0 : std::isfinite(thrp_) ? Fn / thrp_ : std::numeric_limits<double>::denorm_min();
    }
  }

 private:
  const double* A(int node) const {
    const std::vector<double>& t = s_.crit == Criterion::kLinf ? s_.H : s_.C2;
    return &t[static_cast<size_t>(node) * static_cast<size_t>(s_.L)];
  }

  // Slot s over candidate positions [from, to) (to = npos: the end of the list below limit).
  void visit(int s, size_t from, size_t to_outer) {
    const std::vector<int>& cand = s_.cand[static_cast<size_t>(s)];
    size_t start = from, end = cand.size();
    if (s > 0) {
      const int q = s_.prev_same[static_cast<size_t>(s)];
      start = q >= 0 ? pos_[static_cast<size_t>(q)] + 1 : 0;
    } else {
      end = to_outer;
    }
    const int L = s_.L;
    const double* Sin = &S_[static_cast<size_t>(s) * static_cast<size_t>(L)];
    const bool leaf = s == s_.m - 1;
    const bool sum = s_.crit == Criterion::kLinf;
    for (size_t pos = start; pos < end; ++pos) {
      const int x = cand[pos];
      if (x >= limit_) break;  // lists are sorted by node index
      if (s == 0 && s_.group.size() > 1 && s_.single_class && !s_.orbit_min[static_cast<size_t>(x)]) continue;
      if (!admissible(s, x)) continue;
      tuple_[static_cast<size_t>(s)] = x;
      pos_[static_cast<size_t>(s)] = pos;
      const double* a = A(x);
      if (!leaf) {
        double* Sout = &S_[static_cast<size_t>(s + 1) * static_cast<size_t>(L)];
        for (int j = 0; j < L; ++j) Sout[j] = sum ? Sin[j] + a[j] : std::max(Sin[j], a[j]);
        if (s + 1 == s_.m - 1) refresh_threshold();  // pick up other threads' incumbents
        visit(s + 1, 0, 0);
        continue;
      }
      if (s_.group.size() > 1 && !canonical()) continue;
      ++cnt_.subsets_enumerated;
      if (s_.opt.use_bound) {
        // Stage 1: the tabulated force bound, the last rejecting load first.
        bool reject = false;
        {
          const int j = killer_;
          const double v = sum ? Sin[j] + a[j] : std::max(Sin[j], a[j]);
          reject = v < R_[static_cast<size_t>(j)];
        }
        for (int j = 0; j < L && !reject; ++j) {
          const double v = sum ? Sin[j] + a[j] : std::max(Sin[j], a[j]);
          if (v < R_[static_cast<size_t>(j)]) { reject = true; killer_ = j; }
        }
        if (reject) { ++cnt_.rejected_by_bound; continue; }
      }
      score();
    }
  }

  bool admissible(int s, int x) const {
    if (s_.need_distinct)
      for (int r = 0; r < s; ++r) if (tuple_[static_cast<size_t>(r)] == x) return false;
    if (s_.min_d2 > 0) {
      const Eigen::Vector3d& px = s_.nodes->points[static_cast<size_t>(x)].p_B_m;
      for (int r = 0; r < s; ++r)
        if ((s_.nodes->points[static_cast<size_t>(tuple_[static_cast<size_t>(r)])].p_B_m - px).squaredNorm() < s_.min_d2)
          return false;
    }
    return true;
  }

  // Lexicographically <= every image (images re-sorted within each class of slots).
  bool canonical() const {
    const int m = s_.m;
    for (size_t gi = 1; gi < s_.group.size(); ++gi) {
      const size_t g = static_cast<size_t>(s_.group[gi]);
      std::array<int, kExhaustiveMaxContacts> im{};
      for (int r = 0; r < m; ++r) im[static_cast<size_t>(r)] = s_.nodes->image[static_cast<size_t>(tuple_[static_cast<size_t>(r)])][g];
      if (s_.single_class) {
        small_sort(im.data(), m, std::less<int>());
      } else {
        for (const auto& cls : s_.class_slots) {
          std::array<int, kExhaustiveMaxContacts> v{};
          for (size_t r = 0; r < cls.size(); ++r) v[r] = im[static_cast<size_t>(cls[r])];
          small_sort(v.data(), static_cast<int>(cls.size()), std::less<int>());
          for (size_t r = 0; r < cls.size(); ++r) im[static_cast<size_t>(cls[r])] = v[r];
        }
      }
      for (int r = 0; r < m; ++r) {
        if (im[static_cast<size_t>(r)] < tuple_[static_cast<size_t>(r)]) return false;
        if (im[static_cast<size_t>(r)] > tuple_[static_cast<size_t>(r)]) break;
      }
    }
    return true;
  }

  void score() {
    const int k = s_.k, L = s_.L;
    for (int r = 0; r < s_.m; ++r) {
      const size_t c = static_cast<size_t>(s_.slot_contact[static_cast<size_t>(r)]);
      const int x = tuple_[static_cast<size_t>(r)];
      bc_[c] = &s_.node_bc[static_cast<size_t>(x)];
      hrow_[c] = &s_.H[static_cast<size_t>(x) * static_cast<size_t>(L)];
      crow_[c] = s_.C2.empty() ? nullptr : &s_.C2[static_cast<size_t>(x) * static_cast<size_t>(L)];
    }
    for (int j = 0; j < L; ++j) order_[static_cast<size_t>(j)] = j;
    if (s_.opt.use_bound) {
      const LineGeom line = line_geometry(bc_.data(), k, s_.scale_m);
      for (int j = 0; j < L; ++j) {
        for (int c = 0; c < k; ++c) {
          hbuf_[static_cast<size_t>(c)] = hrow_[static_cast<size_t>(c)][j];
          cbuf_[static_cast<size_t>(c)] = crow_[static_cast<size_t>(c)] ? crow_[static_cast<size_t>(c)][j] : 0.0;
        }
        const double lb = load_bound(bc_.data(), k, s_.loads[static_cast<size_t>(j)], hbuf_.data(), cbuf_.data(),
                                     s_.crit, line, s_.scale_m);
        lb_[static_cast<size_t>(j)] = lb;
        if (lb > thrp_ || !(lb < kInf)) {
          if (!collect_) ++cnt_.rejected_by_bound;
          return;
        }
      }
      if (collect_) {
        if (collect_->size() < kSeedListMax) {
          Entry e;
          e.value = *std::max_element(lb_.begin(), lb_.end());
          e.tuple = tuple_;
          collect_->push_back(e);
        }
        return;
      }
      // Hardest first: by lower bound, descending.
      std::sort(order_.begin(), order_.end(), [&](int a, int b) {
        return lb_[static_cast<size_t>(a)] > lb_[static_cast<size_t>(b)] ||
               (lb_[static_cast<size_t>(a)] == lb_[static_cast<size_t>(b)] && a < b);
      });
      // Stage 3: dual ascent on the hardest loads (linf, with an incumbent).
      if (s_.crit == Criterion::kLinf && std::isfinite(thrp_) && s_.opt.dual_loads > 0) {
        bool torque = true;
        for (int c = 0; c < k; ++c) torque = torque && bc_[static_cast<size_t>(c)]->point;
        const int nref = std::min(L, s_.opt.dual_loads);
        for (int r = 0; r < nref; ++r) {
          const int j = order_[static_cast<size_t>(r)];
          if (lb_[static_cast<size_t>(j)] < s_.opt.dual_min_ratio * thrp_) break;  // sorted: the rest too
          const double rr = refined_bound(bc_.data(), k, s_.loads[static_cast<size_t>(j)], line, s_.scale_m, torque,
                                          thrp_, s_.opt.dual_iterations);
          if (rr > thrp_) { ++cnt_.rejected_by_bound; ++cnt_.rejected_by_dual; return; }
        }
      }
    } else if (collect_) {
      Entry e;
      e.value = 0;
      e.tuple = tuple_;
      if (collect_->size() < kSeedListMax) collect_->push_back(e);
      return;
    }
    ++cnt_.socp_evaluated;
    for (int r = 0; r < s_.m; ++r)
      model_.contacts[static_cast<size_t>(s_.slot_contact[static_cast<size_t>(r)])] =
          s_.node_contact[static_cast<size_t>(tuple_[static_cast<size_t>(r)])];
    double worst = 0;
    int wl = -1;
    for (int j : order_) {
      ++cnt_.socp_solves;
      const SolveStatus st = solve_load(model_, s_.wrench[static_cast<size_t>(j)], s_.opt.eval, ws_, prob_, sol_);
      if (st != SolveStatus::kOptimal) { ++cnt_.infeasible; return; }
      const double v = sol_.value;
      if (wl < 0 || v > worst || (v == worst && j < wl)) { worst = v; wl = j; }
      if (s_.opt.use_incumbent && v > thrp_) { ++cnt_.stopped_by_incumbent; return; }
    }
    Entry e;
    e.value = worst;
    e.worst = wl;
    e.tuple = tuple_;
    top_.insert(e);
    const double kth = top_.kth();
    if (std::isfinite(kth)) sh_.offer(kth);
    refresh_threshold();
  }

  const Setup& s_;
  Shared& sh_;
  ForceSolverWorkspace ws_;
  ForceProblem prob_;
  ForceSolution sol_;
  GraspModel model_;
  TopK top_;
  ExhaustiveCounters cnt_;
  std::vector<const BoundContact*> bc_;
  std::vector<const double*> hrow_, crow_;
  std::vector<double> S_, R_, lb_, hbuf_, cbuf_;
  std::vector<int> order_;
  std::array<int, kExhaustiveMaxContacts> tuple_{};
  std::array<size_t, kExhaustiveMaxContacts> pos_{};
  int killer_ = 0;
  int limit_ = std::numeric_limits<int>::max();
  double thr_ = -1, thrp_ = kInf;
  std::vector<Entry>* collect_ = nullptr;
};

void add_counters(ExhaustiveCounters& a, const ExhaustiveCounters& b) {
  a.subsets_enumerated += b.subsets_enumerated;
  a.rejected_by_bound += b.rejected_by_bound;
  a.rejected_by_dual += b.rejected_by_dual;
  a.socp_evaluated += b.socp_evaluated;
  a.stopped_by_incumbent += b.stopped_by_incumbent;
  a.infeasible += b.infeasible;
  a.socp_solves += b.socp_solves;
}

Setup make_setup(const SynthesisProblem& p, const SurfaceNodes& nodes, const ExhaustiveOptions& opt) {
  check_synthesis_problem(p);
  if (p.k > kExhaustiveMaxContacts)
    throw std::invalid_argument("exhaustive search: k = " + std::to_string(p.k) + ", at most " +
                                std::to_string(kExhaustiveMaxContacts) + " contacts");
  if (opt.keep_best < 1) throw std::invalid_argument("exhaustive search: keep_best must be >= 1");
  if (nodes.points.empty()) throw std::invalid_argument("exhaustive search: no surface nodes");
  Setup s;
  s.p = &p;
  s.nodes = &nodes;
  s.opt = opt;
  s.opt.eval.compute_margin = false;
  s.k = p.k;
  s.N = static_cast<int>(nodes.points.size());
  s.L = static_cast<int>(p.loads.size());
  s.crit = p.criterion;
  s.min_d2 = p.min_distance_m * p.min_distance_m;
  {
    const std::shared_ptr<const Surface> surf = object_surface(p.object);
    const Superquadric* sq = surf->superquadric();
    s.scale_m = sq ? sq->semi_axes_m.maxCoeff() : surf->extent_m();
  }
  for (const LoadCase& l : p.loads) { s.loads.push_back(load_data(l.w_B)); s.wrench.push_back(l.w_B); }

  s.node_contact = make_grasp_model(p, nodes.points).contacts;
  const size_t N = static_cast<size_t>(s.N), L = static_cast<size_t>(s.L);
  s.H.resize(N * L);
  if (s.crit == Criterion::kL2) s.C2.resize(N * L);
  for (size_t i = 0; i < N; ++i) {
    s.node_bc.push_back(bound_contact(s.node_contact[i]));
    const BoundContact& b = s.node_bc.back();
    for (size_t j = 0; j < L; ++j) {
      s.H[i * L + j] = s.loads[j].Fn > 0 ? std::max(0.0, cone_support(b.n, b.mu, s.loads[j].d)) : 0.0;
      if (!s.C2.empty()) s.C2[i * L + j] = s.loads[j].Fn > 0 ? cone_cosine(b.n, b.mu, s.loads[j].d) : 0.0;
    }
  }
  const std::vector<SurfacePoint> fpts = fixed_points(p);
  const std::vector<GraspContact> fcon = make_grasp_model(p, fpts).contacts;
  s.stage1_init.assign(L, 0.0);
  for (size_t f = 0; f < p.fixed.size(); ++f) {
    FixedData fd;
    fd.index = p.fixed[f].index;
    fd.sp = fpts[f];
    fd.contact = fcon[f];
    fd.bc = bound_contact(fcon[f]);
    s.fixed.push_back(fd);
    for (size_t j = 0; j < L; ++j) {
      const double h = s.loads[j].Fn > 0 ? std::max(0.0, cone_support(fd.bc.n, fd.bc.mu, s.loads[j].d)) : 0.0;
      s.fixedH.push_back(h);
      const double c = s.loads[j].Fn > 0 ? cone_cosine(fd.bc.n, fd.bc.mu, s.loads[j].d) : 0.0;
      if (s.crit == Criterion::kL2) s.fixedC2.push_back(c);
      s.stage1_init[j] = s.crit == Criterion::kLinf ? s.stage1_init[j] + h : std::max(s.stage1_init[j], c);
    }
  }
  s.slot_contact = free_slots(p);
  s.m = static_cast<int>(s.slot_contact.size());
  const auto allowed = allowed_masks(p, nodes, s.slot_contact, fpts);
  for (int r = 0; r < s.m; ++r) {
    std::vector<int> c;
    for (int i = 0; i < s.N; ++i) if (allowed[static_cast<size_t>(r)][static_cast<size_t>(i)]) c.push_back(i);
    s.cand.push_back(c);
  }
  // Interchangeable slots (equal candidate lists) form a class: increasing node indices.
  s.prev_same.assign(static_cast<size_t>(s.m), -1);
  std::vector<int> cls(static_cast<size_t>(s.m), -1);
  for (int r = 0; r < s.m; ++r) {
    for (int q = r - 1; q >= 0; --q)
      if (s.cand[static_cast<size_t>(q)] == s.cand[static_cast<size_t>(r)]) {
        s.prev_same[static_cast<size_t>(r)] = q;
        cls[static_cast<size_t>(r)] = cls[static_cast<size_t>(q)];
        break;
      }
    if (cls[static_cast<size_t>(r)] < 0) {
      cls[static_cast<size_t>(r)] = static_cast<int>(s.class_slots.size());
      s.class_slots.emplace_back();
    }
    s.class_slots[static_cast<size_t>(cls[static_cast<size_t>(r)])].push_back(r);
  }
  s.single_class = s.class_slots.size() <= 1;
  s.need_distinct = !s.single_class;
  s.group = opt.use_symmetry ? symmetries_of(p, nodes, allowed) : std::vector<int>{0};
  s.orbit_min.assign(N, 1);
  if (s.group.size() > 1)
    for (size_t i = 0; i < N; ++i)
      for (int g : s.group)
        if (nodes.image[i][static_cast<size_t>(g)] < static_cast<int>(i)) s.orbit_min[i] = 0;
  return s;
}

ExhaustiveGrasp to_grasp(const Setup& s, const Entry& e) {
  ExhaustiveGrasp g;
  g.node.assign(static_cast<size_t>(s.k), -1);
  g.points.resize(static_cast<size_t>(s.k));
  for (const FixedData& f : s.fixed) g.points[static_cast<size_t>(f.index)] = f.sp;
  for (int r = 0; r < s.m; ++r) {
    const size_t c = static_cast<size_t>(s.slot_contact[static_cast<size_t>(r)]);
    g.node[c] = e.tuple[static_cast<size_t>(r)];
    g.points[c] = s.nodes->points[static_cast<size_t>(e.tuple[static_cast<size_t>(r)])];
  }
  g.quality = e.value;
  g.worst_load = e.worst;
  return g;
}

// Seeding (header): best-first over the subsets of the first n0 nodes.
double seed_threshold(const Setup& s, ExhaustiveCounters& cnt) {
  if (!s.opt.seed_incumbent || !s.opt.use_bound || s.m < 1) return kInf;
  int n0 = 0;
  for (int n = s.m; n <= s.N / 3; ++n)
    if (binomial(n, s.m) <= kSeedSubsetsTarget) n0 = n;
  if (n0 < s.m + 2) return kInf;
  if (s.nodes->symmetric && !s.nodes->orbit_start.empty())  // round up to an orbit boundary
    for (int b : s.nodes->orbit_start) if (b >= n0) { n0 = b; break; }
  Shared local;
  Worker w(s, local);
  std::vector<Entry> list;
  w.set_collect(&list);
  for (size_t pos = 0; pos < s.cand[0].size() && s.cand[0][pos] < n0; ++pos) w.run_outer(pos, n0);
  w.set_collect(nullptr);
  std::sort(list.begin(), list.end(), EntryLess{s.m});
  for (const Entry& e : list) {
    w.refresh_threshold();
    const double thr = w.top().kth();
    if (std::isfinite(thr) && e.value > thr * (1.0 + kPruneSlack)) break;
    w.evaluate(e.tuple);
  }
  cnt.seed_subsets = list.size();
  cnt.seed_socp_evaluated = w.counters().socp_evaluated;
  cnt.socp_solves += w.counters().socp_solves;
  return w.top().kth();
}

struct PassResult {
  std::vector<Entry> entries;
  ExhaustiveCounters counters;
};

// One enumeration over the nodes < limit, threads over the first slot's positions.
// progress_options: draw the progress bar (main pass) unless quiet; null: no bar.
PassResult run_pass(const Setup& s, Shared& shared, int limit, int nthreads, const ExhaustiveOptions* progress_options) {
  const std::vector<int>& c0 = s.cand[0];
  const size_t outer = static_cast<size_t>(std::lower_bound(c0.begin(), c0.end(), limit) - c0.begin());
  // Progress weight of an outer position: the number of subsets below it (one class) or 1.
  std::vector<std::uint64_t> weight(outer, 1);
  if (s.single_class)
    for (size_t pos = 0; pos < outer; ++pos)
      weight[pos] = static_cast<std::uint64_t>(std::max(1.0, binomial(static_cast<int>(outer - 1 - pos), s.m - 1)));
  ProgressBar bar(progress_options ? progress_options->progress_label : "exhaustive", std::accumulate(weight.begin(), weight.end(), std::uint64_t{0}),
                  progress_options && !progress_options->quiet);
  std::atomic<size_t> next{0};
  std::vector<std::unique_ptr<Worker>> workers;
  for (int t = 0; t < nthreads; ++t) workers.push_back(std::make_unique<Worker>(s, shared));
  auto run = [&](Worker& w) {
    for (size_t pos; (pos = next.fetch_add(1)) < outer;) {
      w.run_outer(pos, limit);
      bar.add(weight[pos]);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < nthreads; ++t) pool.emplace_back(run, std::ref(*workers[static_cast<size_t>(t)]));
  run(*workers[0]);
  for (auto& th : pool) th.join();
  bar.finish();
  PassResult r;
  for (auto& w : workers) {
    add_counters(r.counters, w->counters());
    r.entries.insert(r.entries.end(), w->top().v.begin(), w->top().v.end());
  }
  return r;
}

}  // namespace

double grasp_lower_bound_N(const std::vector<GraspContact>& contacts, const Vector6d& w_B, Criterion criterion,
                           bool refine) {
  const int k = static_cast<int>(contacts.size());
  if (k < 1 || k > kExhaustiveMaxContacts) throw std::invalid_argument("grasp_lower_bound_N: give 1..8 contacts");
  std::vector<BoundContact> bc;
  for (const auto& c : contacts) bc.push_back(bound_contact(c));
  std::vector<const BoundContact*> ptr;
  double scale = 0;
  for (const auto& b : bc) { ptr.push_back(&b); scale = std::max(scale, b.p.norm()); }
  scale = std::max(scale, 1e-6);
  const LoadData L = load_data(w_B);
  std::vector<double> h(static_cast<size_t>(k), 0.0), c2(static_cast<size_t>(k), 0.0);
  for (int i = 0; i < k; ++i)
    if (L.Fn > 0) {
      h[static_cast<size_t>(i)] = std::max(0.0, cone_support(bc[static_cast<size_t>(i)].n, bc[static_cast<size_t>(i)].mu, L.d));
      c2[static_cast<size_t>(i)] = cone_cosine(bc[static_cast<size_t>(i)].n, bc[static_cast<size_t>(i)].mu, L.d);
    }
  const LineGeom line = line_geometry(ptr.data(), k, scale);
  double lb = load_bound(ptr.data(), k, L, h.data(), c2.data(), criterion, line, scale);
  if (refine && criterion == Criterion::kLinf && lb < kInf) {
    bool torque = true;
    for (const auto& b : bc) torque = torque && b.point;
    lb = std::max(lb, refined_bound(ptr.data(), k, L, line, scale, torque, kInf, 200));
  }
  return lb;
}

std::vector<int> problem_symmetries(const SynthesisProblem& p, const SurfaceNodes& nodes) {
  const std::vector<int> slots = free_slots(p);
  return symmetries_of(p, nodes, allowed_masks(p, nodes, slots, fixed_points(p)));
}

ExhaustiveResult exhaustive_search(const SynthesisProblem& problem, const ExhaustiveOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  check_synthesis_problem(problem);
  SurfaceNodes nodes = sample_surface(*object_surface(problem.object), options.n_nodes, options.use_symmetry);
  ExhaustiveResult r = exhaustive_search(problem, nodes, options);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

ExhaustiveResult exhaustive_search(const SynthesisProblem& problem, const SurfaceNodes& nodes,
                                   const ExhaustiveOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const Setup s = make_setup(problem, nodes, options);
  ExhaustiveResult res;
  res.nodes = nodes;
  res.symmetry_group = s.group;
  double total = 1;
  for (const auto& c : s.class_slots) total *= binomial(s.N, static_cast<int>(c.size()));
  res.counters.subsets_total = total;

  std::vector<Entry> merged;
  if (s.m == 0) {  // every contact fixed: one grasp
    Shared sh;
    Worker w(s, sh);
    w.evaluate({});
    add_counters(res.counters, w.counters());
    res.counters.subsets_enumerated = 1;
    merged = w.top().v;
  } else {
    Shared shared;
    shared.thr.store(seed_threshold(s, res.counters));
    int nthreads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
    nthreads = std::max(1, std::min<int>(nthreads, static_cast<int>(std::max<size_t>(s.cand[0].size(), 1))));
    res.threads = nthreads;
    // Cascade (header, seeding): prefixes of 3x the nodes each, with the incumbent so far.
    if (options.seed_incumbent && options.use_bound) {
      int limit = std::max(s.m + 2, static_cast<int>(std::cbrt(kSeedSubsetsTarget * 6.0)));
      while ((limit *= 3) < (2 * s.N) / 3) {
        if (s.nodes->symmetric && !s.nodes->orbit_start.empty())
          for (int b : s.nodes->orbit_start) if (b >= limit) { limit = b; break; }
        const PassResult pr = run_pass(s, shared, limit, nthreads, nullptr);
        res.counters.seed_subsets += pr.counters.subsets_enumerated;
        res.counters.seed_socp_evaluated += pr.counters.socp_evaluated;
        res.counters.socp_solves += pr.counters.socp_solves;
      }
    }
    const PassResult pr = run_pass(s, shared, std::numeric_limits<int>::max(), nthreads, &options);
    add_counters(res.counters, pr.counters);
    merged = pr.entries;
  }
  std::sort(merged.begin(), merged.end(), EntryLess{s.m});
  if (merged.size() > static_cast<size_t>(options.keep_best)) merged.resize(static_cast<size_t>(options.keep_best));
  for (const Entry& e : merged) res.best.push_back(to_grasp(s, e));
  res.feasible = !res.best.empty();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace softgrasp

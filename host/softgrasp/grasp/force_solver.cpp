// Dedicated force-distribution solver (force_solver.hpp): a structure-exploiting primal-dual
// interior-point method for the small second-order-cone programs of force_problem.hpp.
//
// ---------------------------------------------------------------------------------------------
// 1. Cone program (standard form of ECOS, Domahidi, Chu & Boyd, ECC 2013)
//      minimise c^T x   s.t.   A x = b,   G x + s = h,   s in K = R+^l x Q^{q_1} x ... x Q^{q_N}
//    dual: maximise -b^T y - h^T z  s.t.  A^T y + G^T z + c = 0,  z in K (K is self-dual).
//    Variables: per contact i a block x_i = (fn, ft, fo[, m][, s_i]) of fixed size D in {3,4,5}
//    (absent entries of a smaller contact are "pinned": no constraints, fixed at 0), plus one
//    global variable g (the linf epigraph t, the max-scale s, or a pinned dummy for l2).
//      friction      (mu fn, ft, fo) in Q^3                         (mu > 0)
//                    fn >= 0 and ft = fo = 0 (pinned)               (mu = 0: exact, no tiny cone)
//      torsion       mu_t fn - m >= 0,  mu_t fn + m >= 0            (mu_t > 0, else m pinned)
//      damage        fn_max - fn >= 0                               (fn_max finite)
//      linf          t - fn >= 0, objective t
//      l2            (s_i, fn, ft, fo) in Q^4 (mu = 0: s_i - fn >= 0), objective sum s_i
//      max-scale     sum G_i x_i + s w = 0, s >= 0, objective -s  (unbounded -> dual certificate)
//      equilibrium   sum G_i x_i = -w  (6 rows)
//    Scaling: torque rows and m are divided by L = max |p_i| (so all rows are in force units),
//    forces by sx = ||(F, T/L)||_inf (the load) or, for max-scale, by the largest finite fn_max.
//
// 2. Algorithm: ECOS's homogeneous self-dual embedding (HSDE; Ye, Todd & Mizuno 1994; Andersen,
//    Roos & Terlaky 2003) with Nesterov-Todd scaling and Mehrotra's predictor-corrector, exactly
//    the iteration of ECOS's paper (sec. 4) / Vandenberghe's CVXOPT notes (sec. 7):
//      residuals  rx = A^T y + G^T z + c tau,  ry = A x - b tau,  rz = G x + s - h tau,
//                 rtau = kappa + c^T x + b^T y + h^T z
//      Newton system, per search direction (sigma = 0 affine, sigma = (1 - alpha_aff)^3 combined)
//        [0 A^T G^T ] [dx]   [ c]        [-(1-sigma) rx                  ]
//        [A  0   0  ] [dy] + [-b] dtau = [-(1-sigma) ry                  ]
//        [G  0  -W^2] [dz]   [-h]        [-(1-sigma) rz - W (lambda \ ds)]
//        c^T dx + b^T dy + h^T dz - (kappa/tau) dtau = -(1-sigma) rtau - dk/tau
//      with lambda = W z = W^{-1} s, ds = -lambda o lambda + sigma mu e - (W^{-1}ds_a) o (W dz_a),
//      dk = -tau kappa + sigma mu - dtau_a dkappa_a. The system is solved as ECOS does: one KKT
//      solve with right-hand side (-c, b, h) per iteration (shared by both directions) plus one
//      per direction, then dtau from the last row. Step 0.98 of the distance to the boundary,
//      computed in the NT-scaled space where the iterate is lambda (well centred).
//    Why HSDE: infeasible loads (the common case in grasp synthesis) end with a Farkas
//    certificate y, z (A^T y + G^T z = 0, z in K, b^T y + h^T z < 0) after a normal number of
//    iterations, and unbounded max-scale problems with a primal ray (A x = 0, G x in -K,
//    c^T x < 0), with no big-M and no phase I.
//    Termination (ECOS-like, internal units, x_hat = x/tau etc.):
//      optimal    ||ry||/tau <= tol_feas max(1, ||b|| + ||x_hat||), likewise rz and rx, and
//                 max(s^T z, |pcost - dcost|)/tau^2 <= tol_gap max(1, |pcost|)
//      infeasible kappa > tau, q = -(b^T y + h^T z) with q / M > tol_gap and
//                 ||A^T y + G^T z|| / M <= tol_feas, M = max(1, ||y|| + ||z||)   (ECOS's test:
//                 relative to the certificate's size, which grows as the load nears feasibility)
//      unbounded  kappa > tau, -c^T x / M' > tol_gap, max(||A x||, ||G x + s||) / M' <= tol_feas,
//                 M' = max(1, ||x|| + ||s||)
//    If the iteration stalls or runs out of iterations, a point satisfying the tolerances x 1e3
//    is accepted as optimal ("reduced accuracy", as ECOS's _INACC exits); else kMaxIterations.
//
// 3. Linear algebra (the cost): with W^2 block diagonal, eliminating dz gives
//        [H  A^T] [dx]   [rx + G^T W^-2 rz]        H = G^T W^{-2} G,   dz = W^{-2} (G dx - rz)
//        [A  0  ] [dy] = [ry              ]
//    H is block-arrow: a D x D block per contact plus the coupling of every block with g
//    (only the linf rows t - fn_i couple them). H is never formed: W^{-2} of an active cone
//    has condition ~1/mu^2, which destroyed the last digits of the directions at mu ~ 1e-9 in
//    our first version. Instead ("square-root" normal equations) each block's rows of W^{-1} G
//    are reduced by a small Householder QR (fixed size D, templates), H_i = R_i^T R_i; the
//    blocks are eliminated onto (dg, dy), g with its positive pivot (a sum of squares, no
//    cancellation), and the remaining 6 x 6 matrix S = sum (A_i R_i^{-1})(A_i R_i^{-1})^T plus
//    a rank-one term is Cholesky-factored. W^{-1} is only applied as an operator. Once
//    mu / tau^2 < 1e-5 the affine and the combined solve get one step of iterative refinement
//    on the unreduced KKT system (the shared solve with (-c, b, h) does not: it only enters
//    through dtau, and refining it changed no iteration count; -3.4% instructions), and the
//    slack step ds is taken from the linearised equation G dx + ds - h dtau =
//    -(1 - sigma) rz (not as W (W^{-1} ds), whose rounding left rz stuck at ~1e-9). Cost per
//    iteration is O(k D^2 (D + 6) + 6^3) with no heap allocation.
//    Rank-deficient equilibrium rows (e.g. all contacts on a line: the torque about the line
//    cannot be produced) would make S singular. A presolve tests sum A_i A_i^T with a Cholesky
//    and, when a pivot is below 1e-11 of the largest, eigen-decomposes it: if the load has a
//    component (> 1e-8 relative) in the unreachable directions the problem is infeasible with
//    the certificate y = that component (A^T y = 0, b^T y != 0) and no iteration at all
//    (for max-scale: the optimal scale is 0); otherwise the equations are rotated onto the
//    reachable directions and the unreachable rows dropped.
//
// 4. Warm start (settings.warm_start) is a documented no-op (accepted and ignored): the HSDE
//    needs a well-centred interior start, and a previous optimum sits on the cone boundaries,
//    so reusing it is not a simple win; it was not attempted. The cold start costs two solves.
//
// 5. The workspace keeps the last primal and dual solution in physical units for kkt_report,
//    which recomputes the optimality conditions from the ForceProblem data alone.

#include "softgrasp/grasp/force_solver.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>
#include <utility>
#include <vector>

#include "softgrasp/grasp/socp_cone.hpp"

namespace softgrasp {
namespace force_detail {

constexpr int kMaxD = 5;  // fn, ft, fo, m, s
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

enum class Kind { kLinf, kL2, kMaxScale };

/// What a cone row means physically (to store its dual by name).
enum LinTag : int { kTagTorPlus, kTagTorMinus, kTagFnMax, kTagEpiLinf, kTagFnNonneg, kTagEpiL2Lin,
                    kNumLinTags, kTagScaleNonneg };
enum SocTag : int { kTagFriction, kTagEpiL2 };

/// One linear cone row: s_r = h_r - (g0 x[c0] + g1 x[c1]) >= 0 (c1 < 0: one entry).
struct LinRow {
  int blk;     ///< owning contact (-1: a row on the global variable only)
  int j0, j1;  ///< local indices in the block (D = the global variable, -1 absent)
  int c0, c1;  ///< flat column indices
  double g0, g1;
  double f;    ///< internal row = f * physical row / sx (dual scaling)
  int tag;
};

/// One second-order cone: s_{off+a} = -g[a] x[col[a]], a < q (h = 0), all in block blk.
struct SocCone {
  int blk, off, q;
  int j[socp::kMaxSocDim], col[socp::kMaxSocDim];
  double g[socp::kMaxSocDim];
  int tag;
};

struct Block {
  Eigen::Matrix<double, 6, kMaxD> A;      ///< equality columns (internal scaling, rotated)
  Eigen::Matrix<double, kMaxD, kMaxD> R;  ///< QR factor of W^{-1} G restricted to the block
  Eigen::Matrix<double, kMaxD, 1> rho;    ///< Q^T (W^{-1} G) column of the global variable
  Eigen::Matrix<double, 6, kMaxD> B;      ///< A_i R_i^{-1}
  Eigen::Matrix<double, kMaxD, 1> Rinv;   ///< 1 / diag(R_i)
  int lin_begin = 0, lin_end = 0, soc_begin = 0, soc_end = 0;
  unsigned pinned = 0;                    ///< bit j: local variable j absent
};

/// Physical solution and duals of one contact (report sign convention: constraint expressions
/// in K, multipliers z in K, stationarity c = A^T y + sum E^T z).
struct ContactStore {
  double x[kMaxD] = {0, 0, 0, 0, 0};  ///< fn, ft, fo, m, s_i
  double z_fric[3] = {0, 0, 0};
  double z_l2[4] = {0, 0, 0, 0};
  double z_lin[kNumLinTags] = {0, 0, 0, 0, 0, 0};
};

}  // namespace force_detail

using namespace force_detail;

struct ForceSolverWorkspace::Impl {
  int cap = 0;
  // --- problem in internal form
  Kind kind = Kind::kLinf;
  int k = 0, D = 3, n = 0, ig = 0, l = 0, nsoc = 0, m = 0, degree = 0, rank = 6;
  int idx_m = -1, idx_s = -1;
  bool rotated = false, g_active = true;
  Mat6 V = Mat6::Identity();
  double L = 1, sx = 1, sg = 1, rho_d = 1, c_g = 0;
  Vector6d b = Vector6d::Zero(), ag = Vector6d::Zero();
  std::vector<Block> blk;
  std::vector<LinRow> lin;
  std::vector<SocCone> soc;
  std::vector<double> c, h;
  std::vector<int> cnz, hnz;       ///< indices of the nonzeros of c and h (sparse dots)
  double nb = 0, nh = 0, nc = 0;   ///< ||b||_inf, ||h||_inf, ||c||_inf (constant per problem)
  // --- iterates
  std::vector<double> x, z, s, lam;
  Vector6d y = Vector6d::Zero();
  double tau = 1, kap = 1;
  // --- scaling
  std::vector<double> lw, ilw;  ///< linear cones: W = sqrt(s/z) and 1/W
  std::vector<socp::NtScaling> sw;
  // --- reduced KKT
  double hred = 1;
  Vector6d u = Vector6d::Zero();
  Mat6 SL = Mat6::Identity();
  Vector6d SLinv = Vector6d::Ones();  ///< 1 / diag(SL)
  // --- scratch
  std::vector<double> Rx, Rz, x1, z1, x2, z2, zs1, zs2, ex, ex2, ex3, cx, cx3, cz3, czs3, cz, czs, dx, dz, dsl, dzl, dsa, dza, rhs_x, rhs_z, tn, tn2, dvec;
  Vector6d Ry, y1, y2, dy, rhs_y;
  // --- stored solution (physical units)
  bool have_solution = false;
  Kind sol_kind = Kind::kLinf;
  std::vector<ContactStore> sol;
  double sol_g = 0, sol_z_scale = 0;
  Vector6d sol_y = Vector6d::Zero();

  void grow(int contacts) {
    if (contacts <= cap) return;
    cap = contacts;
    const std::size_t nc = std::size_t(kMaxD) * cap + 1;
    const std::size_t lc = 5 * std::size_t(cap) + 1;
    const std::size_t mc = lc + 7 * std::size_t(cap);
    blk.resize(cap);
    sol.resize(cap);
    lin.reserve(lc);
    cnz.reserve(nc);
    hnz.reserve(lc);
    soc.reserve(2 * std::size_t(cap));
    for (auto* v : {&c, &x, &ex, &ex2, &ex3, &cx, &cx3, &tn2, &Rx, &x1, &x2, &dx, &rhs_x, &tn}) v->assign(nc, 0.0);
    for (auto* v : {&h, &z, &s, &lam, &Rz, &z1, &z2, &zs1, &zs2, &cz, &czs, &cz3, &czs3, &dz, &dsl, &dzl, &dsa, &dza, &rhs_z, &dvec})
      v->assign(mc, 0.0);
    lw.assign(lc, 1.0);
    ilw.assign(lc, 1.0);
    sw.assign(2 * std::size_t(cap), socp::NtScaling{});
  }
};

ForceSolverWorkspace::ForceSolverWorkspace(int max_contacts) : impl_(std::make_unique<Impl>()) {
  impl_->grow(std::max(1, max_contacts));
}
ForceSolverWorkspace::~ForceSolverWorkspace() = default;
ForceSolverWorkspace::ForceSolverWorkspace(ForceSolverWorkspace&&) noexcept = default;
ForceSolverWorkspace& ForceSolverWorkspace::operator=(ForceSolverWorkspace&&) noexcept = default;

namespace {

using Impl = ForceSolverWorkspace::Impl;

// ----------------------------------------------------------------------------- validation

bool finite3(const Eigen::Vector3d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

bool valid_problem(const ForceProblem& p) {
  if (p.contacts.empty()) return false;
  for (int i = 0; i < 6; ++i)
    if (!std::isfinite(p.w_B[i])) return false;
  constexpr double kUnitTol = 1e-6;
  for (const ContactFrame& cf : p.contacts) {
    if (!finite3(cf.p_B_m) || !finite3(cf.n_B) || !finite3(cf.t_B) || !finite3(cf.o_B)) return false;
    if (std::fabs(cf.n_B.norm() - 1) > kUnitTol || std::fabs(cf.t_B.norm() - 1) > kUnitTol ||
        std::fabs(cf.o_B.norm() - 1) > kUnitTol)
      return false;
    if (std::fabs(cf.n_B.dot(cf.t_B)) > kUnitTol || std::fabs(cf.n_B.dot(cf.o_B)) > kUnitTol ||
        std::fabs(cf.t_B.dot(cf.o_B)) > kUnitTol)
      return false;
    if (!std::isfinite(cf.mu) || !(cf.mu >= 0)) return false;
    if (!std::isfinite(cf.mu_torsion_m) || !(cf.mu_torsion_m >= 0)) return false;
    if (std::isnan(cf.fn_max_N) || !(cf.fn_max_N > 0)) return false;
  }
  return true;
}

// ----------------------------------------------------------------------------- small Cholesky

/// In-place Cholesky of the leading N x N block of M (lower triangle used). A pivot that falls
/// below 1e-14 of its diagonal (rounding in a nearly singular block) is replaced by that
/// floor: the dynamic regularisation of ECOS; returns false only for non-positive/NaN data.
template <int N, class Mat>
bool chol_inplace(Mat& M) {
#pragma GCC unroll 8
  for (int j = 0; j < N; ++j) {
    const double diag = M(j, j);
    if (!(diag > 0) || !std::isfinite(diag)) return false;
    double d = diag;
    for (int q = 0; q < j; ++q) d -= M(j, q) * M(j, q);
    const double floor = 1e-14 * diag;
    if (!(d > floor)) d = floor;
    const double ljj = std::sqrt(d);
    M(j, j) = ljj;
    const double inv = 1.0 / ljj;
#pragma GCC unroll 8
    for (int i = j + 1; i < N; ++i) {
      double v = M(i, j);
      for (int q = 0; q < j; ++q) v -= M(i, q) * M(j, q);
      M(i, j) = v * inv;
    }
  }
  return true;
}

// ----------------------------------------------------------------------------- model building

/// Builds the internal cone program. Assumes a valid problem.
void build(Impl& w, const ForceProblem& P, Kind kind) {
  const int k = static_cast<int>(P.contacts.size());
  w.grow(k);
  w.kind = kind;
  w.k = k;
  bool any_soft = false;
  for (const ContactFrame& cf : P.contacts) any_soft |= cf.mu_torsion_m > 0;
  const bool l2 = kind == Kind::kL2;
  w.D = 3 + (any_soft ? 1 : 0) + (l2 ? 1 : 0);
  w.idx_m = any_soft ? 3 : -1;
  w.idx_s = l2 ? (any_soft ? 4 : 3) : -1;
  const int D = w.D;
  w.n = k * D + 1;
  w.ig = k * D;

  double L = 0;
  for (const ContactFrame& cf : P.contacts) L = std::max(L, cf.p_B_m.norm());
  if (!(L > 1e-12)) L = 1;
  w.L = L;
  Vector6d Dw;
  Dw << P.w_B.head<3>(), P.w_B.tail<3>() / L;
  const double wn = Dw.cwiseAbs().maxCoeff();
  if (kind == Kind::kMaxScale) {
    double fmax = 0;
    for (const ContactFrame& cf : P.contacts)
      if (std::isfinite(cf.fn_max_N)) fmax = std::max(fmax, cf.fn_max_N);
    w.sx = fmax > 0 ? fmax : 1;
    w.sg = w.sx / wn;  // wn > 0 here (zero load handled by the caller)
    w.rho_d = 1 / wn;
    w.g_active = true;
    w.c_g = -1;
    w.ag = Dw / wn;
    w.b.setZero();
  } else {
    w.sx = wn > 0 ? wn : 1;
    w.sg = w.sx;
    w.rho_d = 1;
    w.g_active = kind == Kind::kLinf;
    w.c_g = kind == Kind::kLinf ? 1 : 0;
    w.ag.setZero();
    w.b = -Dw / w.sx;
  }
  const double isx = 1 / w.sx;

  std::fill(w.c.begin(), w.c.begin() + w.n, 0.0);
  w.c[w.ig] = w.c_g;
  w.lin.clear();
  w.soc.clear();

  auto add_lin = [&](int i, int j0, double g0, int j1, double g1, double hval, double f, int tag) {
    LinRow r;
    r.blk = i;
    r.j0 = j0;
    r.j1 = j1;
    r.c0 = i >= 0 ? (j0 == D ? w.ig : i * D + j0) : w.ig;
    r.c1 = j1 < 0 ? -1 : (j1 == D ? w.ig : i * D + j1);
    r.g0 = g0;
    r.g1 = g1;
    r.f = f;
    r.tag = tag;
    w.h[w.lin.size()] = hval;
    w.lin.push_back(r);
  };

  for (int i = 0; i < k; ++i) {
    const ContactFrame& cf = P.contacts[i];
    Block& B = w.blk[i];
    B.A.setZero();
    B.A.block<3, 1>(0, 0) = cf.n_B;
    B.A.block<3, 1>(3, 0) = cf.p_B_m.cross(cf.n_B) / L;
    B.A.block<3, 1>(0, 1) = cf.t_B;
    B.A.block<3, 1>(3, 1) = cf.p_B_m.cross(cf.t_B) / L;
    B.A.block<3, 1>(0, 2) = cf.o_B;
    B.A.block<3, 1>(3, 2) = cf.p_B_m.cross(cf.o_B) / L;
    B.pinned = 0;
    if (cf.mu == 0) B.pinned |= (1u << 1) | (1u << 2);
    if (w.idx_m >= 0) {
      if (cf.mu_torsion_m > 0)
        B.A.block<3, 1>(3, w.idx_m) = cf.n_B;  // torque m n, divided by L, with m' = m / L
      else
        B.pinned |= 1u << w.idx_m;
    }
    if (cf.mu == 0) {
      B.A.col(1).setZero();
      B.A.col(2).setZero();
    }
    if (l2) w.c[i * D + w.idx_s] = 1;

    B.lin_begin = static_cast<int>(w.lin.size());
    if (cf.mu == 0) add_lin(i, 0, -1, -1, 0, 0, 1, kTagFnNonneg);
    if (cf.mu_torsion_m > 0) {
      const double mt = cf.mu_torsion_m / L;
      add_lin(i, 0, -mt, w.idx_m, 1, 0, 1 / L, kTagTorPlus);
      add_lin(i, 0, -mt, w.idx_m, -1, 0, 1 / L, kTagTorMinus);
    }
    if (std::isfinite(cf.fn_max_N)) add_lin(i, 0, 1, -1, 0, cf.fn_max_N * isx, 1, kTagFnMax);
    if (kind == Kind::kLinf) add_lin(i, 0, 1, D, -1, 0, 1, kTagEpiLinf);
    if (l2 && cf.mu == 0) add_lin(i, w.idx_s, -1, 0, 1, 0, 1, kTagEpiL2Lin);
    B.lin_end = static_cast<int>(w.lin.size());
  }
  // The max-scale variable s >= 0: internal row = (sx / sg) * physical row / sx.
  if (kind == Kind::kMaxScale) add_lin(-1, D, -1, -1, 0, 0, w.sx / w.sg, kTagScaleNonneg);
  w.l = static_cast<int>(w.lin.size());

  int off = w.l;
  for (int i = 0; i < k; ++i) {
    const ContactFrame& cf = P.contacts[i];
    Block& B = w.blk[i];
    B.soc_begin = static_cast<int>(w.soc.size());
    if (cf.mu > 0) {
      SocCone sc{};
      sc.blk = i;
      sc.off = off;
      sc.q = 3;
      sc.tag = kTagFriction;
      const int js[3] = {0, 1, 2};
      const double gs[3] = {-cf.mu, -1, -1};
      for (int a = 0; a < 3; ++a) sc.j[a] = js[a], sc.col[a] = i * D + js[a], sc.g[a] = gs[a];
      w.soc.push_back(sc);
      off += 3;
      if (l2) {
        SocCone e{};
        e.blk = i;
        e.off = off;
        e.q = 4;
        e.tag = kTagEpiL2;
        const int je[4] = {w.idx_s, 0, 1, 2};
        for (int a = 0; a < 4; ++a) e.j[a] = je[a], e.col[a] = i * D + je[a], e.g[a] = -1;
        w.soc.push_back(e);
        off += 4;
      }
    }
    B.soc_end = static_cast<int>(w.soc.size());
  }
  w.nsoc = static_cast<int>(w.soc.size());
  w.m = off;
  std::fill(w.h.begin() + w.l, w.h.begin() + w.m, 0.0);
  w.degree = w.l + w.nsoc;
  w.rank = 6;
  w.rotated = false;
  w.cnz.clear();
  w.hnz.clear();
  w.nc = w.nh = 0;
  for (int j = 0; j < w.n; ++j)
    if (w.c[j] != 0) w.cnz.push_back(j), w.nc = std::max(w.nc, std::fabs(w.c[j]));
  for (int r = 0; r < w.m; ++r)
    if (w.h[r] != 0) w.hnz.push_back(r), w.nh = std::max(w.nh, std::fabs(w.h[r]));
}

/// Presolve of the equilibrium rows (see header comment, 3). Returns 0 when the problem goes on
/// to the interior-point method, 1 when the load has a component no contact force can produce
/// (y_cert = that direction, in rotated internal rows).
int presolve_rank(Impl& w, Vector6d& y_cert) {
  Mat6 M = Mat6::Zero();
  for (int i = 0; i < w.k; ++i) M.noalias() += w.blk[i].A * w.blk[i].A.transpose();
  Mat6 C = M;
  double dmax = 0;
  for (int j = 0; j < 6; ++j) dmax = std::max(dmax, M(j, j));
  bool degenerate = !(dmax > 0);
  if (!degenerate) {
    // Unpivoted Cholesky with a relative pivot test: a tiny pivot flags near rank deficiency.
    for (int j = 0; j < 6 && !degenerate; ++j) {
      double d = C(j, j);
      for (int q = 0; q < j; ++q) d -= C(j, q) * C(j, q);
      if (!(d > 1e-11 * dmax)) {
        degenerate = true;
        break;
      }
      const double ljj = std::sqrt(d);
      C(j, j) = ljj;
      for (int i = j + 1; i < 6; ++i) {
        double v = C(i, j);
        for (int q = 0; q < j; ++q) v -= C(i, q) * C(j, q);
        C(i, j) = v / ljj;
      }
    }
  }
  if (!degenerate) return 0;

  Eigen::SelfAdjointEigenSolver<Mat6> es(M);
  const Vector6d ev = es.eigenvalues();  // ascending
  const double lmax = std::max(ev[5], 0.0);
  int r0 = 0;
  while (r0 < 6 && !(ev[r0] > 1e-11 * lmax)) ++r0;
  if (r0 == 0) return 0;  // eigenvalues say full rank after all
  // Reachable directions first, unreachable last.
  Mat6 V;
  V.leftCols(6 - r0) = es.eigenvectors().rightCols(6 - r0);
  V.rightCols(r0) = es.eigenvectors().leftCols(r0);
  const Vector6d& v = w.kind == Kind::kMaxScale ? w.ag : w.b;
  const Vector6d vr = V.transpose() * v;
  const double vn = v.cwiseAbs().maxCoeff();
  w.V = V;
  w.rotated = true;
  w.rank = 6 - r0;
  if (vr.tail(r0).cwiseAbs().maxCoeff() > 1e-8 * std::max(vn, 1e-300)) {
    y_cert.setZero();
    y_cert.tail(r0) = vr.tail(r0);
    return 1;
  }
  for (int i = 0; i < w.k; ++i) {
    Eigen::Matrix<double, 6, kMaxD> A = V.transpose() * w.blk[i].A;
    A.bottomRows(r0).setZero();
    w.blk[i].A = A;
  }
  w.b = V.transpose() * w.b;
  w.b.tail(r0).setZero();
  w.ag = V.transpose() * w.ag;
  w.ag.tail(r0).setZero();
  return 0;
}

// ----------------------------------------------------------------------------- KKT system
//
// Square-root normal equations. With M = W^{-1} G (cone rows scaled by W^{-1}), H = M^T M.
// Forming W^{-2} explicitly squares its condition number (~1/mu^2 for an active cone) and
// destroys the last digits of the search direction once mu < 1e-8; instead each block's rows
// [M_i | m_ig] (D local columns plus the global column) are reduced by Householder QR,
//   Q^T [M_i  m_ig] = [R_i  rho_i ; 0  gamma_i],
// so H_i = R_i^T R_i, e_i = R_i^T rho_i and the Schur complement of g is sum gamma_i^2 (no
// cancellation). With B_i = A_i R_i^{-1}: S = sum B_i B_i^T, q = sum B_i rho_i, and
//   hred = sum_i gamma_i^2 + (global rows),  u = a_g - q,  S' = S + u u^T / hred  (Cholesky).
// W^{-1} and W^{-2} are only ever applied as operators (socp_cone.hpp).
//
// Performance notes. Every vector pass below is a loop over the linear rows (two scalars and
// two column indices each) followed by a loop over the second-order cones, whose dimension
// (3: friction, 4: l2 epigraph; build() makes no others) is made a compile-time constant by
// for_each_soc, so the per-cone work is unrolled fixed-size code (socp_cone.hpp's *_q<Q>).
// Passes that the textbook writes separately are fused where they read the same data:
// W^{-2} rz is applied and scattered through G^T in one pass, G dx - rz, W^{-1} and W^{-2}
// in another, the residuals and all norms of the termination test in one, and the
// corrector's ds, lambda \ ds and W (lambda \ ds) in one. Dots with c and h use their
// nonzero lists (c has 1 or k nonzeros, h only the damage-limit rows). The shared and the
// affine solve of an iteration go through one call of solve_kkt_n (two right-hand sides).
// None of this changes the arithmetic of a single solve (same operations, same order), so
// iterates and iteration counts are those of the unfused code up to the last bit, except for
// the NT scaling (reciprocals instead of divisions, socp_cone.hpp).

/// Calls f(std::integral_constant<int, Q>{}, cidx, cone) for the cones [begin, end) with the
/// cone dimension Q known at compile time.
template <class F>
inline void for_each_soc(const Impl& w, int begin, int end, F&& f) {
  for (int cidx = begin; cidx < end; ++cidx) {
    const SocCone& sc = w.soc[cidx];
    if (sc.q == 3)
      f(std::integral_constant<int, 3>{}, cidx, sc);
    else
      f(std::integral_constant<int, 4>{}, cidx, sc);
  }
}
template <class F>
inline void for_each_soc(const Impl& w, F&& f) {
  for_each_soc(w, 0, w.nsoc, std::forward<F>(f));
}

constexpr int kMaxBlockRows = 16;  // <= 5 linear + 3 + 4 cone rows + 3 pinned per contact
constexpr double kRefineBelowMu = 1e-5;  // refine the KKT solves once mu / tau^2 is below this

/// Householder QR of the leading nr x C block of M, in place (R in the upper triangle, the
/// reflected remainder below). NR: the row count at compile time (0: runtime nr).
template <int C, int NR, class Mat>
inline void block_qr(Mat& M, int nr_runtime) {
  const int nr = NR > 0 ? NR : nr_runtime;
  for (int j = 0; j < C && j < nr; ++j) {
    double nrm2 = 0;
    for (int r = j; r < nr; ++r) nrm2 += M(r, j) * M(r, j);
    const double nrm = std::sqrt(nrm2);
    if (nrm == 0) continue;
    const double alpha = M(j, j) > 0 ? -nrm : nrm;
    const double v0 = M(j, j) - alpha;
    const double beta = nrm2 - M(j, j) * M(j, j) + v0 * v0;  // ||v||^2
    M(j, j) = v0;
#pragma GCC unroll 8
    for (int cc = j + 1; cc < C; ++cc) {
      double sdot = 0;
      for (int r = j; r < nr; ++r) sdot += M(r, j) * M(r, cc);
      const double f = 2 * sdot / beta;
      for (int r = j; r < nr; ++r) M(r, cc) -= f * M(r, j);
    }
    M(j, j) = alpha;
  }
}

/// Factors the reduced KKT system for the current scaling (unit: W = I, for the start).
template <int D>
bool factor_kkt(Impl& w, bool unit) {
  constexpr int C = D + 1;
  Mat6 S = Mat6::Zero();
  Vector6d q = Vector6d::Zero();
  double hred = w.g_active ? 0 : 1;
  for (int i = 0; i < w.k; ++i) {
    Block& B = w.blk[i];
    Eigen::Matrix<double, kMaxBlockRows, C> M;
    int nr = 0;
    for (int j = 0; j < D; ++j)
      if (B.pinned & (1u << j)) {
        M.row(nr).setZero();
        M(nr++, j) = 1;
      }
    for (int r = B.lin_begin; r < B.lin_end; ++r) {
      const LinRow& lr = w.lin[r];
      const double iw = unit ? 1.0 : w.ilw[r];
      M.row(nr).setZero();
      M(nr, lr.j0) += iw * lr.g0;
      if (lr.j1 >= 0) M(nr, lr.j1) += iw * lr.g1;
      ++nr;
    }
    for_each_soc(w, B.soc_begin, B.soc_end, [&](auto qc, int cidx, const SocCone& sc) {
      constexpr int Q = decltype(qc)::value;
      // Column b of W^{-1} G_c is g_b W^{-1} e_b, placed in local column j_b.
      for (int a = 0; a < Q; ++a) M.row(nr + a).setZero();
      if (unit) {
        for (int bb = 0; bb < Q; ++bb) M(nr + bb, sc.j[bb]) += sc.g[bb];
      } else {
        double Mi[Q * Q];
        socp::soc_Winv_matrix_q<Q>(w.sw[cidx], Mi, Q);
        for (int bb = 0; bb < Q; ++bb)
          for (int a = 0; a < Q; ++a) M(nr + a, sc.j[bb]) += Mi[a * Q + bb] * sc.g[bb];
      }
      nr += Q;
    });
    // Householder QR of the nr x C matrix; the common row counts get unrolled loops.
    switch (nr) {
      case D + 2: block_qr<C, D + 2>(M, nr); break;  // linf, point contact, fn_max: 2 + 3
      case D + 3: block_qr<C, D + 3>(M, nr); break;
      case D + 4: block_qr<C, D + 4>(M, nr); break;
      default: block_qr<C, 0>(M, nr); break;
    }
    if (nr < D) return false;
    Eigen::Matrix<double, D, D> R = M.template topLeftCorner<D, D>().template triangularView<Eigen::Upper>();
    for (int j = 0; j < D; ++j) {
      if (!std::isfinite(R(j, j))) return false;
      // Dynamic regularisation of a vanishing pivot (only by rounding: H_i is positive definite).
      const double floor = 1e-150;
      if (std::fabs(R(j, j)) < floor) R(j, j) = floor;
    }
    double g2 = 0;
    for (int r = D; r < nr; ++r) g2 += M(r, D) * M(r, D);
    hred += g2;
    const Eigen::Matrix<double, D, 1> rho = M.template block<D, 1>(0, D);
    // B_i = A_i R^{-1}: B R = A, row by row (forward substitution with R^T).
    Eigen::Matrix<double, 6, D> Bi = B.A.template leftCols<D>();
    for (int j = 0; j < D; ++j) {
      for (int p = 0; p < j; ++p) Bi.col(j) -= R(p, j) * Bi.col(p);
      Bi.col(j) /= R(j, j);
    }
    S.noalias() += Bi * Bi.transpose();
    q.noalias() += Bi * rho;
    B.R.template topLeftCorner<D, D>() = R;
    for (int j = 0; j < D; ++j) B.Rinv[j] = 1 / R(j, j);
    B.rho.template head<D>() = rho;
    B.B.template leftCols<D>() = Bi;
  }
  for (int r = w.l - (w.kind == Kind::kMaxScale ? 1 : 0); r < w.l; ++r) {
    const double gw = w.lin[r].g0 / (unit ? 1.0 : w.lw[r]);
    hred += gw * gw;
  }
  if (!(hred > 0) || !std::isfinite(hred)) return false;
  w.hred = hred;
  w.u = w.ag - q;
  S.noalias() += w.u * w.u.transpose() / hred;
  for (int j = w.rank; j < 6; ++j) S(j, j) = 1;
  if (!chol_inplace<6>(S)) return false;
  w.SL = S;
  for (int j = 0; j < 6; ++j) w.SLinv[j] = 1 / S(j, j);
  return true;
}

/// One right-hand side (rx, ry, rz) of the KKT system and its solution (dx, dy, dz, dzs).
struct KktRhs {
  const double* rx;
  const Vector6d* ry;
  const double* rz;  ///< null: zero
  double* dx;
  Vector6d* dy;
  double* dz;
  double* dzs;
};

/// Solves [0 A^T G^T; A 0 0; G 0 -W^2] (dx, dy, dz) = (rx, ry, rz) with the factored system,
/// for NR right-hand sides at once (the shared and the affine solve of an iteration are
/// independent: one pass over the cones and blocks serves both, and each right-hand side gets
/// exactly the arithmetic of a single solve). Also returns dzs = W dz (the scaled step,
/// computed directly as W^{-1} (G dx - rz)).
template <int D, int NR>
void solve_kkt_n(Impl& w, bool unit, const KktRhs* P) {
  double* rh[NR];  // rx + G^T W^{-2} rz
  for (int k = 0; k < NR; ++k) {
    rh[k] = (k == 0 ? w.tn : w.tn2).data();
    std::copy(P[k].rx, P[k].rx + w.n, rh[k]);
  }
  // One pass: t = W^{-1} (W^{-1} rz), rh += G^T t.
  for (int r = 0; r < w.l; ++r) {
    const LinRow& lr = w.lin[r];
    const double iw = unit ? 1.0 : w.ilw[r];
    for (int k = 0; k < NR; ++k) {
      if (!P[k].rz) continue;
      const double t = P[k].rz[r] * iw * iw;
      rh[k][lr.c0] += lr.g0 * t;
      if (lr.c1 >= 0) rh[k][lr.c1] += lr.g1 * t;
    }
  }
  for_each_soc(w, [&](auto qc, int cidx, const SocCone& sc) {
    constexpr int Q = decltype(qc)::value;
    for (int k = 0; k < NR; ++k) {
      if (!P[k].rz) continue;
      const double* rz = P[k].rz + sc.off;
      double u[Q], t[Q];
      if (unit) {
        for (int a = 0; a < Q; ++a) t[a] = rz[a];
      } else {
        socp::soc_apply_Winv_q<Q>(w.sw[cidx], rz, u);
        socp::soc_apply_Winv_q<Q>(w.sw[cidx], u, t);
      }
      for (int a = 0; a < Q; ++a) rh[k][sc.col[a]] += sc.g[a] * t[a];
    }
  });
  // tau_i = R_i^{-T} rh_i; eliminate the blocks onto (dg, dy).
  double rho_g[NR];
  Vector6d rho_y[NR];
  for (int k = 0; k < NR; ++k) {
    rho_g[k] = rh[k][w.ig];
    rho_y[k] = *P[k].ry;
  }
  for (int i = 0; i < w.k; ++i) {
    const Block& B = w.blk[i];
    for (int k = 0; k < NR; ++k) {
      double* ti = P[k].dx + i * D;
      const double* ri = rh[k] + i * D;
#pragma GCC unroll 8
      for (int j = 0; j < D; ++j) {
        double v = ri[j];
        for (int p = 0; p < j; ++p) v -= B.R(p, j) * ti[p];
        ti[j] = v * B.Rinv[j];
      }
      const Eigen::Map<const Eigen::Matrix<double, D, 1>> tv(ti);
      rho_g[k] -= B.rho.template head<D>().dot(tv);
      rho_y[k].noalias() -= B.B.template leftCols<D>() * tv;
    }
  }
  // [hred u^T; u -S] (dg, dy) = (rho_g, rho_y)  ->  (S + u u^T / hred) dy = u rho_g / hred - rho_y.
  double dg[NR];
  for (int k = 0; k < NR; ++k) {
    Vector6d qv = w.u * (rho_g[k] / w.hred) - rho_y[k];
    for (int j = w.rank; j < 6; ++j) qv[j] = 0;
#pragma GCC unroll 8
    for (int i = 0; i < 6; ++i) {  // L L^T qv = qv with the stored reciprocal pivots
      double t = qv[i];
      for (int p = 0; p < i; ++p) t -= w.SL(i, p) * qv[p];
      qv[i] = t * w.SLinv[i];
    }
#pragma GCC unroll 8
    for (int i = 5; i >= 0; --i) {
      double t = qv[i];
      for (int p = i + 1; p < 6; ++p) t -= w.SL(p, i) * qv[p];
      qv[i] = t * w.SLinv[i];
    }
    *P[k].dy = qv;
    dg[k] = w.g_active ? (rho_g[k] - w.u.dot(qv)) / w.hred : 0.0;
  }
  // dx_i = R_i^{-1} (tau_i - rho_i dg - B_i^T dy); pinned variables are exactly zero (the QR
  // mixes their rows by rounding only).
  for (int i = 0; i < w.k; ++i) {
    const Block& B = w.blk[i];
    for (int k = 0; k < NR; ++k) {
      double* ti = P[k].dx + i * D;
      Eigen::Map<Eigen::Matrix<double, D, 1>> tv(ti);
      tv -= B.rho.template head<D>() * dg[k];
      tv.noalias() -= B.B.template leftCols<D>().transpose() * *P[k].dy;
#pragma GCC unroll 8
      for (int j = D - 1; j >= 0; --j) {
        double v = ti[j];
        for (int p = j + 1; p < D; ++p) v -= B.R(j, p) * ti[p];
        ti[j] = v * B.Rinv[j];
      }
      if (B.pinned)
        for (int j = 0; j < D; ++j)
          if (B.pinned & (1u << j)) ti[j] = 0;
    }
  }
  for (int k = 0; k < NR; ++k) P[k].dx[w.ig] = dg[k];
  // One pass: W dz = W^{-1} (G dx - rz), dz = W^{-1} (W dz).
  for (int r = 0; r < w.l; ++r) {
    const LinRow& lr = w.lin[r];
    const double iw = unit ? 1.0 : w.ilw[r];
    for (int k = 0; k < NR; ++k) {
      const double* dx = P[k].dx;
      double gv = lr.g0 * dx[lr.c0];
      if (lr.c1 >= 0) gv += lr.g1 * dx[lr.c1];
      gv -= P[k].rz ? P[k].rz[r] : 0.0;
      P[k].dzs[r] = gv * iw;
      P[k].dz[r] = P[k].dzs[r] * iw;
    }
  }
  for_each_soc(w, [&](auto qc, int cidx, const SocCone& sc) {
    constexpr int Q = decltype(qc)::value;
    for (int k = 0; k < NR; ++k) {
      const double* dx = P[k].dx;
      const double* rz = P[k].rz;
      double* dzs = P[k].dzs + sc.off;
      double* dz = P[k].dz + sc.off;
      double gv[Q];
      for (int a = 0; a < Q; ++a) gv[a] = sc.g[a] * dx[sc.col[a]] - (rz ? rz[sc.off + a] : 0.0);
      if (unit) {
        for (int a = 0; a < Q; ++a) dzs[a] = dz[a] = gv[a];
      } else {
        socp::soc_apply_Winv_q<Q>(w.sw[cidx], gv, dzs);
        socp::soc_apply_Winv_q<Q>(w.sw[cidx], dzs, dz);
      }
    }
  });
}

template <int D>
void solve_kkt(Impl& w, bool unit, const double* rx, const Vector6d& ry, const double* rz, double* dx,
               Vector6d& dy, double* dz, double* dzs) {
  const KktRhs P{rx, &ry, rz, dx, &dy, dz, dzs};
  solve_kkt_n<D, 1>(w, unit, &P);
}

// ----------------------------------------------------------------------------- cone helpers

/// out = A x (6 rows, including the global column).
template <int D>
Vector6d apply_A(const Impl& w, const double* xv) {
  Vector6d r = w.ag * xv[w.ig];
  for (int i = 0; i < w.k; ++i)
    r.noalias() += w.blk[i].A.template leftCols<D>() * Eigen::Map<const Eigen::Matrix<double, D, 1>>(xv + i * D);
  return r;
}

/// out = A^T y.
template <int D>
void apply_AT(const Impl& w, const Vector6d& yv, double* out) {
  for (int i = 0; i < w.k; ++i)
    Eigen::Map<Eigen::Matrix<double, D, 1>>(out + i * D).noalias() = w.blk[i].A.template leftCols<D>().transpose() * yv;
  out[w.ig] = w.ag.dot(yv);
}

/// out += G^T zv.
void add_GT(const Impl& w, const double* zv, double* out) {
  for (int r = 0; r < w.l; ++r) {
    const LinRow& lr = w.lin[r];
    out[lr.c0] += lr.g0 * zv[r];
    if (lr.c1 >= 0) out[lr.c1] += lr.g1 * zv[r];
  }
  for_each_soc(w, [&](auto qc, int, const SocCone& sc) {
    constexpr int Q = decltype(qc)::value;
    for (int a = 0; a < Q; ++a) out[sc.col[a]] += sc.g[a] * zv[sc.off + a];
  });
}

/// out = G xv + add (add may be null).
void apply_G(const Impl& w, const double* xv, const double* add, double* out) {
  for (int r = 0; r < w.l; ++r) {
    const LinRow& lr = w.lin[r];
    double gv = lr.g0 * xv[lr.c0];
    if (lr.c1 >= 0) gv += lr.g1 * xv[lr.c1];
    out[r] = gv + (add ? add[r] : 0.0);
  }
  for_each_soc(w, [&](auto qc, int, const SocCone& sc) {
    constexpr int Q = decltype(qc)::value;
    for (int a = 0; a < Q; ++a) out[sc.off + a] = sc.g[a] * xv[sc.col[a]] + (add ? add[sc.off + a] : 0.0);
  });
}

/// Moves u into the interior of K as ECOS's start does: u + (1 + alpha) e if alpha >= 0, where
/// alpha is the smallest shift that puts u in K.
void shift_into_cone(const Impl& w, double* uv) {
  double alpha = -kInf;
  for (int r = 0; r < w.l; ++r) alpha = std::max(alpha, -uv[r]);
  for (int cidx = 0; cidx < w.nsoc; ++cidx)
    alpha = std::max(alpha, socp::soc_shift_needed(uv + w.soc[cidx].off, w.soc[cidx].q));
  if (alpha < 0) return;
  const double sh = 1 + alpha;
  for (int r = 0; r < w.l; ++r) uv[r] += sh;
  for (int cidx = 0; cidx < w.nsoc; ++cidx) uv[w.soc[cidx].off] += sh;
}

/// NT scalings of all cones at (s, z) and lambda = W z. False if an iterate left its cone.
bool compute_scaling(Impl& w) {
  for (int r = 0; r < w.l; ++r) {
    const double sr = w.s[r], zr = w.z[r];
    if (!(sr > 0) || !(zr > 0)) return false;
    w.lw[r] = std::sqrt(sr / zr);
    w.ilw[r] = 1 / w.lw[r];
    w.lam[r] = std::sqrt(sr * zr);
  }
  bool ok = true;
  for_each_soc(w, [&](auto qc, int cidx, const SocCone& sc) {
    constexpr int Q = decltype(qc)::value;
    ok = ok && socp::soc_nt_scaling_q<Q>(w.s.data() + sc.off, w.z.data() + sc.off, w.sw[cidx], w.lam.data() + sc.off);
  });
  return ok;
}

/// Largest step keeping lambda + a dsl, lambda + a dzl in K and tau, kappa >= 0.
double max_step(const Impl& w, const double* dsl, const double* dzl, double dtau, double dkap) {
  double a = kInf;
  for (int r = 0; r < w.l; ++r) {
    if (dsl[r] < 0) a = std::min(a, -w.lam[r] / dsl[r]);
    if (dzl[r] < 0) a = std::min(a, -w.lam[r] / dzl[r]);
  }
  for_each_soc(w, [&](auto qc, int, const SocCone& sc) {
    constexpr int Q = decltype(qc)::value;
    a = std::min(a, socp::soc_max_step2_q<Q>(w.lam.data() + sc.off, dsl + sc.off, dzl + sc.off));
  });
  if (dtau < 0) a = std::min(a, -w.tau / dtau);
  if (dkap < 0) a = std::min(a, -w.kap / dkap);
  return a;
}

double dot(const double* a, const double* b, int len) {
  double r = 0;
  for (int i = 0; i < len; ++i) r += a[i] * b[i];
  return r;
}

/// c^T v and h^T v over the nonzeros of c and h (equal to the dense dots: the skipped terms
/// are exact zeros).
double c_dot(const Impl& w, const double* v) {
  double r = 0;
  for (const int j : w.cnz) r += w.c[j] * v[j];
  return r;
}
double h_dot(const Impl& w, const double* v) {
  double r = 0;
  for (const int j : w.hnz) r += w.h[j] * v[j];
  return r;
}

/// solve_kkt_n followed by nref steps of iterative refinement on the x and y rows of the
/// unreduced KKT system (the z row holds by construction of dz), for NR right-hand sides.
template <int D, int NR>
void refine_n(Impl& w, int nref, const KktRhs* P) {
  for (int it = 0; it < nref; ++it) {
    Vector6d ey[NR], cy[NR];
    KktRhs C[NR];
    for (int k = 0; k < NR; ++k) {
      double* ex = (k == 0 ? w.ex : w.ex3).data();
      apply_AT<D>(w, *P[k].dy, ex);
      add_GT(w, P[k].dz, ex);
      for (int j = 0; j < w.n; ++j) ex[j] = P[k].rx[j] - ex[j];
      ey[k] = *P[k].ry - apply_A<D>(w, P[k].dx);
      for (int j = w.rank; j < 6; ++j) ey[k][j] = 0;
      C[k] = KktRhs{ex, &ey[k], nullptr, (k == 0 ? w.cx : w.cx3).data(), &cy[k], (k == 0 ? w.cz : w.cz3).data(),
                    (k == 0 ? w.czs : w.czs3).data()};
    }
    solve_kkt_n<D, NR>(w, false, C);
    for (int k = 0; k < NR; ++k) {
      for (int j = 0; j < w.n; ++j) P[k].dx[j] += C[k].dx[j];
      *P[k].dy += cy[k];
      for (int r = 0; r < w.m; ++r) {
        P[k].dz[r] += C[k].dz[r];
        P[k].dzs[r] += C[k].dzs[r];
      }
    }
  }
}

template <int D, int NR>
void solve_refined_n(Impl& w, int nref, const KktRhs* P) {
  solve_kkt_n<D, NR>(w, false, P);
  refine_n<D, NR>(w, nref, P);
}

template <int D>
void solve_refined(Impl& w, int nref, const double* rx, const Vector6d& ry, const double* rz, double* dx,
                   Vector6d& dy, double* dz, double* dzs) {
  const KktRhs P{rx, &ry, rz, dx, &dy, dz, dzs};
  solve_refined_n<D, 1>(w, nref, &P);
}

// ----------------------------------------------------------------------------- the IPM

struct IpmResult {
  SolveStatus status = SolveStatus::kNumericalError;
  int iterations = 0;
};

/// Convergence measures at the current iterate, plus the inner products the iteration reuses.
struct Measures {
  double pres = kInf, dres = kInf, relgap = kInf;
  bool pinf = false, dinf = false;
  double sz = 0, cx = 0, hz = 0;  ///< s^T z, c^T x, h^T z
};

/// Residuals Rx, Ry, Rz of the embedding and the termination measures, in fused passes.
template <int D>
Measures measure(Impl& w, double tol_feas, double tol_gap) {
  const int n = w.n, m = w.m;
  double* Rx = w.Rx.data();
  double* Rz = w.Rz.data();
  // hx = A^T y + G^T z ; Rx = hx + c tau
  apply_AT<D>(w, w.y, Rx);
  add_GT(w, w.z.data(), Rx);
  double hresx = 0, nrx = 0, nx = 0, cx = 0;
  for (int j = 0; j < n; ++j) {
    hresx = std::max(hresx, std::fabs(Rx[j]));
    Rx[j] += w.c[j] * w.tau;
    nrx = std::max(nrx, std::fabs(Rx[j]));
    nx = std::max(nx, std::fabs(w.x[j]));
    cx += w.c[j] * w.x[j];
  }
  const Vector6d Ax = apply_A<D>(w, w.x.data());
  w.Ry = Ax - w.b * w.tau;
  apply_G(w, w.x.data(), w.s.data(), Rz);  // G x + s
  double hresz = 0, nrz = 0, ns = 0, nz = 0, sz = 0;
  for (int r = 0; r < m; ++r) {
    hresz = std::max(hresz, std::fabs(Rz[r]));
    Rz[r] -= w.h[r] * w.tau;
    nrz = std::max(nrz, std::fabs(Rz[r]));
    ns = std::max(ns, std::fabs(w.s[r]));
    nz = std::max(nz, std::fabs(w.z[r]));
    sz += w.s[r] * w.z[r];
  }
  const double by = w.b.dot(w.y);
  const double hz = h_dot(w, w.z.data());

  Measures M;
  M.sz = sz;
  M.cx = cx;
  M.hz = hz;
  nx /= w.tau;
  ns /= w.tau;
  const double ny = w.y.cwiseAbs().maxCoeff() / w.tau;
  nz /= w.tau;
  const double pres_y = w.Ry.cwiseAbs().maxCoeff() / w.tau / std::max(1.0, w.nb + nx);
  const double pres_z = nrz / w.tau / std::max(1.0, w.nh + nx + ns);
  M.pres = std::max(pres_y, pres_z);
  M.dres = nrx / w.tau / std::max(1.0, w.nc + ny + nz);
  const double t2 = w.tau * w.tau;
  const double gap = sz / t2;
  const double pcost = cx / w.tau, dcost = -(by + hz) / w.tau;
  M.relgap = std::max(gap, std::fabs(pcost - dcost)) / std::max(1.0, std::fabs(pcost));
  // Certificates (ECOS's tests, relative to the size of the certificate, which grows like the
  // inverse distance to feasibility) plus kappa > tau (the embedding's infeasibility signal).
  const double q = -(by + hz);
  const double nyz = std::max(1.0, (ny + nz) * w.tau), nxs = std::max(1.0, (nx + ns) * w.tau);
  M.pinf = w.kap > w.tau && q / nyz > tol_gap && hresx / nyz <= tol_feas;
  const double hresy = Ax.cwiseAbs().maxCoeff();
  M.dinf = w.kap > w.tau && -cx / nxs > tol_gap && std::max(hresy, hresz) / nxs <= tol_feas;
  return M;
}

template <int D>
IpmResult run_ipm(Impl& w, const ForceSolverSettings& st) {
  IpmResult res;
  const int n = w.n, m = w.m;
  const double tol_feas = st.tol_feas > 0 ? st.tol_feas : 1e-9;
  const double tol_gap = st.tol_gap > 0 ? st.tol_gap : 1e-9;
  const int max_it = std::max(1, st.max_iterations);
  w.nb = w.b.cwiseAbs().maxCoeff();

  // ---- start (ECOS): x, s from min ||G x - h|| s.t. A x = b; z from the dual analogue.
  if (!factor_kkt<D>(w, true)) return res;
  std::fill(w.rhs_x.begin(), w.rhs_x.begin() + n, 0.0);
  solve_kkt<D>(w, true, w.rhs_x.data(), w.b, w.h.data(), w.x.data(), w.y1, w.z1.data(), w.zs1.data());
  for (int r = 0; r < m; ++r) w.s[r] = -w.z1[r];
  shift_into_cone(w, w.s.data());
  for (int j = 0; j < n; ++j) w.rhs_x[j] = -w.c[j];
  std::fill(w.rhs_z.begin(), w.rhs_z.begin() + m, 0.0);
  solve_kkt<D>(w, true, w.rhs_x.data(), Vector6d::Zero(), w.rhs_z.data(), w.x1.data(), w.y, w.z.data(),
               w.zs1.data());
  shift_into_cone(w, w.z.data());
  w.tau = 1;
  w.kap = 1;
  // rhs_x = -c for the shared solve of every iteration (it is never overwritten: the affine
  // and combined solves use rhs_x2).
  double* rhs_c = w.rhs_x.data();
  double* rhs_x = w.ex2.data();

  bool best_ok = false;
  SolveStatus stop = SolveStatus::kNumericalError;  // why the loop ended without converging
  for (int it = 0;; ++it) {
    res.iterations = it;
    const Measures M = measure<D>(w, tol_feas, tol_gap);
    if (!std::isfinite(M.pres) || !std::isfinite(M.dres)) return res;
    if (M.pres <= tol_feas && M.dres <= tol_feas && M.relgap <= tol_gap) {
      res.status = SolveStatus::kOptimal;
      return res;
    }
    if (M.pinf) {
      res.status = SolveStatus::kInfeasible;
      return res;
    }
    if (M.dinf) {
      res.status = SolveStatus::kUnbounded;
      return res;
    }
    const double loose = 1e3;
    best_ok = M.pres <= loose * tol_feas && M.dres <= loose * tol_feas && M.relgap <= loose * tol_gap;
    if (it >= max_it) {
      stop = SolveStatus::kMaxIterations;
      break;
    }

    if (!compute_scaling(w) || !factor_kkt<D>(w, false)) break;
    // mu = (s^T z + tau kappa) / (degree + 1), the complementarity measure of the embedding.
    const double mu = (M.sz + w.tau * w.kap) / (w.degree + 1);
    // Iterative refinement only late: early on the factorisation is well conditioned and the
    // search directions need no more than a few digits.
    const int nref = mu < kRefineBelowMu * w.tau * w.tau ? 1 : 0;
    const double* Rx = w.Rx.data();
    const double* Rz = w.Rz.data();
    const double rtau = w.kap + M.cx + w.b.dot(w.y) + M.hz;

    // Two solves in one pass (solve_kkt_n):
    //   shared: K (x1, y1, z1) = (-c, b, h);
    //   affine (predictor) direction: ds = -lambda o lambda, so W (lambda \ ds) = -s. (It must
    //   be refined too: without, a soft-contact load of examples/apple_default.yaml stalls.)
    //   The shared solution is not refined: it only sets dtau through den, and on the bench's
    //   and the tests' problems its refinement changed neither an iteration count nor an
    //   optimum beyond 1e-10 relative, for 3.4% of the instructions of a solve.)
    for (int j = 0; j < n; ++j) rhs_x[j] = -Rx[j];
    w.rhs_y = -w.Ry;
    for (int r = 0; r < m; ++r) w.rhs_z[r] = -Rz[r] + w.s[r];
    {
      const KktRhs P[2] = {{rhs_c, &w.b, w.h.data(), w.x1.data(), &w.y1, w.z1.data(), w.zs1.data()},
                           {rhs_x, &w.rhs_y, w.rhs_z.data(), w.x2.data(), &w.y2, w.z2.data(), w.zs2.data()}};
      solve_kkt_n<D, 2>(w, false, P);
      refine_n<D, 1>(w, nref, P + 1);
    }
    const double den = c_dot(w, w.x1.data()) + w.b.dot(w.y1) + h_dot(w, w.z1.data()) - w.kap / w.tau;
    double rhs_tau = -rtau + w.kap;  // -rtau - dk/tau with dk = -tau kappa
    double dtau = (rhs_tau - c_dot(w, w.x2.data()) - w.b.dot(w.y2) - h_dot(w, w.z2.data())) / den;
    for (int r = 0; r < m; ++r) {
      w.dza[r] = w.zs2[r] + dtau * w.zs1[r];  // W dz_a
      w.dsa[r] = -w.lam[r] - w.dza[r];        // W^{-1} ds_a
    }
    const double dtau_a = dtau;
    const double dkap_a = (-w.tau * w.kap - w.kap * dtau) / w.tau;
    const double alpha_aff = std::min(1.0, max_step(w, w.dsa.data(), w.dza.data(), dtau_a, dkap_a));
    double sigma = (1 - alpha_aff) * (1 - alpha_aff) * (1 - alpha_aff);
    sigma = std::min(1.0, std::max(1e-4, sigma));

    // Combined (corrector) direction, one pass over the cones:
    //   ds = -lambda o lambda + sigma mu e - (W^{-1} ds_a) o (W dz_a)   (Mehrotra's correction),
    //   dsv = lambda \ ds,  dvec = W dsv  (the z-row term of the right-hand side).
    double* dsv = w.dsl.data();
    const double smu = sigma * mu;
    for (int r = 0; r < w.l; ++r) {
      dsv[r] = (-w.lam[r] * w.lam[r] + smu - w.dsa[r] * w.dza[r]) / w.lam[r];
      w.dvec[r] = w.lw[r] * dsv[r];
    }
    for_each_soc(w, [&](auto qc, int cidx, const SocCone& sc) {
      constexpr int Q = decltype(qc)::value;
      const double* lam = w.lam.data() + sc.off;
      double ll[Q], cc[Q], ds[Q];
      socp::soc_prod_q<Q>(lam, lam, ll);
      socp::soc_prod_q<Q>(w.dsa.data() + sc.off, w.dza.data() + sc.off, cc);
      for (int a = 0; a < Q; ++a) ds[a] = -ll[a] - cc[a];
      ds[0] += smu;
      socp::soc_div_q<Q>(lam, ds, dsv + sc.off);
      socp::soc_apply_W_q<Q>(w.sw[cidx], dsv + sc.off, w.dvec.data() + sc.off);
    });
    const double dk = -w.tau * w.kap + smu - dtau_a * dkap_a;
    const double om = 1 - sigma;
    for (int j = 0; j < n; ++j) rhs_x[j] = -om * Rx[j];
    w.rhs_y = -om * w.Ry;
    for (int r = 0; r < m; ++r) w.rhs_z[r] = -om * Rz[r] - w.dvec[r];
    solve_refined<D>(w, nref, rhs_x, w.rhs_y, w.rhs_z.data(), w.x2.data(), w.y2, w.z2.data(), w.zs2.data());
    rhs_tau = -om * rtau - dk / w.tau;
    dtau = (rhs_tau - c_dot(w, w.x2.data()) - w.b.dot(w.y2) - h_dot(w, w.z2.data())) / den;
    for (int j = 0; j < n; ++j) w.dx[j] = w.x2[j] + dtau * w.x1[j];
    w.dy = w.y2 + dtau * w.y1;
    for (int r = 0; r < m; ++r) {
      w.dz[r] = w.z2[r] + dtau * w.z1[r];
      w.dzl[r] = w.zs2[r] + dtau * w.zs1[r];  // W dz
      dsv[r] -= w.dzl[r];                      // W^{-1} ds = lambda \ ds - W dz
    }
    const double dkap = (dk - w.kap * dtau) / w.tau;
    const double amax = max_step(w, dsv, w.dzl.data(), dtau, dkap);
    // 0.98 of the way to the boundary (ECOS uses 0.99): a little more centred, fewer iterations
    // on every bench and test set (k = 5 linf 10.65 -> 10.38, l2 11.47 -> 11.12, soft l2
    // 11.95 -> 11.30); 0.95, 0.97, 0.995 and 0.999 all took more.
    const double alpha = std::min(0.999, 0.98 * amax);
    if (!(alpha > 1e-10) || !std::isfinite(dtau)) {
      stop = SolveStatus::kMaxIterations;  // stalled
      break;
    }

    // ds from the linearised z row, G dx + ds - h dtau = -(1 - sigma) rz, rather than as
    // W (W^{-1} ds): mathematically equal, but W is ill-conditioned near the end and its
    // product would leave a residual ~ eps ||W|| in rz that the next steps cannot remove.
    apply_G(w, w.dx.data(), nullptr, w.dvec.data());
    for (int j = 0; j < n; ++j) w.x[j] += alpha * w.dx[j];
    w.y += alpha * w.dy;
    for (int r = 0; r < m; ++r) {
      const double ds = -om * Rz[r] - w.dvec[r] + w.h[r] * dtau;
      w.z[r] += alpha * w.dz[r];
      w.s[r] += alpha * ds;
    }
    w.tau += alpha * dtau;
    w.kap += alpha * dkap;
    if (!(w.tau > 0) || !(w.kap > 0)) break;
  }
  res.status = best_ok ? SolveStatus::kOptimal : stop;
  return res;
}

IpmResult dispatch_ipm(Impl& w, const ForceSolverSettings& st) {
  switch (w.D) {
    case 3: return run_ipm<3>(w, st);
    case 4: return run_ipm<4>(w, st);
    default: return run_ipm<5>(w, st);
  }
}

// ----------------------------------------------------------------------------- extraction

/// Converts the internal optimum (divided by tau) to physical units in the workspace store.
/// y and z are returned in the report convention (y_report = -y_ecos).
void store_solution(Impl& w) {
  const double it = 1 / w.tau;
  const int D = w.D;
  Vector6d yr = w.y * it;
  if (w.rotated) yr = w.V * yr;
  for (int j = 3; j < 6; ++j) yr[j] /= w.L;
  w.sol_y = -w.rho_d * yr;
  for (int i = 0; i < w.k; ++i) {
    ContactStore& cs = w.sol[i];
    cs = ContactStore{};
    const double* xi = w.x.data() + i * D;
    cs.x[0] = w.sx * xi[0] * it;
    cs.x[1] = w.sx * xi[1] * it;
    cs.x[2] = w.sx * xi[2] * it;
    if (w.idx_m >= 0) cs.x[3] = w.sx * w.L * xi[w.idx_m] * it;
    if (w.idx_s >= 0) cs.x[4] = w.sx * xi[w.idx_s] * it;
    for (int r = w.blk[i].lin_begin; r < w.blk[i].lin_end; ++r)
      cs.z_lin[w.lin[r].tag] = w.rho_d * w.lin[r].f * w.z[r] * it;
    for (int cidx = w.blk[i].soc_begin; cidx < w.blk[i].soc_end; ++cidx) {
      const SocCone& sc = w.soc[cidx];
      double* dst = sc.tag == kTagFriction ? cs.z_fric : cs.z_l2;
      for (int a = 0; a < sc.q; ++a) dst[a] = w.rho_d * w.z[sc.off + a] * it;
    }
  }
  w.sol_g = w.sg * w.x[w.ig] * it;
  w.sol_z_scale = 0;
  if (w.kind == Kind::kMaxScale) w.sol_z_scale = w.rho_d * w.lin[w.l - 1].f * w.z[w.l - 1] * it;
  if (w.kind == Kind::kL2) w.sol_g = 0;
  w.sol_kind = w.kind;
  w.have_solution = true;
}

void fill_forces(const ForceProblem& P, const Impl& w, ForceSolution& out) {
  const int k = static_cast<int>(P.contacts.size());
  out.f_B_N.resize(k);
  out.fn_N.resize(k);
  out.m_n_Nm.resize(k);
  Vector6d r = P.w_B;
  for (int i = 0; i < k; ++i) {
    const ContactFrame& cf = P.contacts[i];
    const ContactStore& cs = w.sol[i];
    const Eigen::Vector3d f = cs.x[0] * cf.n_B + cs.x[1] * cf.t_B + cs.x[2] * cf.o_B;
    out.f_B_N[i] = f;
    out.fn_N[i] = cs.x[0];
    out.m_n_Nm[i] = cs.x[3];
    r.head<3>() += f;
    r.tail<3>() += cf.p_B_m.cross(f) + cs.x[3] * cf.n_B;
  }
  out.primal_residual = r.cwiseAbs().maxCoeff();
}

void clear_forces(const ForceProblem& P, ForceSolution& out) {
  const std::size_t k = P.contacts.size();
  out.f_B_N.assign(k, Eigen::Vector3d::Zero());
  out.fn_N.assign(k, 0.0);
  out.m_n_Nm.assign(k, 0.0);
}

}  // namespace

// ----------------------------------------------------------------------------- public API

SolveStatus solve_forces(const ForceProblem& problem, const ForceSolverSettings& settings,
                         ForceSolverWorkspace& ws, ForceSolution& out) {
  Impl& w = ws.impl();
  w.have_solution = false;
  out.iterations = 0;
  out.value = 0;
  out.primal_residual = 0;
  out.duality_gap = 0;
  if (!valid_problem(problem)) {
    out.f_B_N.clear();
    out.fn_N.clear();
    out.m_n_Nm.clear();
    return out.status = SolveStatus::kBadProblem;
  }
  build(w, problem, problem.criterion == Criterion::kL2 ? Kind::kL2 : Kind::kLinf);
  Vector6d ycert;
  if (presolve_rank(w, ycert) == 1) {
    clear_forces(problem, out);
    out.value = kInf;
    out.primal_residual = problem.w_B.cwiseAbs().maxCoeff();
    return out.status = SolveStatus::kInfeasible;
  }
  const IpmResult r = dispatch_ipm(w, settings);
  out.iterations = r.iterations;
  out.status = r.status;
  if (r.status != SolveStatus::kOptimal) {
    clear_forces(problem, out);
    out.value = kInf;
    out.primal_residual = problem.w_B.cwiseAbs().maxCoeff();
    if (r.status == SolveStatus::kUnbounded) out.status = SolveStatus::kNumericalError;  // cannot happen
    return out.status;
  }
  store_solution(w);
  fill_forces(problem, w, out);
  const double it = 1 / w.tau;
  const double pcost = dot(w.c.data(), w.x.data(), w.n) * it;
  const double dcost = -(w.b.dot(w.y) + dot(w.h.data(), w.z.data(), w.m)) * it;
  out.value = w.sx * pcost;
  out.duality_gap = w.sx * std::fabs(pcost - dcost);
  return out.status;
}

SolveStatus solve_max_scale(const ForceProblem& problem, const ForceSolverSettings& settings,
                            ForceSolverWorkspace& ws, ScaleSolution& out) {
  Impl& w = ws.impl();
  w.have_solution = false;
  out.iterations = 0;
  out.scale = 0;
  if (!valid_problem(problem)) return out.status = SolveStatus::kBadProblem;
  if (problem.w_B.cwiseAbs().maxCoeff() == 0) {
    out.scale = kInf;
    return out.status = SolveStatus::kUnbounded;
  }
  build(w, problem, Kind::kMaxScale);
  Vector6d ycert;
  if (presolve_rank(w, ycert) == 1) {
    // The load direction has a component no contact force can produce: only s = 0 is feasible.
    // Optimal duals (report convention): y = -v / (w^T v) with v that component in physical
    // rows (A_i^T v = 0 for every contact column), so that c_s - w^T y = -1 + 1 = 0; all z = 0.
    Vector6d v = w.V * ycert;
    for (int j = 3; j < 6; ++j) v[j] /= w.L;
    w.sol_y = -v / problem.w_B.dot(v);
    for (int i = 0; i < w.k; ++i) w.sol[i] = ContactStore{};
    w.sol_g = 0;
    w.sol_z_scale = 0;
    w.sol_kind = Kind::kMaxScale;
    w.have_solution = true;
    return out.status = SolveStatus::kOptimal;
  }
  const IpmResult r = dispatch_ipm(w, settings);
  out.iterations = r.iterations;
  out.status = r.status;
  if (r.status == SolveStatus::kUnbounded) {
    out.scale = kInf;
  } else if (r.status == SolveStatus::kOptimal) {
    store_solution(w);
    out.scale = std::max(0.0, w.sol_g);
  } else if (r.status == SolveStatus::kInfeasible) {
    // s = 0 is always feasible: an infeasibility certificate here is a numerical failure.
    out.status = SolveStatus::kNumericalError;
  }
  return out.status;
}

KktReport kkt_report(const ForceProblem& problem, const ForceSolverWorkspace& ws) {
  const Impl& w = ws.impl();
  KktReport rep;
  if (!w.have_solution || problem.contacts.size() > w.sol.size() || w.k != static_cast<int>(problem.contacts.size())) {
    rep.primal_equality = rep.cone_violation = rep.dual_residual = rep.complementarity = rep.dual_cone_violation = kInf;
    return rep;
  }
  // Independent recomputation from the physical data. Constraint expressions e(x) in K with
  // multipliers z in K; stationarity c = A^T y + sum (d e / d x)^T z.
  const Kind kind = w.sol_kind;
  const double g = w.sol_g;  // t (linf) or the scale (max-scale)
  const Vector6d& y = w.sol_y;
  Vector6d eq = kind == Kind::kMaxScale ? Vector6d(g * problem.w_B) : Vector6d(problem.w_B);
  double viol = 0, dviol = 0, compl_sum = 0, cx = 0, dres = 0, cnorm = 1;
  double grad_g = kind == Kind::kLinf ? 1.0 : (kind == Kind::kMaxScale ? -1.0 : 0.0);
  if (kind == Kind::kMaxScale) grad_g -= problem.w_B.dot(y);  // c_s - (A^T y)_s
  auto soc_viol = [](double t0, double a, double b, double c3) {
    return std::max(0.0, std::sqrt(a * a + b * b + c3 * c3) - t0);
  };
  for (std::size_t i = 0; i < problem.contacts.size(); ++i) {
    const ContactFrame& cf = problem.contacts[i];
    const ContactStore& cs = w.sol[i];
    const double fn = cs.x[0], ft = cs.x[1], fo = cs.x[2], mm = cs.x[3], si = cs.x[4];
    const Eigen::Vector3d f = fn * cf.n_B + ft * cf.t_B + fo * cf.o_B;
    eq.head<3>() += f;
    eq.tail<3>() += cf.p_B_m.cross(f) + mm * cf.n_B;
    // Gradient of the Lagrangian residual per variable: c - A^T y - sum E^T z.
    const Eigen::Vector3d yF = y.head<3>(), yT = y.tail<3>();
    double r_fn = -(cf.n_B.dot(yF) + cf.p_B_m.cross(cf.n_B).dot(yT));
    double r_ft = -(cf.t_B.dot(yF) + cf.p_B_m.cross(cf.t_B).dot(yT));
    double r_fo = -(cf.o_B.dot(yF) + cf.p_B_m.cross(cf.o_B).dot(yT));
    double r_m = -cf.n_B.dot(yT);
    double r_s = kind == Kind::kL2 ? 1.0 : 0.0;
    if (kind == Kind::kL2) cx += si;
    // friction
    if (cf.mu > 0) {
      const double* zf = cs.z_fric;
      viol = std::max(viol, soc_viol(cf.mu * fn, ft, fo, 0));
      dviol = std::max(dviol, soc_viol(zf[0], zf[1], zf[2], 0));
      compl_sum += cf.mu * fn * zf[0] + ft * zf[1] + fo * zf[2];
      r_fn -= cf.mu * zf[0];
      r_ft -= zf[1];
      r_fo -= zf[2];
    } else {
      const double zn = cs.z_lin[kTagFnNonneg];
      viol = std::max({viol, -fn, std::fabs(ft), std::fabs(fo)});
      dviol = std::max(dviol, -zn);
      compl_sum += fn * zn;
      r_fn -= zn;
      r_ft = r_fo = 0;  // ft = fo = 0 is an equality: any multiplier
    }
    if (cf.mu_torsion_m > 0) {
      const double zp = cs.z_lin[kTagTorPlus], zm = cs.z_lin[kTagTorMinus];
      const double ep = cf.mu_torsion_m * fn - mm, em = cf.mu_torsion_m * fn + mm;
      viol = std::max({viol, -ep, -em});
      dviol = std::max({dviol, -zp, -zm});
      compl_sum += ep * zp + em * zm;
      r_fn -= cf.mu_torsion_m * (zp + zm);
      r_m -= -zp + zm;
    } else {
      viol = std::max(viol, std::fabs(mm));
      r_m = 0;
    }
    if (std::isfinite(cf.fn_max_N)) {
      const double zf = cs.z_lin[kTagFnMax];
      const double e = cf.fn_max_N - fn;
      viol = std::max(viol, -e);
      dviol = std::max(dviol, -zf);
      compl_sum += e * zf;
      r_fn += zf;
    }
    if (kind == Kind::kLinf) {
      const double ze = cs.z_lin[kTagEpiLinf];
      const double e = g - fn;
      viol = std::max(viol, -e);
      dviol = std::max(dviol, -ze);
      compl_sum += e * ze;
      r_fn += ze;
      grad_g -= ze;
    }
    if (kind == Kind::kL2) {
      if (cf.mu > 0) {
        const double* zl = cs.z_l2;
        viol = std::max(viol, std::max(0.0, std::sqrt(fn * fn + ft * ft + fo * fo) - si));
        dviol = std::max(dviol, std::max(0.0, std::sqrt(zl[1] * zl[1] + zl[2] * zl[2] + zl[3] * zl[3]) - zl[0]));
        compl_sum += si * zl[0] + fn * zl[1] + ft * zl[2] + fo * zl[3];
        r_s -= zl[0];
        r_fn -= zl[1];
        r_ft -= zl[2];
        r_fo -= zl[3];
      } else {
        const double ze = cs.z_lin[kTagEpiL2Lin];
        const double e = si - fn;
        viol = std::max(viol, -e);
        dviol = std::max(dviol, -ze);
        compl_sum += e * ze;
        r_s -= ze;
        r_fn += ze;
      }
    }
    dres = std::max({dres, std::fabs(r_fn), std::fabs(r_ft), std::fabs(r_fo), std::fabs(r_m), std::fabs(r_s)});
  }
  if (kind == Kind::kLinf) cx = g;
  if (kind == Kind::kMaxScale) {
    cx = -g;
    const double zs = w.sol_z_scale;
    viol = std::max(viol, -g);
    dviol = std::max(dviol, -zs);
    compl_sum += g * zs;
    grad_g -= zs;
  }
  if (kind != Kind::kL2) dres = std::max(dres, std::fabs(grad_g));
  rep.primal_equality = eq.cwiseAbs().maxCoeff();
  rep.cone_violation = viol;
  rep.dual_residual = dres / cnorm;
  rep.complementarity = std::fabs(compl_sum) / (1 + std::fabs(cx));
  rep.dual_cone_violation = dviol;
  return rep;
}

}  // namespace softgrasp

#pragma once
// Exhaustive grasp search: the reference method of `softgrasp plan --method exhaustive`
// (proposal section 3.4.1). The surface is discretised into n nodes (surface_sampling.hpp) and
// every admissible choice of the k - (fixed) free contacts among them is scored exactly as
// evaluate_grasp does (margin off): the worst case over the load set of the optimal criterion
// value (eq. 3.4, linf = eq. 3.2 or l2 = eq. 3.1; an infeasible choice scores +inf). The
// proposal accepts the C(n, k) complexity; this implementation keeps the answer exact and
// makes it fast with four devices:
//
// (a) Incumbent pruning. thr = the keep_best-th best quality found so far (shared by all
//     threads as an atomic). A subset's loads are solved hardest-first (by their lower bound
//     below) and the subset is dropped as soon as one load's value exceeds thr (1 + 1e-6): its
//     worst case can only be larger. The relative slack 1e-6 (>> solver tolerance 1e-9) makes
//     the kept list independent of the order in which threads find incumbents.
//
// (b) A lower bound per subset and load, rejecting most subsets without a cone program.
//     Equilibrium: sum_i f_i = -F,  sum_i p_i x f_i (+ torsion) = -T. Contact i's force is
//     f_i = fn_i s_i with s_i in the cone slice K_i = {s : s.n_i = 1, |s - n_i| <= mu}
//     (n_i = push direction). Its support function along a direction v is
//         h_i(v) = max_{s in K_i} s.v = n_i.v + mu |v - (n_i.v) n_i|.
//     Force bound (linf). Project the force balance on d = -F/|F|: |F| = sum fn_i s_i.d
//     <= sum_i fn_i max(0, h_i(d)) <= sum_i min(t, fmax_i) max(0, h_i(d)), t = max_i fn_i,
//     fmax_i the damage limit. So t >= the smallest t with sum_i min(t, fmax_i) h_i^+ >= |F|
//     (= |F| / sum_i h_i^+ while no damage limit binds), and +inf when even t = inf fails.
//     With unit d, h_i(d) = c + mu sqrt(1 - c^2), c = n_i.d: tabulated per node and load, so
//     the first stage is one addition and compare per contact and load.
//     Force bound (l2 = sum |f_i|): s_i.d <= |s_i| cos(max(0, theta_i - atan mu)) =: |s_i| C_i
//     (theta_i = angle(n_i, d)), so |F| <= max_i C_i^+ sum |f_i| and sum |f_i| >= |F| / max C_i^+.
//     Line bound (k = 3, point contacts). Take moments about the line through the other two
//     contacts a, b (unit u along p_b - p_a): their forces have no moment about it, so
//         f_i . w_i = q_i,   w_i = u x (p_i - p_a),   q_i = F.(u x p_a) - T.u,
//     a statically determinate share: fn_i >= |q_i| / h_i(sign(q_i) w_i) (and +inf when that
//     support is <= 0 or the share exceeds fmax_i); for l2 |f_i| >= |q_i| / |w_i| summed over i.
//     Two point contacts (k = 2): the load's moment about the contact line must vanish
//     (q = 0), else +inf. Soft contacts add torsion moments, so they use the force bound only.
//     Rounding: |q| is reduced by 1e-9 (|F| L + |T|) and h inflated by 1e-12 |w|, so the bound
//     stays below the exact value (grasp_lower_bound_N, proven on random subsets in the tests).
//     Both bounds are the dual bound max_y (-w.y) / sum_i sigma_i(G_i^T y) of the linf cone
//     program evaluated at particular y (force direction; moment about a line), with
//     sigma_i(y) = max(0, h_i(y_F + y_T x p_i)): -w.y = sum_i f_i.(y_F + y_T x p_i) <= t sum sigma_i.
//     Stages: (1) the tabulated force bound (no damage limit) for every subset; (2) the
//     closed forms above with damage limits for the survivors; (3, linf) for loads whose
//     stage-2 bound is >= dual_min_ratio x incumbent, hardest first, a short ascent on the
//     quasi-concave ratio over y from the best closed-form y (sup_y = the exact value without
//     damage limits, by conic duality). Every stage only ever rejects on a valid bound.
//
// (c) Symmetry. With a symmetric node set (surface_sampling.hpp), the reflections g that map
//     the problem to itself (each reflected load is in the load set within 1e-9 of its norm,
//     every contact's allowed nodes are invariant, fixed contacts lie on the mirrors) map
//     grasps to grasps of equal quality. Only canonical subsets are enumerated: the tuple must
//     be lexicographically <= each of its images (images re-sorted within each group of
//     interchangeable contacts). The first chosen node must then be the smallest of its own
//     orbit, which skips whole outer iterations. The kept grasps are the canonical ones.
//
// (d) Threads: std::thread over the first contact's node (dynamic: atomic counter), one
//     ForceSolverWorkspace per thread; the result is merged and sorted by (quality, node
//     indices), so it does not depend on the thread count or timing (counters do).
//
// Seeding (optional, off by default: on the apple benchmark the search finds a good incumbent
// within its first outer iterations anyway, and seeding cost about what it saved): before the
// full pass, the same enumeration on the first m nodes (the coarse sub-sampling of the
// farthest-point order) is sorted by lower bound and evaluated best-first until the bound
// exceeds the keep_best-th value, then prefixes of 3x the nodes are searched with that
// incumbent; the value (an actual quality of K distinct subsets that the full pass sees again)
// is the first incumbent of the full pass.
//
// Constraints: contact_allowed per contact (exclusion zones, patches), min_distance_m between
// all contacts (free and fixed), fixed contacts added at their index (not enumerated). With
// patches the contacts are ordered (contact c's node must lie in its patch); contacts whose
// allowed node sets are equal are interchangeable and enumerated with increasing node index.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "softgrasp/synthesis/surface_sampling.hpp"
#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

inline constexpr int kExhaustiveMaxContacts = 8;

struct ExhaustiveOptions {
  int n_nodes = 400;           ///< surface nodes (the symmetric sampling may add up to 7)
  bool use_symmetry = true;    ///< symmetric nodes and canonical subsets (when the problem allows)
  bool use_bound = true;       ///< lower-bound rejection (off: every subset reaches the solver)
  bool use_incumbent = true;   ///< stop a subset at a load above the incumbent
  bool seed_incumbent = false; ///< best-first pass over a coarse node prefix (and a cascade of prefixes) first
  int dual_loads = 26;         ///< linf: loads (hardest first) refined by dual ascent before solving
  int dual_iterations = 20;    ///< ascent steps per refined load
  double dual_min_ratio = 0.6; ///< refine only loads whose closed-form bound is >= this x incumbent
  int keep_best = 5;           ///< distinct grasps kept (>= 1)
  int threads = 0;             ///< 0: std::thread::hardware_concurrency()
  bool quiet = false;          ///< no progress bar (it is drawn only on a terminal anyway)
  std::string progress_label = "exhaustive";  ///< the bar's label (the planner names its phase)
  EvalOptions eval;            ///< solver settings; compute_margin is ignored (off)
};

struct ExhaustiveGrasp {
  std::vector<int> node;             ///< per contact: node index, -1 for a fixed contact
  std::vector<SurfacePoint> points;  ///< per contact, in contact order
  double quality = kInf;             ///< worst case over loads of the criterion [N]
  int worst_load = -1;               ///< index of the load that sets it
};

struct ExhaustiveCounters {
  double subsets_total = 0;               ///< prod over contact groups of C(n, group size): before constraints and symmetry
  std::uint64_t subsets_enumerated = 0;   ///< honouring the constraints, canonical under the symmetry used
  std::uint64_t rejected_by_bound = 0;    ///< of those, rejected by the lower bound (no solve)
  std::uint64_t rejected_by_dual = 0;     ///< of those, by the dual-ascent stage
  std::uint64_t socp_evaluated = 0;       ///< reached the force solver
  std::uint64_t stopped_by_incumbent = 0; ///< of those, dropped at a load above the incumbent
  std::uint64_t infeasible = 0;           ///< of those, some load has no solution
  std::uint64_t socp_solves = 0;          ///< solve_load calls (all passes)
  std::uint64_t seed_subsets = 0;         ///< subsets of the seeding pass
  std::uint64_t seed_socp_evaluated = 0;
};

struct ExhaustiveResult {
  bool feasible = false;               ///< some admissible subset resists every load
  std::vector<ExhaustiveGrasp> best;   ///< up to keep_best, sorted by (quality, node indices)
  SurfaceNodes nodes;
  std::vector<int> symmetry_group;     ///< reflection codes used (always contains 0)
  ExhaustiveCounters counters;
  double seconds = 0;                  ///< wall time of the search (sampling included)
  int threads = 1;
};

/// Samples options.n_nodes nodes (symmetric when options.use_symmetry) and searches.
/// Throws std::invalid_argument for a malformed problem (check_synthesis_problem), k > 8,
/// keep_best < 1, or soft contacts without Hertz data.
ExhaustiveResult exhaustive_search(const SynthesisProblem& problem, const ExhaustiveOptions& options);

/// Search over the given nodes (symmetry used only when nodes.symmetric and use_symmetry).
ExhaustiveResult exhaustive_search(const SynthesisProblem& problem, const SurfaceNodes& nodes,
                                   const ExhaustiveOptions& options);

/// Reflection codes g (0 included) that map the problem and node set to themselves.
std::vector<int> problem_symmetries(const SynthesisProblem& problem, const SurfaceNodes& nodes);

/// The lower bound of (b) on the optimal criterion value of one load (+inf: no forces exist),
/// for contacts as built by make_grasp_model. Never above the exact optimum (up to 1e-9 rel.).
/// refine (linf): also the dual ascent of the search's third stage (200 steps).
double grasp_lower_bound_N(const std::vector<GraspContact>& contacts, const Vector6d& w_B, Criterion criterion,
                           bool refine = false);

}  // namespace softgrasp

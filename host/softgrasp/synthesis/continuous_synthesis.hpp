#pragma once
// Continuous grasp synthesis with Ipopt: the proposal's nested
//   min over contact locations ( max over loads j ( min over forces J ) )          (eq. 3.4)
// posed as ONE nonlinear program by the epigraph trick: the forces of every load become
// variables of the same program, and a scalar t bounds the criterion of every load:
//
//   minimise  t   over   (a_i, b_i) chart coordinates of each free contact i,
//                        f_ij in R^3 (force of contact i for load j, object frame),
//                        m_ij (soft contacts: torsion about the push direction nu_i),
//                        sigma_ij (l2 only: ||f_ij|| epigraph), t
//   subject to, for every load j:
//     sum_i f_ij + F_j = 0,   sum_i (p_i x f_ij + m_ij nu_i) + T_j = 0       (equilibrium, 6)
//     (1 + mu^2)(nu_i . f_ij)^2 - ||f_ij||^2 >= 0,   nu_i . f_ij >= 0      (exact Coulomb cone)
//     fn_max(a_i, b_i) - nu_i . f_ij >= 0                                  (damage limit)
//     mu_t,i (nu_i . f_ij) -+ m_ij >= 0                                    (soft: torsion)
//     linf:  t - nu_i . f_ij >= 0          l2:  sigma_ij^2 - ||f_ij||^2 >= 0, t - sum_i sigma_ij >= 0
//   and the designer's constraints:
//     ||p_i - p_l||^2 >= d_min^2,   n_i . axis <= cos(half angle) (exclusions),
//     n_i . axis_i >= cos(half angle_i) (patches)
// with p_i = p(a_i, b_i), n_i the outward normal and nu_i = -n_i (surface_chart.hpp: no poles,
// no seams). First derivatives are exact through the chart (dp, and dn = S dp by Weingarten),
// except d fn_max / d(a, b) — the damage limit's dependence on location through the local
// curvature — which is a central difference of the closed-form Hertz limit (it needs third
// derivatives of the surface otherwise). The Hessian of the Lagrangian is exact in the forces
// (the cone rows are quadratic) and a central difference of the exact Jacobian along the chart
// coordinates (the surface's second derivatives); Ipopt's L-BFGS needed 100-400 iterations and
// often stopped at its limit, the exact Hessian 20-60 per program.
// The soft-contact torsion coefficient mu_t is frozen at the start's forces (the analysis core's
// fixed point re-evaluates the final grasp exactly). The Jacobian's sparsity is declared.
// Load exchange (semi-infinite programming): at an optimum only a few loads bind, so the
// program holds the active loads only - the worst at the start - and after each solve every
// load is evaluated exactly by the dedicated solver (microseconds each); the violated ones
// join and the program is solved again from there, until none is violated: the program's
// size follows the binding loads, not the load set.
// A chart bound that is active at the end re-centres the chart and solves again; a program
// that stalls (iteration limit) restarts from its last iterate with fresh charts.

#include <string>
#include <vector>

#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

struct ContinuousOptions {
  int max_iterations = 150;    ///< Ipopt iterations per program (a stalled one is restarted)
  int max_restarts = 2;        ///< restarts of stalled programs per start
  double tol = 1e-7;
  int print_level = 0;
  int max_recentres = 4;       ///< re-centre the charts this many times at most
  bool exact_hessian = true;   ///< the Lagrangian's exact Hessian (false: Ipopt's L-BFGS)
  /// The load exchange: the program holds only the active loads, starting with the
  /// initial_active_loads worst at the start; every round, the loads the solution violates by
  /// more than exchange_tol (relative) join them. false: every load in one program.
  bool exchange = true;
  int initial_active_loads = 4;
  double initial_active_fraction = 0.9;  ///< and every load within this fraction of the worst
  double exchange_tol = 1e-6;
  int max_added_loads = 1000;  ///< violated loads added per round at most (the worst first)
  int max_rounds = 40;         ///< programs solved per start at most (exchange and re-centring)
};

/// One local optimum found from one start.
struct LocalOptimum {
  std::vector<SurfacePoint> points;   ///< the k contact points (fixed ones included), in order
  double nlp_value = kInf;            ///< t at the NLP's solution [N]
  std::string status;                 ///< Ipopt's word for how it ended
  bool converged = false;
  int iterations = 0;                 ///< Ipopt iterations, over all rounds
  int recentres = 0;
  int rounds = 0;                     ///< programs solved (exchange rounds and re-centrings)
  int restarts = 0;                   ///< stalled programs restarted from their last iterate
  int active_loads = 0;               ///< loads in the last program
  double seconds = 0;                 ///< wall time of this start [s]
  /// Set by the planner when the exact re-evaluation refuses this optimum (why, in words): the
  /// plan then keeps the start's layout for it.
  std::string rejected;
};

/// The value of eq. 3.4's inner problem for every load at a layout [N] (the dedicated solver,
/// soft contacts through their fixed point); +inf for a load that cannot be resisted.
std::vector<double> load_values_N(const SynthesisProblem& problem, const std::vector<SurfacePoint>& points);

/// Runs the NLP from `start` (k surface points, fixed contacts at their places). Never throws
/// for solver trouble: a start that fails reports converged = false and the start's points.
LocalOptimum optimise_contacts(const SynthesisProblem& problem, const std::vector<SurfacePoint>& start,
                               const ContinuousOptions& options);

}  // namespace softgrasp

#pragma once
// `softgrasp plan`: the synthesis front end. Four methods (the proposal's section 3.4):
//   continuous (default): a coarse discrete search proposes starts; from the best few, the
//     single Ipopt program of continuous_synthesis.hpp moves the contacts continuously; every
//     local optimum is re-evaluated exactly by the analysis core (soft-contact fixed point,
//     damage limits, margin) and the best stable one wins.
//   fd, stochastic: the same starts and re-evaluation, with the proposal's two numerical local
//     methods instead of Ipopt: finite-difference gradient descent (fd_descent.hpp) and the
//     simulated-annealing neighbourhood search (stochastic_search.hpp), both on the exact
//     quality of layout_value.hpp. (Objective stiffness: the compass search of planner.cpp is
//     the local method of continuous, fd and stochastic alike; objective preload: the preload
//     program starts from their linf optima.)
//   exhaustive: the proposal's search (section 3.4.1) over every k-subset of n surface nodes,
//     the reference for the continuous result.
// A plan that is not stable (grasp stiffness not positive definite) is never returned as optimal.
// Objective preload (preload_synthesis.hpp, issue 15): the layout and ONE set of finger setpoints
//   for every load; continuous: from each linf local optimum (the starts above) the preload
//   program moves contacts and setpoints; exhaustive: the setpoints of the best discrete
//   layouts. Every plan is judged at its setpoints by the compliant response (hold_prediction.hpp)
//   under the problem's hand: the executable preload value beside eq. 3.4's per-load optimum.

#include <string>
#include <vector>

#include "softgrasp/grasp/grasp_eval.hpp"
#include "softgrasp/grasp/hold_stability.hpp"
#include "softgrasp/grasp/hold_prediction.hpp"
#include "softgrasp/synthesis/continuous_synthesis.hpp"
#include "softgrasp/synthesis/fd_descent.hpp"
#include "softgrasp/synthesis/preload_synthesis.hpp"
#include "softgrasp/synthesis/stochastic_search.hpp"
#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

enum class PlanMethod { kContinuous, kExhaustive, kFd, kStochastic };
const char* to_string(PlanMethod m);

/// What the plan optimises: the force criterion of the problem (linf or l2), or the
/// Lin-Burdick-Rimon stiffness quality (proposal 3.3, criterion 3) of the grasp at the preload
/// of its worst load, among grasps that resist every load (criterion: stiffness); or the
/// largest normal force the hand applies at one set of setpoints that holds every load stuck
/// (criterion: preload, preload_synthesis.hpp).
enum class PlanObjective { kForce, kStiffness, kPreload };
const char* to_string(PlanObjective o);

struct PlanOptions {
  PlanMethod method = PlanMethod::kContinuous;
  PlanObjective objective = PlanObjective::kForce;
  int coarse_nodes = 0;        ///< nodes of the start search (0: chosen from k)
  int starts = 6;              ///< local optimisations from the best coarse candidates (6: the
                               ///< fewest that beat exhaustive n = 1000 on every preset)
  int exhaustive_nodes = 1000; ///< n of --method exhaustive
  int threads = 2;
  bool quiet = true;           ///< no progress bar
  ContinuousOptions continuous;
  FdOptions fd;                ///< --method fd
  StochasticOptions stochastic;///< --method stochastic (start s runs with seed + s)
  PreloadOptions preload;      ///< objective preload (its `continuous` is set from the above)
};

/// Stability of the planned grasp (proposal 2.3, objective 2).
struct PlanStability {
  bool evaluated = false;              ///< false when materials are unknown (no stiffness)
  bool stable = false;                 ///< grasp stiffness positive definite at the planned preload
  double min_eigenvalue = 0;           ///< smallest eigenvalue of the symmetric part [N/m or N m/rad, scaled]
  double snap_scale = kInf;            ///< preload scale at which it stops being positive definite
  double stiffness_quality = 0;        ///< Lin-Burdick-Rimon worst principal stiffness [N/m]
};

/// The plan at its setpoints under the problem's hand (compliant response, hold_prediction.hpp).
struct PlanHold {
  bool evaluated = false;              ///< false when a contact lacks Hertz data
  std::vector<double> setpoints_N;     ///< P0_i: preload objective: synthesised; else default_setpoints_N
  HoldPrediction prediction;           ///< with the slip margin
  bool executable = false;             ///< every load held stuck within 1/sf and the damage limit
  double value_N = kInf;               ///< largest normal force any contact reaches, unloaded or loaded [N]
  double max_friction_use = 0;         ///< over the unloaded grasp and every load
  /// Stability at the setpoints, unloaded and under every load, with partial slip softening
  /// the contacts (grasp/hold_stability.hpp). The preload objective gates on it.
  HoldStability stability;
};

/// Stability of a grasp at the preload of its worst load (the contact normal forces the worst
/// load asks for: a balanced set, so the stiffness matrix is that of a self-balanced grasp).
/// Not evaluated when a contact lacks Hertz data.
PlanStability assess_stability(const GraspModel& model, const GraspEvaluation& evaluation);
/// Stability at given contact normal forces (a preload plan: the settled unloaded grasp's).
PlanStability assess_stability_at(const GraspModel& model, const std::vector<double>& preload_N);

struct Plan {
  PlanMethod method = PlanMethod::kContinuous;
  bool found = false;                  ///< a feasible, stable grasp was found
  std::vector<SurfacePoint> points;    ///< the k contacts
  std::vector<Eigen::Vector2d> uv_rad; ///< their surface coordinates (eta, omega)
  GraspModel model;
  GraspEvaluation evaluation;          ///< exact re-evaluation of the winner
  PlanStability stability;
  std::vector<LocalOptimum> local_optima;  ///< continuous, fd, stochastic: one per start
  std::vector<double> local_quality;       ///< exact quality of each local optimum [N] (inf: infeasible/unstable)
  int winner = -1;                         ///< index into local_optima
  PlanHold hold;                           ///< the plan at its setpoints (every objective)
  std::vector<PreloadOptimum> preload_optima;  ///< preload objective: one per distinct start layout
  int preload_winner = -1;                     ///< index into preload_optima
  double seed_quality = kInf;              ///< best quality of the discrete search
  int discrete_nodes = 0;
  long long discrete_subsets = 0;          ///< subsets the discrete search considered
  double seconds = 0;
  std::string message;                     ///< why nothing was found, when !found
};

/// True when the problem's contacts have a compliance (object material, an elastic body), so
/// the compliant response and the preload objective apply.
bool compliant_response_possible(const SynthesisProblem& problem);

/// Plans a grasp. Throws std::invalid_argument for a malformed problem.
Plan plan_grasp(const SynthesisProblem& problem, const PlanOptions& options);

/// Per contact: the fingertip penetration that yields normal force fn under the Hertz law
/// [m] (NaN without Hertz data) — the setpoint the hand is commanded with.
double penetration_setpoint_m(const GraspContact& c, double fn_N);

}  // namespace softgrasp

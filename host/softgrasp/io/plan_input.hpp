#pragma once
// The `softgrasp plan` input schema (YAML or JSON). Object, fingertip and loads read exactly
// as in `softgrasp eval` (eval_input.hpp); the rest says what to find:
//
//   object: {preset: apple}
//   fingertip: {preset: dragon_skin_30}
//   k: 3                            # number of contacts
//   mu: 0.36                        # default: object.mu
//   model: point                    # or soft
//   criterion: linf                 # or l2, stiffness, preload (one set of setpoints for every load)
//   hand: {preset: sim_cartesian}   # the hand holding the setpoints (io/hand_input.hpp); default sim_cartesian
//   safety: {friction: 1.25}        # friction use <= 1/1.25 at the setpoints (default 1.25)
//   loads:                          # default: weight in 26 orientations + shaking at 3 m/s^2
//     - {family: gravity, directions: 26}
//   constraints:
//     min_distance_m: 0.025         # fingertip size
//     exclusions: [{label: stem, axis: [0, 0, 1], half_angle_rad: 0.35}]
//     patches: [null, {axis: [-1, 0, 0], half_angle_rad: 1.0}, null]   # one per contact
//     fixed: [{index: 0, surface: [0.0, 0.0]}]
//   method: continuous              # or exhaustive, fd, stochastic (the flag overrides)
//   nodes: 1000                     # exhaustive: surface nodes
//   starts: 6                       # continuous, fd, stochastic: local optimisations
//   seed: 1                         # stochastic: the random sequence (start s uses seed + s)

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/synthesis/planner.hpp"

namespace softgrasp {

struct PlanSetup {
  SynthesisProblem problem;
  PlanOptions options;
  std::string fingertip_name;
};

/// The default load set: the object's weight in 26 orientations plus shaking (3 m/s^2 with
/// gravity, 26 directions).
std::vector<LoadCase> default_plan_loads(const GraspObject& object);

PlanSetup read_plan_input(const nlohmann::json& doc);

/// Sets the objective (and the eq. 3.4 criterion) from a criterion word: linf, l2, stiffness or
/// preload; InputError naming `field` otherwise.
void apply_plan_criterion(const std::string& criterion, const std::string& field, PlanSetup& setup);
/// InputError naming `field` when the objective cannot be planned for this problem (preload
/// without the contacts' compliance).
void check_plan_objective(const PlanSetup& setup, const std::string& field);

PlanMethod parse_plan_method(const std::string& s, const std::string& field);

/// What a caller may change of a read plan document (`softgrasp plan`'s flags, the Python API's
/// keyword arguments); empty / 0 / nullopt leaves the document's value. Errors name the field by
/// `names`: the CLI's option spelling (--method, -k) or the Python keyword (method, k).
struct PlanOverrides {
  std::string method, criterion;
  std::optional<int> nodes, starts, k;  ///< given: used or refused (< 1, or another method's option), never ignored
  std::optional<long long> seed;
  enum class Names { kCli, kKeyword } names = Names::kCli;
};
void apply_plan_overrides(const PlanOverrides& o, PlanSetup& setup);

}  // namespace softgrasp

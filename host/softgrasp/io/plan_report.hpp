#pragma once
// Output of `softgrasp plan`: a table, or one JSON document (--json / --out FILE) whose fields
// match `softgrasp eval --json` (feasible, criterion, quality, worst_load, margin, loads[] ...)
// plus the plan's own: format, method, contacts[] with surface, point_m, push_dir,
// planned_normal_force_N, penetration_setpoint_m; stability; local_optima; and `input`, an
// eval-schema document of the planned grasp, which `softgrasp eval PLAN.json` reads back
// (edit input.loads to re-check the plan under other loads).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "softgrasp/io/plan_input.hpp"

namespace softgrasp {

inline constexpr const char* kPlanFormat = "softgrasp-plan/1";

nlohmann::json plan_json(const PlanSetup& setup, const Plan& plan);
std::string plan_table(const PlanSetup& setup, const Plan& plan);

/// What a user should know before using a found plan (the table's `warning` lines, the JSON's
/// `warnings`): a damage margin under kSmallDamageMargin (the forces within 1/1.5 of the bruise
/// limit under the worst load); under criterion stiffness, a grasp that needs over 1.5 x the
/// force of the force-optimal grasp the discrete search found (the stiffest layout is bought
/// with force).
inline constexpr double kSmallDamageMargin = 1.5;
std::vector<std::string> plan_warnings(const PlanSetup& setup, const Plan& plan);

/// The eval-schema description of an object / fingertip (explicit values, no preset).
nlohmann::json object_schema_json(const GraspObject& object);
nlohmann::json fingertip_schema_json(const Fingertip& tip);

/// When `doc` is a plan document, its `input` part (eval schema); otherwise `doc` itself.
const nlohmann::json& eval_input_of(const nlohmann::json& doc);

}  // namespace softgrasp

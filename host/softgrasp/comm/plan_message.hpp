// A plan document (`softgrasp plan --out`, format softgrasp-plan/1, io/plan_report.hpp) as the
// LCM grasp_plan_t and back: the contacts' points, push directions, planned normal forces and
// penetration setpoints, with the plan's criterion, quality and margin. The message keeps the
// object frame; the run (plan_runner.hpp) maps it into the hand frame.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "softgrasp/grasp_plan_t.hpp"

namespace softgrasp::comm {

/// From a parsed plan document. Throws InputError naming the field ("contacts[1].push_dir")
/// when the document is not a usable plan (wrong format, no grasp found, missing values).
/// source: stored in the message (the file name). utime is left 0 (set it when publishing).
grasp_plan_t plan_message_from_json(const nlohmann::json& doc, const std::string& source = "");
/// Reads a plan file (JSON or YAML; io/document.hpp) into a message.
grasp_plan_t read_plan_message(const std::string& path);
/// The message as a JSON document with the plan's field names (format, method, criterion,
/// feasible, quality, margin, contacts[] with point_m, push_dir, surface, mu, model,
/// planned_normal_force_N, normal_force_limit_N, penetration_setpoint_m); NaN and inf as null.
nlohmann::json plan_message_json(const grasp_plan_t& m);

}  // namespace softgrasp::comm

#pragma once
// Hand description files (README "## Hand descriptions"): the `hand:` mapping of a YAML/JSON
// document (io/document.hpp load_document) into a validated HandModel.

#include <nlohmann/json.hpp>
#include <string>

#include "softgrasp/sim/hand_model.hpp"

namespace softgrasp {

/// Reads `doc["hand"]` (or doc itself when it has no `hand` key but has `fingers`/`preset`).
/// Throws InputError naming the field ("hand.fingers[1].joints[0].axis") on any bad or unknown
/// field. With `preset: NAME` the preset is the starting point: `name` overrides its name, and
/// each entry of `fingers` overrides the preset finger of the same index (every field of the
/// entry given replaces that field; joints listed replace the joint of the same index).
/// `hand: NAME` (a string) is the preset NAME as is.
HandModel read_hand(const nlohmann::json& doc);

/// read_hand(load_document(path)): InputError (field "") names the file when it cannot be parsed.
HandModel load_hand(const std::string& path);

/// The hand as a document in the same schema (every field spelled out); read_hand(write_hand(h))
/// reproduces h.
nlohmann::json write_hand(const HandModel& hand);

}  // namespace softgrasp

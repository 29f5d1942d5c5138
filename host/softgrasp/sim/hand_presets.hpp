#pragma once
// Built-in hands, each number with its source (proposal appendix A.5 / Table A.1, firmware
// hand configuration).

#include <string>
#include <vector>

#include "softgrasp/sim/hand_model.hpp"

namespace softgrasp {

/// "proposal_llr_2f" (proposal A.5 two-finger hand), "three_finger_3j" (firmware
/// three-finger hand). Throws InputError("hand.preset", ...) listing the names if unknown.
HandModel hand_preset(const std::string& name);

std::vector<std::string> hand_preset_names();

}  // namespace softgrasp

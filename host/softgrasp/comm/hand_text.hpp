// Words for the hand's numbers (modes, transition reasons, fault bits), all from the lists of
// firmware/core/include/softgrasp_fw/hand_protocol.h (SG_MODE_LIST, SG_REASON_LIST,
// SG_FAULT_LIST): a mode, reason or fault added there is named here without an edit.
#pragma once

#include <cstdint>
#include <string>

namespace softgrasp::comm {

const char* mode_name(int mode);       // "IDLE" .. "RELEASE", "unknown mode" for other values
const char* reason_name(int reason);   // "host request", "periodic", ...
std::string fault_names(uint32_t faults);  // "SETPOINT_STALE|FT_SILENT", "none" when 0
/// Parses a mode name (case-insensitive) or number; -1 when not a mode.
int parse_mode(const std::string& s);
/// "0 IDLE, 1 APPROACH, 2 GRASP, 3 HOLD, 4 RELEASE": the numbering, for plot labels and the LCM
/// types' comments.
std::string mode_legend();

}  // namespace softgrasp::comm

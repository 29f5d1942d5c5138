// Words for the hand's numbers (modes, transition reasons, fault bits of
// firmware/core/include/softgrasp_fw/hand_protocol.h), for messages, tables and logs.
#pragma once

#include <cstdint>
#include <string>

namespace softgrasp::comm {

const char* mode_name(int mode);       // "IDLE" .. "RELEASE", "mode 7?" for unknown values
const char* reason_name(int reason);   // "host request", "periodic", ...
std::string fault_names(uint32_t faults);  // "SETPOINT_STALE|FT_SILENT", "none" when 0
/// Parses a mode name (case-insensitive) or number; -1 when not a mode.
int parse_mode(const std::string& s);

}  // namespace softgrasp::comm

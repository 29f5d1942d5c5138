#include "softgrasp/comm/hand_text.hpp"

#include <cctype>

#include "softgrasp_fw/hand_protocol.h"

namespace softgrasp::comm {

static const char* const kModes[SG_MODE_COUNT_] = {"IDLE", "APPROACH", "GRASP", "HOLD", "RELEASE"};

const char* mode_name(int mode) {
  if (mode >= 0 && mode < static_cast<int>(SG_MODE_COUNT_)) return kModes[mode];
  return "unknown mode";
}

const char* reason_name(int reason) {
  switch (reason) {
    case SG_REASON_BOOT: return "boot";
    case SG_REASON_HOST_REQUEST: return "host request";
    case SG_REASON_SETPOINT_STALE: return "setpoint stale";
    case SG_REASON_STALE_RELEASE: return "setpoint stale, release";
    case SG_REASON_HB_LOST: return "host heartbeat lost";
    case SG_REASON_FAULT: return "fault";
    case SG_REASON_RELEASE_DONE: return "release done";
    case SG_REASON_REJECT_FAULT: return "refused: faults set";
    case SG_REASON_REJECT_NOT_READY: return "refused: not ready";
    case SG_REASON_REJECT_INVALID: return "refused: invalid";
    case SG_REASON_FAULTS_CLEARED: return "faults cleared";
    case SG_REASON_PERIODIC: return "periodic";
    default: return "unknown reason";
  }
}

std::string fault_names(uint32_t faults) {
  static const char* const kNames[] = {"SETPOINT_STALE", "HOST_HB_LOST", "FT_SILENT",  "FT_ERROR",
                                       "FT_CAN_RESET",   "SERVO_TIMEOUT", "SERVO_ERROR", "SERVO_COMM",
                                       "FORCE_LIMIT",    "CAN_BUS_OFF",  "LOOP_OVERRUN", "WATCHDOG_RESET",
                                       "CONFIG"};
  static_assert(sizeof kNames / sizeof kNames[0] == 13, "one name per SG_FAULT_* bit");
  if (faults == 0) return "none";
  std::string s;
  for (unsigned b = 0; b < 32; ++b) {
    if (!(faults & (1u << b))) continue;
    if (!s.empty()) s += "|";
    s += b < 13 ? kNames[b] : ("bit" + std::to_string(b));
  }
  return s;
}

int parse_mode(const std::string& s) {
  std::string u;
  for (char c : s) u += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (int m = 0; m < static_cast<int>(SG_MODE_COUNT_); ++m)
    if (u == kModes[m] || u == std::to_string(m)) return m;
  return -1;
}

}  // namespace softgrasp::comm

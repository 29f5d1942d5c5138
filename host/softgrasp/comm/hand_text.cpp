#include "softgrasp/comm/hand_text.hpp"

#include <cctype>

#include "softgrasp_fw/hand_protocol.h"

namespace softgrasp::comm {

namespace {

// Indexed by the mode's number (the list numbers them 0..COUNT-1: hand_protocol.h checks it).
#define SG_HOST_NAME_(name, number, text) #name,
const char* const kModes[SG_MODE_COUNT_] = {SG_MODE_LIST(SG_HOST_NAME_)};

struct FaultName {
  unsigned bit;
  const char* name;
};
#define SG_HOST_FAULT_(name, bit, text) {bit, #name},
const FaultName kFaults[] = {SG_FAULT_LIST(SG_HOST_FAULT_)};

}  // namespace

const char* mode_name(int mode) {
  if (mode >= 0 && mode < static_cast<int>(SG_MODE_COUNT_)) return kModes[mode];
  return "unknown mode";
}

const char* reason_name(int reason) {
  switch (reason) {
#define SG_HOST_REASON_(name, number, text) \
  case SG_REASON_##name:                    \
    return text;
    SG_REASON_LIST(SG_HOST_REASON_)
    default: return "unknown reason";
  }
}

std::string fault_names(uint32_t faults) {
  if (faults == 0) return "none";
  std::string s;
  for (unsigned b = 0; b < 32; ++b) {
    if (!(faults & (1u << b))) continue;
    if (!s.empty()) s += "|";
    const char* name = nullptr;
    for (const FaultName& f : kFaults)
      if (f.bit == b) name = f.name;
    s += name ? std::string(name) : "bit" + std::to_string(b);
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

std::string mode_legend() {
  std::string s;
  for (int m = 0; m < static_cast<int>(SG_MODE_COUNT_); ++m) s += (m ? ", " : "") + std::to_string(m) + " " + kModes[m];
  return s;
}

}  // namespace softgrasp::comm

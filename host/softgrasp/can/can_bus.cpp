// CAN URL parsing and the dispatch to the three backends (see can_bus.hpp).
#include "softgrasp/can/can_bus.hpp"

#include <cstdlib>

#include "softgrasp/can/sim_bus.hpp"
#include "softgrasp/can/slcan_bus.hpp"
#include "softgrasp/can/socketcan_bus.hpp"
#include "softgrasp/common/error.hpp"

namespace softgrasp {

const char* to_string(CanStatus s) {
  switch (s) {
    case CanStatus::kOk: return "ok";
    case CanStatus::kTimeout: return "timeout";
    case CanStatus::kMalformed: return "malformed";
    case CanStatus::kDown: return "down";
  }
  return "unknown";
}

CanUrl parse_can_url(const std::string& url) {
  static const char* kForms =
      "expected socketcan:IFACE, slcan:DEVICE[@BITRATE] or sim:NAME (e.g. socketcan:can0, "
      "slcan:/dev/ttyACM0@1000000, sim:hand)";
  const size_t colon = url.find(':');
  if (url.empty() || colon == std::string::npos) throw InputError(url, std::string("not a CAN bus URL: ") + kForms);
  CanUrl u;
  u.scheme = url.substr(0, colon);
  u.target = url.substr(colon + 1);
  if (u.scheme != "socketcan" && u.scheme != "slcan" && u.scheme != "sim")
    throw InputError(url, "unknown CAN bus scheme '" + u.scheme + "': " + kForms);
  if (u.scheme == "slcan") {
    const size_t at = u.target.rfind('@');
    if (at != std::string::npos) {
      const std::string b = u.target.substr(at + 1);
      u.target = u.target.substr(0, at);
      char* end = nullptr;
      const long v = b.empty() ? -1 : std::strtol(b.c_str(), &end, 10);
      if (v <= 0 || *end != '\0')
        throw InputError(url, "bitrate '" + b + "' is not a number of bit/s (e.g. slcan:/dev/ttyACM0@500000)");
      if (slcan_bitrate_code(v) < 0)
        throw InputError(url, "bitrate " + b + " bit/s has no SLCAN S-code: use one of 10000, 20000, 50000, "
                              "100000, 125000, 250000, 500000, 800000, 1000000");
      u.bitrate_bps = v;
    }
  }
  if (u.target.empty()) {
    const char* what = u.scheme == "socketcan" ? "interface name" : u.scheme == "slcan" ? "serial device" : "bus name";
    throw InputError(url, std::string("missing ") + what + " after '" + u.scheme + ":': " + kForms);
  }
  return u;
}

std::unique_ptr<CanBus> open_can_bus(const std::string& url) {
  const CanUrl u = parse_can_url(url);
  if (u.scheme == "socketcan") return open_socketcan_bus(u.target, url);
  if (u.scheme == "slcan") return open_slcan_bus(u.target, u.bitrate_bps, url);
  return open_sim_bus(u.target, url);
}

}  // namespace softgrasp

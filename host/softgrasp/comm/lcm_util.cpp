#include "softgrasp/comm/lcm_util.hpp"

#include <poll.h>
#include <time.h>

#include "softgrasp/comm/channels.hpp"
#include "softgrasp/common/error.hpp"

namespace softgrasp::comm {

static int64_t clock_us(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}
int64_t utime_now() { return clock_us(CLOCK_REALTIME); }
int64_t monotonic_us() { return clock_us(CLOCK_MONOTONIC); }

void pump_lcm(lcm::LCM& lcm, int ms, int poll_ms) {
  const int64_t end = monotonic_us() + static_cast<int64_t>(ms) * 1000;
  do {
    pollfd pf{lcm.getFileno(), POLLIN, 0};
    poll(&pf, 1, poll_ms);
    // Drain what arrived (bounded: a flood cannot hold the caller past its deadline forever).
    for (int n = 0; n < 1000 && lcm.handleTimeout(0) > 0; ++n) {
    }
  } while (monotonic_us() < end);
}

const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kEmpty: return "empty message";
    case DecodeStatus::kBadFingerprint: return "wrong type (fingerprint does not match)";
    case DecodeStatus::kTruncated: return "truncated or corrupt";
    case DecodeStatus::kTrailingBytes: return "trailing bytes after the message";
    case DecodeStatus::kCorrupt: return "corrupt (a string length or array count the decoder refused)";
  }
  return "?";
}

int64_t fingerprint_of(const void* data, size_t size) {
  if (size < 8) return 0;
  const auto* p = static_cast<const uint8_t*>(data);
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<int64_t>(v);
}

std::unique_ptr<lcm::LCM> open_lcm(const std::string& url, const std::string& field) {
  const std::string u = url.empty() ? channels::kDefaultUrl : url;
  auto l = std::make_unique<lcm::LCM>(u);
  if (!l->good())
    throw InputError(field, "cannot open LCM at '" + u +
                                "' (expected udpm://GROUP:PORT?ttl=0, memq:// or file://PATH?mode=w; "
                                "udpm needs a multicast route: ip route add 224.0.0.0/4 dev lo)");
  return l;
}

}  // namespace softgrasp::comm

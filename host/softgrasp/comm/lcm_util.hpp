// Small LCM helpers shared by the bridge, the runner and the log tools: time stamps, checked
// decoding (fingerprint, truncation, trailing bytes told apart, so a malformed message is
// counted and named, never fatal) and opening an LCM instance with a message that says why not.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "softgrasp/comm/lcm_wire_check.hpp"

namespace softgrasp::comm {

/// Microseconds since the Unix epoch (the `utime` of every message).
int64_t utime_now();
/// Monotonic microseconds (timing of the bridge and the runner; not comparable across hosts).
int64_t monotonic_us();

/// Delivers every LCM message that arrives for `ms` milliseconds (each wait on the socket at
/// most poll_ms, so a caller's interrupt flag is seen that often), then returns. The HIL's
/// supervisor loops (hil/chain.cpp, hil/serve.cpp) run their handlers this way between actions.
void pump_lcm(lcm::LCM& lcm, int ms, int poll_ms);

enum class DecodeStatus { kOk, kEmpty, kBadFingerprint, kTruncated, kTrailingBytes, kCorrupt };
const char* to_string(DecodeStatus s);

/// The 8-byte fingerprint at the start of an encoded message (big-endian), 0 when too short.
int64_t fingerprint_of(const void* data, size_t size);

/// Decodes one message of type T from exactly `size` bytes. Never throws and never lets the
/// generated decoder read a length it cannot hold: lcm-gen's decoders trust string lengths and
/// array counts (zero or less: std::length_error; INT32_MIN: a read 2 GiB past the buffer; a
/// huge count: an unbounded allocation; issue 17, item 3: one such hand_status_t ended
/// `softgrasp run` mid-grasp). The layout is checked first (lcm_wire_check.hpp); a message
/// that fails, or makes the decoder throw all the same, is kCorrupt and dropped like any other
/// malformed one.
template <typename T>
DecodeStatus decode_checked(const void* data, size_t size, T& out) noexcept {
  if (size == 0) return DecodeStatus::kEmpty;
  if (size < 8 || fingerprint_of(data, size) != T::getHash()) return DecodeStatus::kBadFingerprint;
  if (size > static_cast<size_t>(INT32_MAX)) return DecodeStatus::kCorrupt;
  const WireLayout layout = wire_layout(data, size);
  if (layout == WireLayout::kBadLength) return DecodeStatus::kCorrupt;
  if (layout == WireLayout::kShort) return DecodeStatus::kTruncated;
  int n = -1;
  try {
    n = out.decode(data, 0, static_cast<int>(size));
  } catch (...) {
    return DecodeStatus::kCorrupt;
  }
  if (n < 0) return DecodeStatus::kTruncated;
  if (static_cast<size_t>(n) != size) return DecodeStatus::kTrailingBytes;
  return DecodeStatus::kOk;
}

/// Opens LCM on url ("" = channels::kDefaultUrl). Throws InputError(field, ...) naming the URL
/// when the provider cannot be created.
std::unique_ptr<lcm::LCM> open_lcm(const std::string& url, const std::string& field = "--lcm-url");

}  // namespace softgrasp::comm

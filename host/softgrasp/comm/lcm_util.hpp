// Small LCM helpers shared by the bridge, the runner and the log tools: time stamps, checked
// decoding (fingerprint, truncation, trailing bytes told apart, so a malformed message is
// counted and named, never fatal) and opening an LCM instance with a message that says why not.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

namespace softgrasp::comm {

/// Microseconds since the Unix epoch (the `utime` of every message).
int64_t utime_now();
/// Monotonic microseconds (timing of the bridge and the runner; not comparable across hosts).
int64_t monotonic_us();

enum class DecodeStatus { kOk, kEmpty, kBadFingerprint, kTruncated, kTrailingBytes };
const char* to_string(DecodeStatus s);

/// The 8-byte fingerprint at the start of an encoded message (big-endian), 0 when too short.
int64_t fingerprint_of(const void* data, size_t size);

/// Decodes one message of type T from exactly `size` bytes.
template <typename T>
DecodeStatus decode_checked(const void* data, size_t size, T& out) {
  if (size == 0) return DecodeStatus::kEmpty;
  if (size < 8 || fingerprint_of(data, size) != T::getHash()) return DecodeStatus::kBadFingerprint;
  const int n = out.decode(data, 0, static_cast<int>(size));
  if (n < 0) return DecodeStatus::kTruncated;
  if (static_cast<size_t>(n) != size) return DecodeStatus::kTrailingBytes;
  return DecodeStatus::kOk;
}

/// Opens LCM on url ("" = channels::kDefaultUrl). Throws InputError(field, ...) naming the URL
/// when the provider cannot be created.
std::unique_ptr<lcm::LCM> open_lcm(const std::string& url, const std::string& field = "--lcm-url");

}  // namespace softgrasp::comm

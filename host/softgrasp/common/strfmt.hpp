// strfmt: printf into a std::string, for numbers in messages, verdicts and table rows (one
// helper instead of one per file). The result is cut at 255 characters.
#pragma once

#include <cstdio>
#include <string>

namespace softgrasp {

template <typename... Args>
std::string strfmt(const char* format, Args... args) {
  char b[256];
  std::snprintf(b, sizeof b, format, args...);
  return b;
}

}  // namespace softgrasp

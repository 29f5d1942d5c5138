#pragma once
// The version line of every program (`--version`) and the build block of every JSON output.
#include <string>

#include "softgrasp/common/version.h"

namespace softgrasp {

/// "softgrasp-plant 0.1.0 (commit 6bfdc77a1b2c)".
inline std::string version_line(const std::string& program) {
  return program + " " + softgrasp_version + " (commit " + softgrasp_commit + ")";
}

}  // namespace softgrasp

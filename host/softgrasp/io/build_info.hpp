#pragma once
// The build block every JSON output carries ("softgrasp": {"version", "commit"}), so a result
// file says which program made it (common/version.h).
#include <nlohmann/json.hpp>

#include <string>

#include "softgrasp/common/version.h"

namespace softgrasp {

inline nlohmann::json build_info_json() {
  return {{"version", std::string(softgrasp_version)}, {"commit", std::string(softgrasp_commit)}};
}

}  // namespace softgrasp

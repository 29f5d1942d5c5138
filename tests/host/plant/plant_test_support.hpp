// Shared by the plant suites: a minimal softgrasp-plan/1 document (the plant reads only its
// input.object and input.fingertip) and the paths of the programs the CLI suites run.
#pragma once

#include <string>

namespace planttest {

// The apple preset (0.23 kg, E 2 MPa, nu 0.385, mu 0.36, damage 0.29 MPa) with a Dragon Skin 30
// tip of 12.5 mm, three contacts around its equator and its weight as the one load.
inline const char* kApplePlan = R"({"format": "softgrasp-plan/1",
 "input": {"object": {"preset": "apple"}, "fingertip": {"preset": "dragon_skin_30"},
           "contacts": [{"surface": [0.0, 0.0]}, {"surface": [0.0, 2.0944]}, {"surface": [0.0, 4.1888]}],
           "loads": [{"wrench": [0, 0, -2.26, 0, 0, 0]}]}})";

inline const std::string kPlantBin = std::string(SOFTGRASP_BIN_DIR) + "/softgrasp-plant";
inline const std::string kFirmwareBin = std::string(SOFTGRASP_BIN_DIR) + "/softgrasp_fw_posix";

}  // namespace planttest

// LCM channel names of softgrasp: the one place (lcm_types/README.md lists them with their
// types and rates). Every program that publishes or subscribes takes its names from here.
#pragma once

namespace softgrasp::channels {

inline constexpr const char* kPlan = "SOFTGRASP_PLAN";                  // grasp_plan_t, on demand
inline constexpr const char* kSetpoints = "SOFTGRASP_SETPOINTS";        // hand_setpoints_t, host -> bridge
inline constexpr const char* kCommand = "SOFTGRASP_COMMAND";            // hand_command_t, host -> bridge
inline constexpr const char* kHandState = "SOFTGRASP_HAND_STATE";       // hand_state_t, bridge -> host, 50 Hz
inline constexpr const char* kWrench = "SOFTGRASP_WRENCH";              // fingertip_wrench_t, bridge -> host, 50 Hz
inline constexpr const char* kHandStatus = "SOFTGRASP_HAND_STATUS";     // hand_status_t, bridge -> host, 50 Hz + transitions
inline constexpr const char* kBridgeStatus = "SOFTGRASP_BRIDGE_STATUS"; // bridge_status_t, 1 Hz + changes
inline constexpr const char* kLoadTest = "SOFTGRASP_LOAD_TEST";         // load_test_event_t, on events
inline constexpr const char* kPlantCommand = "SOFTGRASP_PLANT_COMMAND"; // plant_command_t, test rig -> softgrasp-plant
inline constexpr const char* kPlantState = "SOFTGRASP_PLANT_STATE";     // plant_state_t, softgrasp-plant, 100 Hz

// Regular expression matching every channel above (lcm-logger -c, lcm-spy).
inline constexpr const char* kAllRegex = "SOFTGRASP_.*";

// Default LCM URL of the tools: the library's own default (udpm 239.255.76.67:7667) with
// ttl=0, so nothing leaves the machine unless the user asks for it.
inline constexpr const char* kDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";

}  // namespace softgrasp::channels

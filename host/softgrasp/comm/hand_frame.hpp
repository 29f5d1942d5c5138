// The hand frame's conventions that the host programs share (`softgrasp run`, softgrasp-plant):
// the palm's centre is the origin, z along the palm's normal, fingers at azimuth 120 f deg
// (firmware/core/hand_config.c). One default object position, so the planner's side and the
// plant's side agree when neither is told (they disagreed: 0.09 m and 0.10 m).
#pragma once

namespace softgrasp::hand_frame {

/// Object centre in the hand frame when no --object-position is given [m].
inline constexpr double kDefaultObjectPosition_m[3] = {0.0, 0.0, 0.09};

}  // namespace softgrasp::hand_frame

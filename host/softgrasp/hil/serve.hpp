// `softgrasp-hil --serve`: the simulated hand kept up for a user's own commands (issue 18's
// walk-through). The Rig (rig.hpp: firmware, plant with the object placed for the plan, bridge,
// LCM log) runs in a network namespace of a fixed name, so that `ip netns exec NAME softgrasp run
// PLAN --place-for-hand ...` reaches it; this process plays the lab assistant of a real rig:
// the set-up support (the plant's fixture) holds the object until the hand holds it, is taken
// away 0.3 s into HOLD (the grasp alone holds the object, as in the HIL's nominal run), and is
// put back when the hand lets go; each hold is reported (moved, turned, peak force and pressure).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "softgrasp/hil/chain.hpp"
#include "softgrasp/hil/rig.hpp"

namespace softgrasp::hil {

/// The namespace `softgrasp-hil --serve` and `make hand` use.
inline constexpr const char* kServeNamespace = "softgrasp-hand";

struct ServeOptions {
  RigConfig rig;
  std::string netns = kServeNamespace;
  double seconds = 0;                      // stop after this long (0: on SIGINT/SIGTERM only)
  double contact_height_m = kDefaultContactHeight_m;
  std::vector<double> gains{200, 12, 2000, 10};  // sent by the printed run command (ChainConfig's)
  std::function<void(const std::string&)> print;
};

/// The `softgrasp run` command line that runs the plan on the served hand as the HIL's nominal
/// scenario does (placed for the hand, planned forces commanded, the plan's fingertip, the HIL's
/// gains), prefixed by `ip netns exec NAME`.
std::string serve_run_command(const HilPlan& hp, const ServeOptions& opt);

/// Runs the served hand until opt.seconds pass or an interrupt arrives; returns 0, or 3 when a
/// process of the rig failed (said through opt.print).
int serve_hand(const HilPlan& hp, const ServeOptions& opt);

}  // namespace softgrasp::hil

#include "softgrasp/hil/serve.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <lcm/lcm-cpp.hpp>

#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/hand_text.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/common/strfmt.hpp"
#include "softgrasp/hand_status_t.hpp"
#include "softgrasp/hil/process.hpp"
#include "softgrasp/plant_command_t.hpp"
#include "softgrasp/plant_state_t.hpp"
extern "C" {
#include "softgrasp_fw/hand_protocol.h"
}

namespace softgrasp::hil {

namespace {

// The fixture goes 0.3 s into HOLD (the HIL's nominal run: chain.cpp), the reference pose is
// marked 0.3 s later; an object that moves over 10 mm is dropped (the HIL's "dropped").
constexpr double kFixtureOffS = 0.3, kMarkAfterS = 0.3, kDroppedM = 0.01;

struct Watch {
  hand_status_t status{};
  plant_state_t state{};
  bool have_status = false, have_state = false;
  void on_raw(const lcm::ReceiveBuffer* rb, const std::string& ch) {
    if (ch == channels::kHandStatus) have_status = comm::decode_checked(rb->data, rb->data_size, status) == comm::DecodeStatus::kOk || have_status;
    if (ch == channels::kPlantState) have_state = comm::decode_checked(rb->data, rb->data_size, state) == comm::DecodeStatus::kOk || have_state;
  }
};

}  // namespace

std::string serve_run_command(const HilPlan& hp, const ServeOptions& opt) {
  std::string g;
  for (double v : opt.gains) g += (g.empty() ? "" : ",") + strfmt("%g", v);
  std::string cmd = "ip netns exec " + opt.netns + " " + opt.rig.bin_dir + "/softgrasp run " + hp.path + " --place-for-hand";
  if (opt.contact_height_m != kDefaultContactHeight_m) cmd += strfmt(" --contact-height-m %g", opt.contact_height_m);
  cmd += " --target force";
  if (hp.fingertip_radius_m > 0) cmd += " --fingertip-radius-m plan";
  if (opt.gains.size() == 4) cmd += " --gains " + g;
  return cmd;
}

int serve_hand(const HilPlan& hp, const ServeOptions& opt) {
  auto say = [&](const std::string& s) {
    if (opt.print) opt.print(s);
  };
  Rig rig;
  const int64_t t0 = now_us();
  auto t = [&] { return static_cast<double>(now_us() - t0) / 1e6; };
  try {
    rig.start(opt.rig, hp.path, hp.placement);
    auto lcm = comm::open_lcm(opt.rig.lcm_url);
    Watch w;
    lcm::Subscription* s1 = lcm->subscribe(channels::kHandStatus, &Watch::on_raw, &w);
    lcm::Subscription* s2 = lcm->subscribe(channels::kPlantState, &Watch::on_raw, &w);
    int seq = 0;
    auto command = [&](const char* kind, double value, const char* note) {
      plant_command_t c{};
      c.utime = comm::utime_now();
      c.seq = ++seq;
      c.kind = kind;
      c.value = value;
      c.note = note;
      lcm->publish(channels::kPlantCommand, &c);
    };
    auto pump = [&](int ms) { comm::pump_lcm(*lcm, ms, 5); };
    command("fixture", 1, "set-up support until the hand holds");
    const int k = hp.plan.num_contacts, want_ready = (1 << 3) - 1;
    for (int i = 0; i < 200 && !(w.have_status && (w.status.ready & want_ready) == want_ready) && !interrupt_requested(); ++i) pump(50);
    if (!w.have_status) throw std::runtime_error("the hand sent no status in 10 s (the bridge's output: " + opt.rig.dir + "/bridge.err)");
    say(strfmt("softgrasp-hil: hand ready in network namespace %s (firmware %s, plant, bridge; LCM log %s)", opt.netns.c_str(),
               opt.rig.target.c_str(), rig.lcm_log().c_str()));
    say("run the plan on it from another terminal, as root:\n  " + serve_run_command(hp, opt));
    say(opt.seconds > 0 ? strfmt("the hand stops after %g s or on Ctrl-C", opt.seconds) : std::string("Ctrl-C stops the hand"));

    int mode = w.status.mode;
    double hold_t0 = -1, peak_disp_m = 0, peak_rot_rad = 0, peak_fn_N[3] = {0, 0, 0}, peak_p_Pa = 0;
    bool fixture_off = false, marked = false, contacts_kept = true;
    int holds = 0;
    while (!interrupt_requested() && (opt.seconds <= 0 || t() < opt.seconds)) {
      pump(10);
      std::string who;
      if (!rig.alive(&who)) {
        say("softgrasp-hil: the served hand stopped: " + who);
        lcm->unsubscribe(s1);
        lcm->unsubscribe(s2);
        return 3;
      }
      const int m = w.status.mode;
      if (m != mode) {
        say(strfmt("hand: %s -> %s at %.2f s", comm::mode_name(mode), comm::mode_name(m), t()) +
            (w.status.faults ? " (faults: " + comm::fault_names(static_cast<uint32_t>(w.status.faults)) + ")" : std::string()));
        if (m == SG_MODE_HOLD) {
          hold_t0 = t();
          fixture_off = marked = false;
          contacts_kept = true;
          peak_disp_m = peak_rot_rad = peak_p_Pa = 0;
          std::fill(std::begin(peak_fn_N), std::end(peak_fn_N), 0.0);
        }
        if (mode == SG_MODE_HOLD && fixture_off) {
          command("fixture", 1, "the hand let go: the support takes the object back");
          ++holds;
          std::string fn;
          for (int f = 0; f < k; ++f) fn += (f ? "/" : "") + strfmt("%.2f", peak_fn_N[f]);
          const bool dropped = peak_disp_m > kDroppedM || !contacts_kept;
          say(strfmt("hand: hold %d: %s without the support for %.2f s; object moved at most %.2f mm, turned %.4f rad; peak true "
                     "normal force %s N; peak pressure %.0f of %.0f kPa",
                     holds, dropped ? "DROPPED" : "held", t() - hold_t0 - kFixtureOffS, 1e3 * peak_disp_m, peak_rot_rad, fn.c_str(), 1e-3 * peak_p_Pa,
                     1e-3 * w.state.damage_pressure_Pa));
          fixture_off = false;
        }
        mode = m;
      }
      if (m != SG_MODE_HOLD || !w.have_state) continue;
      int active = 0;
      for (int f = 0; f < 3; ++f) active += w.state.contact_active[f] ? 1 : 0;
      if (!fixture_off && t() - hold_t0 >= kFixtureOffS && active >= k) {
        command("fixture", 0, "the grasp alone holds the object");
        fixture_off = true;
        say("hand: HOLD with every contact: the support is away, the grasp alone holds the object");
      }
      if (fixture_off && !marked && t() - hold_t0 >= kFixtureOffS + kMarkAfterS) {
        command("mark", 0, "reference pose");
        marked = true;
      }
      // plant states sent before the mark still carry the pose and peaks before it
      if (marked && t() - hold_t0 >= kFixtureOffS + kMarkAfterS + 0.05) {
        const double d = std::sqrt(w.state.displacement_m[0] * w.state.displacement_m[0] + w.state.displacement_m[1] * w.state.displacement_m[1] +
                                   w.state.displacement_m[2] * w.state.displacement_m[2]);
        peak_disp_m = std::max(peak_disp_m, d);
        peak_rot_rad = std::max(peak_rot_rad, w.state.rotation_rad);
        for (int f = 0; f < 3; ++f) {
          peak_fn_N[f] = std::max(peak_fn_N[f], w.state.peak_normal_force_N[f]);
          peak_p_Pa = std::max(peak_p_Pa, w.state.peak_pressure_Pa[f]);
        }
        if (active < k) contacts_kept = false;
      }
    }
    lcm->unsubscribe(s1);
    lcm->unsubscribe(s2);
    say(strfmt("softgrasp-hil: stopping the hand after %.1f s (%d hold%s reported)", t(), holds, holds == 1 ? "" : "s"));
  } catch (const std::exception& e) {
    say(std::string("softgrasp-hil: the served hand failed: ") + e.what());
    rig.stop();
    return 3;
  }
  rig.stop();
  return 0;
}

}  // namespace softgrasp::hil

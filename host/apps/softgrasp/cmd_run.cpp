// softgrasp run PLAN.json [--lcm-url URL] [--timeout S] [--object-position X,Y,Z] [--object-quat
// W,X,Y,Z] [--target penetration|force] [--force-scale K] [--fingertip-radius-m M|plan]
// [--gains KPG,KDG,KPP,KDP] [--hold S] [--hold-mode force|lock] ...: execute a grasp plan on the hand over LCM through
// softgrasp-bridge (host/softgrasp/comm/plan_runner.hpp), with a live table of planned versus
// measured normal force per finger. Exit 0 the plan was executed, 1 the hand faulted, refused
// or never reached contact (the message says which), 2 bad plan or arguments.
#include <poll.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <iostream>

#include <iterator>

#include "command.hpp"
#include "softgrasp/comm/hand_frame.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/comm/plan_message.hpp"
#include "softgrasp/comm/plan_runner.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/hil/placement.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/eval_input.hpp"
#include "softgrasp/io/plan_report.hpp"
extern "C" {
#include "softgrasp_fw/hand_protocol.h"
}

namespace {

// Steps the run until it is done; after timeout_s the run is aborted (RELEASE requested) and
// given release_s + 1 s more to finish.
void run_until_done(softgrasp::comm::PlanRunner& runner, double timeout_s, double release_s) {
  using namespace softgrasp;
  const int64_t t0 = comm::monotonic_us();
  bool aborted = false;
  while (!runner.step(comm::monotonic_us())) {
    const int64_t t = comm::monotonic_us() - t0;
    if (t > static_cast<int64_t>(timeout_s * 1e6) && !aborted) {
      aborted = true;  // release the hand before exiting
      char why[64];
      std::snprintf(why, sizeof why, "gave up after --timeout %g s", timeout_s);
      runner.abort(why);
    }
    if (t > static_cast<int64_t>((timeout_s + release_s + 1.0) * 1e6)) break;
    pollfd pf{runner.lcm_fd(), POLLIN, 0};
    poll(&pf, 1, 5);
  }
}

}  // namespace

softgrasp::cli::Command add_run_command(CLI::App& parent) {
  using namespace softgrasp;
  struct Args {
    std::string lcm_url = channels::kDefaultUrl, target = "penetration", hold_mode = "force";
    std::vector<double> position{std::begin(hand_frame::kDefaultObjectPosition_m), std::end(hand_frame::kDefaultObjectPosition_m)},
        quat{1.0, 0.0, 0.0, 0.0}, gains;
    std::string fingertip_radius = "0";
    double timeout_s = 30, hold_s = 2, approach_s = 2, contact_s = 5, force_limit_N = 0, hand_timeout_s = 2, force_scale = 1;
    double contact_height_m = hil::kDefaultContactHeight_m;
    bool tare = false, place_for_hand = false;
  };
  auto a = std::make_shared<Args>();
  cli::Command c;
  c.file = std::make_shared<std::string>();
  CLI::App* p = parent.add_subcommand("run", "Execute a grasp plan on the hand over LCM (approach, grasp, hold, release)");
  c.app = p;
  p->add_option("PLAN", *c.file, "plan written by softgrasp plan --out (format softgrasp-plan/1)")->required();
  p->add_option("--lcm-url", a->lcm_url, "LCM provider (default udpm://239.255.76.67:7667?ttl=0)");
  p->add_option("--timeout", a->timeout_s, "give up (exit 1) after this many seconds in all (default 30)")->check(CLI::PositiveNumber);
  p->add_option("--object-position", a->position, "object centre in the hand frame, X,Y,Z [m] (softgrasp-hil prints the pose it uses)")
      ->delimiter(',')->expected(3);
  p->add_option("--object-quat", a->quat, "object orientation in the hand frame, unit quaternion W,X,Y,Z (default 1,0,0,0; softgrasp-hil prints the one it places the object at)")
      ->delimiter(',')->expected(4);
  p->add_flag("--place-for-hand", a->place_for_hand,
              "place the object where the three-finger hand reaches the plan's contacts, as softgrasp-hil does: each contact "
              "assigned to the finger at its azimuth, the contacts' plane parallel to the palm, their centroid on the palm axis at "
              "--contact-height-m (instead of --object-position and --object-quat)");
  p->add_option("--contact-height-m", a->contact_height_m,
                "with --place-for-hand: height of the contacts' centroid above the palm [m] (default 0.14)")
      ->check(CLI::Range(0.02, 0.2));
  p->add_option("--target", a->target, "command the plan's penetration setpoints (default) or its planned normal forces: penetration|force");
  p->add_option("--force-scale", a->force_scale, "with --target force: command the plan's forces x this (default 1: a plan of preloads for the hand's model is "
                "commanded as it is)")
      ->check(CLI::Range(0.1, 10.0));
  p->add_option("--fingertip-radius-m", a->fingertip_radius,
                "the hand positions its fingertip centre: send each contact point moved out by this radius [m], or 'plan' for the plan's "
                "fingertip (default 0: the points as planned)");
  p->add_option("--gains", a->gains, "finger gains sent with every command KP_GRASP,KD_GRASP,KP_POS,KD_POS [N/m, N s/m] (default: the hand's own)")
      ->delimiter(',')->expected(4)->check(CLI::Range(0.0, 65535.0));
  p->add_option("--hold", a->hold_s, "seconds to hold before releasing (default 2)")->check(CLI::NonNegativeNumber);
  p->add_option("--hold-mode", a->hold_mode,
                "how HOLD holds: force (the normal force loop goes on; default) or lock (each fingertip locked once its force has "
                "settled at the target: a spring of Kp_pos along the push direction)");
  p->add_option("--approach", a->approach_s, "longest approach before grasping [s] (default 2)")->check(CLI::NonNegativeNumber);
  p->add_option("--contact-timeout", a->contact_s, "seconds of GRASP allowed to reach the planned forces (default 5)")->check(CLI::PositiveNumber);
  p->add_option("--force-limit-N", a->force_limit_N, "normal force limit per finger [N] (default: the plan's damage limits)")->check(CLI::NonNegativeNumber);
  p->add_option("--hand-timeout", a->hand_timeout_s, "seconds without hand status before the run fails (default 2)")->check(CLI::PositiveNumber);
  p->add_flag("--tare", a->tare, "re-tare the fingertip F/T sensors before the approach");
  c.run = [a, p, file = c.file]() {
    grasp_plan_t plan = comm::read_plan_message(*file);
    comm::RunOptions opt;
    if (a->target != "penetration" && a->target != "force") throw InputError("--target", "expected penetration or force, got '" + a->target + "'");
    opt.force_target = a->target == "force";
    if (a->hold_mode != "force" && a->hold_mode != "lock") throw InputError("--hold-mode", "expected force or lock, got '" + a->hold_mode + "'");
    opt.hold_mode = a->hold_mode == "lock" ? SG_HOLD_LOCK : SG_HOLD_FORCE;
    if (a->force_scale != 1.0) {
      if (!opt.force_target) throw InputError("--force-scale", "scales the planned forces: it needs --target force");
      for (int f = 0; f < plan.num_contacts; ++f) plan.contacts[static_cast<size_t>(f)].planned_normal_force_N *= a->force_scale;
    }
    Eigen::Quaterniond q(a->quat[0], a->quat[1], a->quat[2], a->quat[3]);
    if (!q.coeffs().allFinite() || std::fabs(q.norm() - 1.0) > 1e-3)
      throw InputError("--object-quat", "expected a unit quaternion W,X,Y,Z (norm " + std::to_string(q.norm()) + ")");
    opt.object_rotation = q.normalized();
    if (a->fingertip_radius == "plan") {
      const EvalSetup setup = read_eval_input(eval_input_of(load_document(*file)));
      if (!(std::isfinite(setup.fingertip.radius_m) && setup.fingertip.radius_m > 0))
        throw InputError("--fingertip-radius-m", "the plan " + *file + " names no fingertip radius: give it in metres");
      opt.fingertip_radius_m = setup.fingertip.radius_m;
    } else {
      char* end = nullptr;
      const double r = std::strtod(a->fingertip_radius.c_str(), &end);
      if (end == a->fingertip_radius.c_str() || *end || !std::isfinite(r) || r < 0 || r > 0.1)
        throw InputError("--fingertip-radius-m", "expected a radius in metres (0 .. 0.1) or 'plan', got '" + a->fingertip_radius + "'");
      opt.fingertip_radius_m = r;
    }
    if (a->gains.size() == 4) {
      opt.send_gains = true;
      opt.kp_grasp_N_per_m = a->gains[0];
      opt.kd_grasp_Ns_per_m = a->gains[1];
      opt.kp_pos_N_per_m = a->gains[2];
      opt.kd_pos_Ns_per_m = a->gains[3];
    }
    for (int i = 0; i < 3; ++i) {
      if (!std::isfinite(a->position[static_cast<size_t>(i)])) throw InputError("--object-position", "not a finite number");
      opt.object_position_m[i] = a->position[static_cast<size_t>(i)];
    }
    if (p->count("--contact-height-m") > 0 && !a->place_for_hand) throw InputError("--contact-height-m", "places the object only with --place-for-hand");
    if (a->place_for_hand) {
      if (p->count("--object-position") > 0 || p->count("--object-quat") > 0)
        throw InputError("--place-for-hand", "computes the object's pose: give it or --object-position/--object-quat, not both");
      if (plan.num_contacts < 2 || plan.num_contacts > 3)
        throw InputError("--place-for-hand", "the three-finger hand takes 2 or 3 contacts; the plan " + *file + " has " + std::to_string(plan.num_contacts));
      const hil::Placement pl = hil::place_plan(plan, a->contact_height_m);
      plan = hil::plan_in_finger_order(plan, pl);  // the runner sends contact f to finger f
      opt.object_position_m = pl.p_HO_m;
      opt.object_rotation = pl.R_HO;
      char b[256];
      std::snprintf(b, sizeof b, "placed for the hand: object at %.6g,%.6g,%.6g m, orientation %.6g,%.6g,%.6g,%.6g (W,X,Y,Z)\n", pl.p_HO_m.x(),
                    pl.p_HO_m.y(), pl.p_HO_m.z(), pl.R_HO.w(), pl.R_HO.x(), pl.R_HO.y(), pl.R_HO.z());
      cli::print(b);
    }
    opt.hold_s = a->hold_s;
    opt.approach_s = a->approach_s;
    opt.contact_timeout_s = a->contact_s;
    opt.force_limit_N = a->force_limit_N;
    opt.hand_timeout_s = a->hand_timeout_s;
    opt.tare = a->tare;
    auto lcm = comm::open_lcm(a->lcm_url);
    comm::PlanRunner runner(*lcm, plan, opt, [](const std::string& s) { cli::print(s + "\n"); });
    cli::print("run " + *file + ": " + std::to_string(plan.num_contacts) + " contacts on LCM " + a->lcm_url + "\n");
    try {
      run_until_done(runner, a->timeout_s, opt.release_timeout_s);
    } catch (...) {
      runner.release_now();  // a run that must stop asks the hand to release first
      throw;
    }
    if (runner.lcm_malformed() > 0)
      std::cerr << "softgrasp run: dropped " << runner.lcm_malformed() << " malformed LCM message(s)\n";
    if (runner.exit_code() != 0 || !runner.finished()) {
      std::cerr << "softgrasp run: " << runner.message() << "\n";
      return cli::kExitInfeasible;
    }
    char b[96];
    std::snprintf(b, sizeof b, "; held within %.1f %% of the planned normal forces\n", 100.0 * runner.hold_max_rel_error());
    cli::print(runner.message() + b);
    return cli::kExitOk;
  };
  return c;
}

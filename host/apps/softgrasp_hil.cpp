// softgrasp-hil [--target posix|qemu] [--scenario NAME[,NAME..]|all] [--plan PLAN.json] [--out DIR]
//               [--loads N] [--fault-loads N] [--seed N] [--no-plots] [--no-timing-asserts]
//               [--no-realtime] [--penetration-target] [--contact-height-m M] [--timeout S]
//               [--force-scale K] [--hold-mode force|lock] [--summary] [--bench]
// Hardware-in-the-loop: the plan executed by the real firmware (POSIX process or ARM image in
// QEMU) on the simulated plant, through the CAN hub, the bridge and LCM (host/softgrasp/hil/).
// Creates a private network namespace (LCM udpm never leaves it), re-executes itself inside,
// runs each scenario, deletes the namespace (also on failure or SIGINT/SIGTERM). Without --plan it
// plans the apple (examples/apple_plan.yaml) with the softgrasp CLI. Writes DIR/hil_report.json,
// DIR/hil_report.txt and per scenario DIR/NAME/ (LCM log, candump log, CSV, PNG plots).
// With --serve [--duration S] [--netns NAME]: no scenario; the simulated hand is kept up in
// the namespace NAME (default softgrasp-hand) for the user's own `ip netns exec NAME softgrasp
// run ...` (it prints that command), until Ctrl-C or S seconds (host/softgrasp/hil/serve.hpp).
// Last line: `hil: N passed, M failed`. Exit 0 when every scenario passed, 1 when one failed,
// 2 for bad arguments or a bad plan file, 3 when the chain could not be set up (not root...).
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/sim_bus.hpp"
#include "softgrasp/comm/hand_text.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/hil/chain.hpp"
#include "softgrasp/hil/process.hpp"
#include "softgrasp/hil/report.hpp"
#include "softgrasp/hil/serve.hpp"
#include "softgrasp_fw/hand_protocol.h"
#include "tool_main.hpp"

using namespace softgrasp;
using namespace softgrasp::hil;

namespace {

std::string self_exe() {
  char b[4096];
  const ssize_t n = readlink("/proc/self/exe", b, sizeof b - 1);
  return n > 0 ? std::string(b, static_cast<size_t>(n)) : "softgrasp-hil";
}

std::string dir_of(const std::string& p) {
  const size_t s = p.rfind('/');
  return s == std::string::npos ? "." : p.substr(0, s);
}

std::string absolute(const std::string& p) {
  if (!p.empty() && p[0] == '/') return p;
  char b[4096];
  return std::string(getcwd(b, sizeof b) ? b : ".") + "/" + p;
}

void mkdir_p(const std::string& d) {
  std::error_code ec;  // a failure shows when the first file in it cannot be written
  std::filesystem::create_directories(d, ec);
}

void out(const std::string& s) {
  std::fputs(s.c_str(), stdout);
  std::fflush(stdout);
}

// The direct hub round trip (bench baseline): node A -> hub -> node B on a fresh sim bus, in
// this process, median and p99 [us] of n frames.
bool hub_baseline(const std::string& bin_dir, double& median_us, double& p99_us) {
  char tmpl[] = "/tmp/sg-hilb-XXXXXX";
  const char* d = mkdtemp(tmpl);
  if (!d) return false;
  const std::string dir = d;
  Process hub;
  bool ok = false;
  try {
    hub.start({bin_dir + "/softgrasp-canhub", "bench", "--dir", dir}, dir + "/hub.out", dir + "/hub.err", "softgrasp-canhub");
    struct stat sb{};
    for (int i = 0; i < 300 && stat((dir + "/bench.hub").c_str(), &sb) != 0; ++i) usleep(10000);
    auto a = open_can_bus("sim:" + dir + "/bench");
    auto b = open_can_bus("sim:" + dir + "/bench");
    CanFrame f{};
    f.id = 0x123;
    f.dlc = 8;
    b->receive(f, 50);  // announces B
    usleep(50000);
    std::vector<double> t;
    for (int i = 0; i < 400; ++i) {
      f.data[0] = static_cast<uint8_t>(i);
      const int64_t t0 = now_us();
      a->send(f, 100);
      CanFrame g{};
      if (b->receive(g, 200) == CanStatus::kOk) t.push_back(static_cast<double>(now_us() - t0));
      usleep(500);
    }
    std::sort(t.begin(), t.end());
    if (t.size() > 100) {
      median_us = t[t.size() / 2];
      p99_us = t[static_cast<size_t>(std::ceil(0.99 * static_cast<double>(t.size()))) - 1];
      ok = true;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softgrasp-hil: bench baseline: %s\n", e.what());
  }
  hub.stop(SIGTERM, 2.0);
  run_bounded({"/bin/rm", "-rf", dir}, 10);
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"softgrasp-hil: hardware-in-the-loop runs of a grasp plan (firmware + simulated plant)"};
  softgrasp::tool::prepare_app(app, "softgrasp-hil");
  std::string target = "posix", scenario = "all", plan_path, out_dir = "build/hil", netns_dir, lcm_url = "udpm://239.255.76.67:7667?ttl=0";
  int loads = 0, fault_loads = 2, retries = 1;
  uint64_t seed = 1;
  bool no_plots = false, no_timing = false, summary = false, bench = false, no_realtime = false, penetration = false;
  double timeout_s = 120, object_z_m = kDefaultContactHeight_m;
  app.add_option("--target", target, "firmware under test: posix (default) or qemu");
  app.add_option("--scenario", scenario, "scenario(s), comma-separated, or all (default): " + scenario_names());
  app.add_option("--plan", plan_path, "plan file (softgrasp plan --out); default: plan examples/apple_plan.yaml");
  app.add_option("--out", out_dir, "output directory (default build/hil)");
  app.add_option("--loads", loads, "loads of the set applied in nominal, the most demanding first (default 0: all)")->check(CLI::NonNegativeNumber);
  app.add_option("--fault-loads", fault_loads, "loads applied in the fault scenarios (default 2)")->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "seed of the hub's faults and the plant's noise (default 1)");
  app.add_option("--timeout", timeout_s, "overall timeout per scenario [s] (default 120)")->check(CLI::Range(5.0, 3600.0));
  app.add_option("--contact-height-m", object_z_m, "height of the contacts' centroid above the palm [m] (default 0.14: nearly straight fingers reach the apple's equator)")->check(CLI::Range(0.02, 0.2));
  double force_scale = 0, force_limit_ratio = 0;
  app.add_option("--force-limit-ratio", force_limit_ratio,
                 "hand force limit = the plan's damage limit x this (default: 0.8 on posix; 0.7 on qemu, where the 33 Hz force "
                 "readings let a slipping object's spikes reach 1.3 x the limit)")
      ->check(CLI::Range(0.1, 1.0));
  app.add_option("--force-scale", force_scale,
                 "commanded normal force = the plan's x this (default 1: the plan's forces are the hand's setpoints, preloads for its "
                 "hand model; a plan of eq. 3.4 forces, each load's own, needed x2.5 on posix with the force-loop hold)")
      ->check(CLI::Range(0.1, 10.0));
  std::vector<double> gains{200, 12, 2000, 10};
  app.add_option("--gains", gains, "finger gains KP_GRASP,KD_GRASP,KP_POS,KD_POS [N/m, N s/m] (default 200,12,2000,10)")
      ->delimiter(',')->expected(4)->check(CLI::Range(0.0, 65535.0));
  app.add_option("--retries", retries,
                 "re-runs of a scenario that failed through a stall of the machine (LOOP_OVERRUN, SERVO_TIMEOUT, SERVO_COMM, "
                 "an unexpected FT_SILENT, a process that did not start); every attempt is reported (default 1)")
      ->check(CLI::Range(0, 5));
  std::string hold = "force";
  app.add_option("--hold-mode", hold,
                 "how HOLD holds (COMMAND hold mode): force (the normal force loop goes on; default) or lock (the fingertips "
                 "locked once the force has settled: Kp_pos along the push direction)");
  app.add_flag("--no-plots", no_plots, "no PNG plots");
  app.add_flag("--penetration-target", penetration, "command the plan's penetration setpoints (default: its planned normal forces)");
  app.add_flag("--no-realtime", no_realtime, "run the chain's processes at normal priority (default: SCHED_FIFO 20 on the POSIX target)");
  app.add_flag("--no-timing-asserts", no_timing, "report latency, jitter and failsafe times without asserting them");
  app.add_flag("--summary", summary, "print a short summary per scenario instead of the full table");
  app.add_flag("--bench", bench, "print the latency p99, loop jitter and bus load against the direct hub round trip");
  bool serve = false;
  double serve_s = 0;
  std::string serve_ns = kServeNamespace;
  app.add_flag("--serve", serve,
               "no scenario: keep the simulated hand (firmware, plant with the object placed for the plan, bridge) up in a network "
               "namespace for your own softgrasp run (the command is printed); Ctrl-C stops it");
  app.add_option("--duration", serve_s, "with --serve: stop after this many seconds (default 0: on Ctrl-C only)")->check(CLI::NonNegativeNumber);
  app.add_option("--netns", serve_ns, "with --serve: the network namespace's name (default softgrasp-hand)");
  app.add_option("--in-netns", netns_dir, "(internal) run inside the namespace")->group("");
  app.add_option("--lcm-url", lcm_url, "(internal) LCM URL inside the namespace")->group("");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return softgrasp::tool::parse_exit("softgrasp-hil", app, e);
  }
  if (serve) {
    for (const char* o : {"--scenario", "--loads", "--fault-loads", "--retries", "--bench", "--summary", "--no-plots", "--no-timing-asserts", "--timeout",
                          "--force-scale", "--force-limit-ratio", "--hold-mode", "--penetration-target"})
      if (app.count(o) > 0) {
        std::fprintf(stderr, "softgrasp-hil: %s: a scenario option; --serve runs none (give the run's options to softgrasp run)\n", o);
        return 2;
      }
    if (app.count("--out") == 0) out_dir = "build/hand";
  } else {
    for (const char* o : {"--duration", "--netns"})
      if (app.count(o) > 0) {
        std::fprintf(stderr, "softgrasp-hil: %s: only with --serve\n", o);
        return 2;
      }
  }
  if (serve_ns.empty() || serve_ns.size() > 32 || serve_ns.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-_") != std::string::npos) {
    std::fprintf(stderr, "softgrasp-hil: --netns: expected 1-32 of a-z 0-9 - _, got '%s'\n", serve_ns.c_str());
    return 2;
  }
  const std::string bin_dir = dir_of(self_exe());
  const std::string build_dir = dir_of(bin_dir);
  if (target != "posix" && target != "qemu") {
    std::fprintf(stderr, "softgrasp-hil: --target: expected posix or qemu, got '%s'\n", target.c_str());
    return 2;
  }
  if (hold != "force" && hold != "lock") {
    std::fprintf(stderr, "softgrasp-hil: --hold-mode: expected force or lock, got '%s'\n", hold.c_str());
    return 2;
  }
  std::vector<const ScenarioSpec*> chosen;
  {
    std::stringstream ss(scenario);
    std::string n;
    while (std::getline(ss, n, ',')) {
      if (n == "all") {
        for (const ScenarioSpec& s : all_scenarios()) chosen.push_back(&s);
        continue;
      }
      const ScenarioSpec* s = find_scenario(n);
      if (!s) {
        std::fprintf(stderr, "softgrasp-hil: --scenario: unknown scenario '%s' (known: %s, all)\n", n.c_str(), scenario_names().c_str());
        return 2;
      }
      chosen.push_back(s);
    }
    if (bench && scenario == "all") chosen = {find_scenario("nominal")};
    if (chosen.empty()) {
      std::fprintf(stderr, "softgrasp-hil: --scenario: no scenario named\n");
      return 2;
    }
  }
  out_dir = absolute(out_dir);
  install_interrupt_handlers();

  if (netns_dir.empty()) {
    // ---- outside: the plan, the namespace, the inner run
    mkdir_p(out_dir);
    if (plan_path.empty()) {
      plan_path = out_dir + "/apple_plan.json";
      out("softgrasp-hil: planning the apple (examples/apple_plan.yaml)\n");
      std::string o;
      const std::string src = SOFTGRASP_SOURCE_DIR;
      const int rc = run_bounded({bin_dir + "/softgrasp", "plan", src + "/examples/apple_plan.yaml", "--out", plan_path}, 600, &o);
      if (rc != 0) {
        std::fprintf(stderr, "softgrasp-hil: softgrasp plan failed (exit %d): %s\n", rc, o.c_str());
        return 3;
      }
    }
    plan_path = absolute(plan_path);
    HilPlan hp;
    try {
      hp = load_hil_plan(plan_path, object_z_m);  // a bad plan: exit 2 before anything starts
    } catch (const InputError& e) {
      std::fprintf(stderr, "softgrasp-hil: %s\n", e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "softgrasp-hil: %s: %s\n", plan_path.c_str(), e.what());
      return 2;
    }
    std::unique_ptr<NetNamespace> ns;
    const std::string pidfile = "/run/" + serve_ns + ".pid";
    try {
      if (geteuid() == 0) remove_stale_namespaces("sg-hil-");
      if (serve && geteuid() == 0) {
        // One served hand per name: a live server keeps it; a killed one's namespace is removed.
        struct stat sb{};
        if (stat(("/run/netns/" + serve_ns).c_str(), &sb) == 0) {
          const long other = std::atol(slurp_file(pidfile).c_str());
          if (other > 0 && kill(static_cast<pid_t>(other), 0) == 0) {
            std::fprintf(stderr, "softgrasp-hil: a hand is already served in network namespace %s (pid %ld): stop it (Ctrl-C in its terminal) or give --netns NAME\n",
                         serve_ns.c_str(), other);
            return 3;
          }
          run_bounded({"/usr/sbin/ip", "netns", "del", serve_ns}, 10);
        }
      }
      ns = std::make_unique<NetNamespace>(serve ? serve_ns : "sg-hil-" + std::to_string(getpid()));
      if (serve) write_text_atomically(pidfile, std::to_string(getpid()) + "\n");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "softgrasp-hil: %s\n", e.what());
      return 3;
    }
    std::vector<std::string> args = {"/usr/sbin/ip", "netns", "exec", ns->name(), self_exe(), "--in-netns", out_dir};
    if (access(args[0].c_str(), X_OK) != 0) args[0] = "/sbin/ip";
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--plan" || a == "--out") {
        ++i;
        continue;
      }
      if (a.rfind("--plan=", 0) == 0 || a.rfind("--out=", 0) == 0) continue;
      args.push_back(a);
    }
    if (serve && app.count("--netns") == 0) {
      args.push_back("--netns");
      args.push_back(serve_ns);
    }
    args.push_back("--plan");
    args.push_back(plan_path);
    args.push_back("--out");
    args.push_back(out_dir);
    Process inner;
    int rc = 3;
    try {
      inner.start(args, "", "", "softgrasp-hil (in " + ns->name() + ")");
      bool forwarded = false;
      int64_t kill_at = -1;
      while (inner.alive()) {
        if (interrupt_requested() && !forwarded) {
          forwarded = true;
          inner.signal(SIGINT);
          kill_at = now_us() + 30000000;
        }
        if (kill_at > 0 && now_us() > kill_at) inner.stop(SIGKILL, 1.0);
        usleep(20000);
      }
      rc = inner.status();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "softgrasp-hil: %s\n", e.what());
    }
    inner.stop(SIGKILL, 1.0);
    ns.reset();  // ip netns del
    if (serve) std::remove(pidfile.c_str());
    if (interrupt_requested() && !serve) return 128 + interrupt_signal();  // Ctrl-C is how a served hand stops
    return rc;
  }

  // ---- inside the namespace
  HilPlan hp;
  try {
    hp = load_hil_plan(plan_path, object_z_m);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softgrasp-hil: %s\n", e.what());
    return 2;
  }
  if (serve) {
    ServeOptions so;
    so.rig.bin_dir = bin_dir;
    so.rig.build_dir = build_dir;
    so.rig.target = target;
    so.rig.dir = out_dir;
    so.rig.lcm_url = lcm_url;
    so.rig.seed = seed;
    so.netns = serve_ns;
    so.seconds = serve_s;
    so.contact_height_m = object_z_m;
    so.gains = gains;
    so.print = [](const std::string& s) { out(s + "\n"); };
    mkdir_p(out_dir);
    return serve_hand(hp, so);
  }
  ChainConfig cfg;
  cfg.bin_dir = bin_dir;
  cfg.build_dir = build_dir;
  cfg.target = target;
  cfg.out_dir = out_dir;
  cfg.lcm_url = lcm_url;
  cfg.loads_nominal = bench && loads == 0 ? 4 : loads;
  cfg.loads_fault = fault_loads;
  cfg.seed = seed;
  cfg.plots = !no_plots;
  cfg.scenario_timeout_s = timeout_s;
  cfg.realtime_priority = no_realtime ? 0 : 20;
  cfg.force_target = !penetration;
  cfg.gains = gains;
  cfg.hold_mode = hold == "lock" ? SG_HOLD_LOCK : SG_HOLD_FORCE;
  cfg.force_scale = force_scale > 0 ? force_scale : 1.0;
  cfg.force_limit_ratio = force_limit_ratio > 0 ? force_limit_ratio : target == "qemu" ? 0.7 : 0.8;
  cfg.judge.timing_asserts = !no_timing && target == "posix";
  cfg.print = [](const std::string& s) { out("  " + s + "\n"); };
  {
    char b[512];
    const Eigen::Quaterniond& q = hp.placement.R_HO;
    std::snprintf(b, sizeof b,
                  "softgrasp-hil: target %s, plan %s (%d contacts, %zu loads); object at --object-position %.6g,%.6g,%.6g"
                  " --object-quat %.6g,%.6g,%.6g,%.6g (softgrasp run / softgrasp-plant); contact -> finger",
                  target.c_str(), plan_path.c_str(), hp.plan.num_contacts, hp.loads.size(), hp.placement.p_HO_m.x(), hp.placement.p_HO_m.y(),
                  hp.placement.p_HO_m.z(), q.w(), q.x(), q.y(), q.z());
    std::string s = b;
    for (size_t i = 0; i < hp.placement.finger_of_contact.size(); ++i)
      s += " " + std::to_string(i) + "->" + std::to_string(hp.placement.finger_of_contact[i]);
    out(s + "\n");
  }
  std::vector<ScenarioResult> results;
  bool interrupted = false;
  for (const ScenarioSpec* s : chosen) {
    out("scenario " + s->name + ": " + s->fault + "; expected: " + s->expected + "\n");
    try {
      // A failure through a stall of the machine (hil/scenario.hpp: failed_through_timing) says
      // nothing about the chain's logic: run again (--retries); the verdict is the last
      // attempt's, and the earlier ones are printed.
      for (int attempt = 0;; ++attempt) {
        ScenarioResult r = run_scenario(*s, hp, cfg);
        const bool timing_failure = failed_through_timing(*s, r.verdict, r.obs, r.error);
        if (r.verdict.passed || !timing_failure || attempt >= retries) {
          if (attempt > 0) r.verdict.outcome += " [attempt " + std::to_string(attempt + 1) + "]";
          results.push_back(std::move(r));
          break;
        }
        out("scenario " + s->name + ": attempt " + std::to_string(attempt + 1) + " failed through a timing fault (" +
            (r.error.empty() ? comm::fault_names(r.obs.faults_seen & timing_fault_bits(*s)) : r.error) + "; " + r.verdict.outcome + "): run again\n");
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "softgrasp-hil: %s\n", e.what());
      interrupted = true;
      break;
    }
    const ScenarioResult& r = results.back();
    out("scenario " + s->name + ": " + (r.verdict.passed ? "PASS" : "FAIL") + " (" + r.verdict.outcome + ")\n");
  }
  const std::string table = hil_report_table(results);
  try {
    write_text_atomically(out_dir + "/hil_report.json", hil_report_json(results, hp, target).dump(2) + "\n");
    write_text_atomically(out_dir + "/hil_report.txt", table);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softgrasp-hil: %s\n", e.what());
  }
  int failed = 0;
  for (const ScenarioResult& r : results) failed += r.verdict.passed ? 0 : 1;
  out("\n");
  if (bench && !results.empty()) {
    double med = 0, p99 = 0;
    const bool base = hub_baseline(bin_dir, med, p99);
    const Timing& t = results.front().obs.timing;
    char b[512];
    std::snprintf(b, sizeof b,
                  "bench_hil (%s): setpoint-to-servo latency median %.0f us, p99 %.0f us (goal < 3000 us); loop period median %.0f us,"
                  " jitter p99-p1 %.0f us, max %.0f us; CAN bus load mean %.1f %%, max %.1f %% (goal < 50 %%)\n",
                  target.c_str(), t.latency_median_us, t.latency_p99_us, t.loop_period_median_us, t.loop_jitter_us, t.loop_max_us, t.bus_load_mean_pct,
                  t.bus_load_max_pct);
    out(b);
    if (base) {
      std::snprintf(b, sizeof b, "bench_hil baseline: direct hub frame node-to-node median %.0f us, p99 %.0f us; latency p99 / hub p99 = %.1f\n\n", med, p99,
                    p99 > 0 ? t.latency_p99_us / p99 : NAN);
      out(b);
    }
  }
  // The last line is always `hil: N passed, M failed`.
  if (summary) {
    for (const ScenarioResult& r : results)
      out(hil_summary(r) + (no_plots ? std::string() : "  plots: " + r.dir + "/{forces,object,timeline}.png") + "\n");
    out("hil: " + std::to_string(static_cast<int>(results.size()) - failed) + " passed, " + std::to_string(failed) + " failed\n");
  } else {
    out(table);
  }
  if (interrupted || interrupt_requested()) return 128 + (interrupt_signal() ? interrupt_signal() : SIGINT);
  return failed == 0 && !results.empty() ? 0 : 1;
}

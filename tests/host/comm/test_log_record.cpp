// End to end over real LCM multicast (udpm), only inside a private network namespace this
// suite creates and deletes (loopback only: nothing reaches the machine's interfaces), and
// over the simulated CAN bus: softgrasp-canhub, softgrasp-bridge, `softgrasp log` (lcm-logger),
// `softgrasp run PLAN.json` as separate processes, and a scripted hand (fake_can.hpp) in this
// process on sim:NAME. Afterwards `softgrasp log2csv` decodes the recorded log and the numbers
// are checked against the plan and the scripted contact (Fn = K x commanded penetration).
// Also the command-line refusals of log, log2csv, run and softgrasp-bridge (exit 2).
// Needs root for `ip netns`; without it the udpm part says it is skipped and why.
#include "fake_can.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/hand_setpoints_t.hpp"

extern char** environ;
using namespace softgrasp;

static std::string g_self;

static std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

static std::string scratch() {
  static std::string dir;
  if (dir.empty()) {
    char t[] = "/tmp/softgrasp-e2e-XXXXXX";
    dir = mkdtemp(t);
  }
  return dir;
}

// A child process with stdout/stderr into files; the test that starts one stops it.
struct Child {
  pid_t pid = -1;
  std::string out, err;
  int status = -1;
  bool start(const std::vector<std::string>& args, const std::string& tag) {
    out = scratch() + "/" + tag + ".out";
    err = scratch() + "/" + tag + ".err";
    std::vector<std::string> a = args;
    std::vector<char*> argv;
    for (std::string& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    return rc == 0;
  }
  bool poll_exit() {
    if (pid < 0) return true;
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) {
      status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      pid = -1;
      return true;
    }
    return false;
  }
  // Signal, then wait up to 5 s (SIGKILL after that).
  int stop(int sig = SIGTERM) {
    if (pid < 0) return status;
    kill(pid, sig);
    const int64_t end = comm::monotonic_us() + 5000000;
    while (!poll_exit()) {
      if (comm::monotonic_us() > end) kill(pid, SIGKILL);
      usleep(5000);
    }
    return status;
  }
  ~Child() { stop(SIGKILL); }
};

static int run_cmd(const std::vector<std::string>& args, const std::string& tag, std::string* err = nullptr) {
  Child c;
  if (!c.start(args, tag)) return -1;
  const int64_t end = comm::monotonic_us() + 60000000;
  while (!c.poll_exit() && comm::monotonic_us() < end) usleep(5000);
  const int st = c.stop(SIGKILL);
  if (err) *err = slurp(c.err);
  return st;
}

static const char* kPlan = R"({"format": "softgrasp-plan/1", "method": "continuous", "criterion": "linf",
  "feasible": true, "found": true, "quality": 2.718, "margin": 3.5, "margin_unbounded": false,
  "contacts": [
    {"point_m": [0.04, 0.0, 0.0], "push_dir": [-1, 0, 0], "mu": 0.36, "model": "point", "surface": [0, 0],
     "planned_normal_force_N": 2.618, "normal_force_limit_N": 18.0, "penetration_setpoint_m": 0.000871},
    {"point_m": [-0.02, 0.034641016, 0.0], "push_dir": [0.5, -0.866025404, 0], "mu": 0.36, "model": "point",
     "planned_normal_force_N": 2.718, "normal_force_limit_N": 18.0, "penetration_setpoint_m": 0.000884},
    {"point_m": [-0.02, -0.034641016, 0.0], "push_dir": [0.5, 0.866025404, 0], "mu": 0.36, "model": "point",
     "planned_normal_force_N": 2.818, "normal_force_limit_N": 18.0, "penetration_setpoint_m": 0.000897}]})";
static const double kPen[3] = {0.000871, 0.000884, 0.000897};
static const double kK[3] = {3000.0, 3050.0, 3100.0};  // the scripted contact [N/m]

// Inside the namespace: the whole chain. Returns 0 when every check passed (messages on stderr).
// The run's placement and command options (--options): a turned object, the fingertip offset, force
// targets scaled, gains sent. The expected setpoints are computed here from kPlan.
static const double kQuat[4] = {0.8, 0.0, 0.6, 0.0};  // w x y z: a turn of 2 atan(0.6 / 0.8) about y
static const double kOffset[3] = {0.01, -0.02, 0.1}, kRadius = 0.01, kScale = 2.0;
static const double kPoint[3][3] = {{0.04, 0, 0}, {-0.02, 0.034641016, 0}, {-0.02, -0.034641016, 0}};
static const double kDir[3][3] = {{-1, 0, 0}, {0.5, -0.866025404, 0}, {0.5, 0.866025404, 0}};
static const double kForce[3] = {2.618, 2.718, 2.818};

static int chain_in_netns(const std::string& dir, std::vector<std::string> hub_faults) {
  const bool options = !hub_faults.empty() && hub_faults.front() == "--options";
  if (options) hub_faults.erase(hub_faults.begin());
  const std::string bin = SOFTGRASP_BIN_DIR;
  const std::string url = "udpm://239.255.76.67:7667?ttl=0";
  const std::string bus = dir + "/can/e2e";
  mkdir((dir + "/can").c_str(), 0777);
  const std::string plan = dir + "/plan.json", log = dir + "/run.lcmlog";
  std::ofstream(plan) << kPlan;
  auto bad = [](const std::string& what) {
    std::fprintf(stderr, "e2e: %s\n", what.c_str());
    return 1;
  };
  Child hub, bridge, logger, run;
  std::vector<std::string> hub_args = {bin + "/softgrasp-canhub", "e2e", "--dir", dir + "/can", "--seed", "7"};
  hub_args.insert(hub_args.end(), hub_faults.begin(), hub_faults.end());
  if (!hub.start(hub_args, "hub")) return bad("cannot start softgrasp-canhub");
  struct stat sb{};
  for (int i = 0; i < 500 && stat((bus + ".hub").c_str(), &sb) != 0; ++i) usleep(10000);
  if (stat((bus + ".hub").c_str(), &sb) != 0) return bad("the hub never bound " + bus + ".hub: " + slurp(hub.err));
  if (!bridge.start({bin + "/softgrasp-bridge", "--can", "sim:" + bus, "--lcm-url", url}, "bridge")) return bad("cannot start the bridge");
  if (!logger.start({SOFTGRASP_BIN, "log", log, "--lcm-url", url}, "log")) return bad("cannot start softgrasp log");
  std::unique_ptr<CanBus> can;
  for (int i = 0; i < 100 && !can; ++i) {
    try {
      can = open_can_bus("sim:" + bus);
    } catch (const std::exception& e) {
      usleep(20000);
    }
  }
  if (!can) return bad("cannot join sim:" + bus);
  usleep(300000);  // the logger and the bridge subscribed
  std::vector<std::string> run_args = {SOFTGRASP_BIN, "run", plan, "--lcm-url", url, "--hold", "0.6", "--approach", "0.3", "--timeout", "20"};
  if (options) {
    char b[160];
    std::snprintf(b, sizeof b, "%.17g,%.17g,%.17g", kOffset[0], kOffset[1], kOffset[2]);
    run_args.insert(run_args.end(), {"--object-position", b});
    std::snprintf(b, sizeof b, "%.17g,%.17g,%.17g,%.17g", kQuat[0], kQuat[1], kQuat[2], kQuat[3]);
    run_args.insert(run_args.end(), {"--object-quat", b, "--target", "force", "--force-scale", "2", "--fingertip-radius-m", "0.01",
                                     "--gains", "210,13,2100,11"});
  }
  if (!run.start(run_args, "run")) return bad("cannot start softgrasp run");
  FakeHand hand;
  hand.w = std::make_shared<FakeWire>();
  for (int f = 0; f < 3; ++f) hand.stiffness_N_per_m[f] = kK[f];
  const int64_t t0 = comm::monotonic_us();
  while (!run.poll_exit()) {
    const int64_t now = comm::monotonic_us() - t0;
    if (now > 30000000) return bad("softgrasp run did not finish in 30 s");
    CanFrame f{};
    while (can->receive(f, 0) == CanStatus::kOk) hand.w->from_bridge.push_back(f);
    hand.step(now);
    while (!hand.w->to_bridge.empty()) {
      can->send(hand.w->to_bridge.front(), 10);
      hand.w->to_bridge.pop_front();
    }
    usleep(1000);
  }
  usleep(600000);  // lcm-logger writes what it has received (it flushes every 100 ms)
  const int log_rc = logger.stop(SIGINT);
  bridge.stop(SIGTERM);
  hub.stop(SIGTERM);
  const std::string run_out = slurp(run.out);
  std::fprintf(stderr, "---- softgrasp run ----\n%s%s---- bridge ----\n%s", run_out.c_str(), slurp(run.err).c_str(), slurp(bridge.err).c_str());
  if (run.status != 0) return bad("softgrasp run exited " + std::to_string(run.status));
  if (run_out.find("planned/measured") == std::string::npos || run_out.find("done") == std::string::npos)
    return bad("the run's table is missing");
  if (log_rc != 0) return bad("softgrasp log exited " + std::to_string(log_rc) + ": " + slurp(logger.err));
  std::string err;
  const int rc = run_cmd({SOFTGRASP_BIN, "log2csv", log, "--out", dir + "/csv"}, "log2csv", &err);
  if (rc != 0) return bad("log2csv exited " + std::to_string(rc) + ": " + err);
  // The setpoints the host sent carry the plan's penetrations.
  std::ifstream sp(dir + "/csv/SOFTGRASP_SETPOINTS.csv");
  std::string header, line;
  std::getline(sp, header);
  if (!std::getline(sp, line)) return bad("no setpoints in the log");
  std::vector<std::string> h, v;
  {
    std::stringstream a(header), b(line);
    std::string cell;
    while (std::getline(a, cell, ',')) h.push_back(cell);
    while (std::getline(b, cell, ',')) v.push_back(cell);
  }
  auto col = [&](const std::string& name) -> double {
    const auto it = std::find(h.begin(), h.end(), name);
    return it == h.end() ? std::nan("") : std::stod(v[static_cast<size_t>(it - h.begin())]);
  };
  for (int f = 0; f < 3; ++f) {
    const std::string fs = std::to_string(f);
    if (!options) {
      if (!(std::fabs(col("target_" + fs) - kPen[f]) <= 1e-12)) return bad("setpoint target differs from the plan");
      continue;
    }
    // R of kQuat (w, 0, y, 0): [[1-2y^2, 0, 2wy], [0, 1, 0], [-2wy, 0, 1-2y^2]].
    const double y = kQuat[2], w = kQuat[0];
    const double R[3][3] = {{1 - 2 * y * y, 0, 2 * w * y}, {0, 1, 0}, {-2 * w * y, 0, 1 - 2 * y * y}};
    for (int i = 0; i < 3; ++i) {
      const double n = R[i][0] * kDir[f][0] + R[i][1] * kDir[f][1] + R[i][2] * kDir[f][2];
      const double p = kOffset[i] + R[i][0] * kPoint[f][0] + R[i][1] * kPoint[f][1] + R[i][2] * kPoint[f][2] - kRadius * n;
      const std::string ij = fs + "_" + std::to_string(i);
      if (!(std::fabs(col("p_HC_m_" + ij) - p) <= 1e-9)) return bad("finger " + fs + ": p_HC differs from p + R point - r n");
      if (!(std::fabs(col("n_H_" + ij) - n) <= 1e-9)) return bad("finger " + fs + ": n differs from R push_dir");
    }
    if (col("target_is_force_" + fs) != 1.0) return bad("finger " + fs + ": not a force target");
    if (!(std::fabs(col("target_" + fs) - kScale * kForce[f]) <= 1e-9)) return bad("finger " + fs + ": force target is not 2 x the plan's");
  }
  if (options) {
    // The gains went with the commands.
    std::ifstream cm(dir + "/csv/SOFTGRASP_COMMAND.csv");
    std::getline(cm, header);
    if (!std::getline(cm, line)) return bad("no commands in the log");
    h.clear();
    v.clear();
    std::stringstream a(header), b(line);
    std::string cell;
    while (std::getline(a, cell, ',')) h.push_back(cell);
    while (std::getline(b, cell, ',')) v.push_back(cell);
    if (col("send_gains") != 1.0 || col("kp_grasp_N_per_m_1") != 210 || col("kd_grasp_Ns_per_m_1") != 13 || col("kp_pos_N_per_m_1") != 2100 ||
        col("kd_pos_Ns_per_m_1") != 11)
      return bad("the commands do not carry --gains 210,13,2100,11");
  }
  // The largest measured normal force of each finger: K x penetration (1 um steps), to 0.01 N.
  std::ifstream wr(dir + "/csv/SOFTGRASP_WRENCH.csv");
  std::getline(wr, header);
  h.clear();
  {
    std::stringstream a(header);
    std::string cell;
    while (std::getline(a, cell, ',')) h.push_back(cell);
  }
  double fmax[3] = {0, 0, 0};
  int rows = 0;
  while (std::getline(wr, line)) {
    std::stringstream b(line);
    std::string cell;
    v.clear();
    while (std::getline(b, cell, ',')) v.push_back(cell);
    for (int f = 0; f < 3; ++f) {
      const auto it = std::find(h.begin(), h.end(), "normal_force_N_" + std::to_string(f));
      fmax[f] = std::max(fmax[f], std::stod(v[static_cast<size_t>(it - h.begin())]));
    }
    ++rows;
  }
  if (rows < 20) return bad("only " + std::to_string(rows) + " wrench samples in the log");
  for (int f = 0; f < 3; ++f) {
    // Penetration targets: K x delta (1 um steps); force targets: the force (0.01 N steps).
    const double expect = options ? kScale * kForce[f] : kK[f] * std::round(kPen[f] / 1e-6) * 1e-6;
    if (std::fabs(fmax[f] - expect) > 0.0051)
      return bad("finger " + std::to_string(f) + ": logged Fn " + std::to_string(fmax[f]) + " N, expected " + std::to_string(expect));
  }
  const std::string status_csv = slurp(dir + "/csv/SOFTGRASP_HAND_STATUS.csv");
  if (status_csv.find("HOLD (from GRASP: host request)") == std::string::npos && hub_faults.empty()) return bad("no HOLD transition in the log");
  if (status_csv.find("IDLE (from RELEASE: release done)") == std::string::npos && hub_faults.empty()) return bad("no release in the log");
  if (!hub_faults.empty()) {
    // A lossy, corrupting bus: the bridge rode through it and said so.
    const std::string berr = slurp(bridge.err);
    const size_t at = berr.find("malformed CAN ");
    if (at == std::string::npos || std::atoi(berr.c_str() + at + 14) < 1) return bad("the bridge counted no malformed frame on a corrupting bus");
  }
  return 0;
}

// The UDP counters of this process's network namespace (/proc/net/snmp, the line after the
// "Udp:" header): datagrams delivered to sockets, and dropped for a full receive buffer.
struct UdpCounters {
  long long in_datagrams = 0, rcvbuf_errors = 0;
};
static UdpCounters udp_counters() {
  std::ifstream in("/proc/net/snmp");
  std::string header, values, line;
  while (std::getline(in, line))
    if (line.rfind("Udp: ", 0) == 0) {
      if (header.empty()) header = line;
      else { values = line; break; }
    }
  std::istringstream h(header), v(values);
  std::string name, value;
  UdpCounters c;
  while (h >> name && v >> value) {
    if (name == "InDatagrams") c.in_datagrams = std::atoll(value.c_str());
    if (name == "RcvbufErrors") c.rcvbuf_errors = std::atoll(value.c_str());
  }
  return c;
}

// Inside the namespace: `softgrasp log` with the smallest receive buffer LCM can ask for, fed a
// burst as fast as this process can publish while its lcm-logger is stopped (SIGSTOP: a logger
// that falls behind, made certain). Setpoints 1 (alone), 2..kBurst+1 (the burst), and kBurst+2
// (alone, after it resumed): the first and last reach the log, so what was recorded plus what the
// log reports missing by the counters must be exactly kBurst + 2. SIGSTOP is not instant: on a
// second core LCM's receive thread may still read part of the burst, beyond the 30 messages
// LCM queues per subscription, and drop the rest inside lcm-logger where no counter sees it.
// So the kernel's part is checked against a second count, the namespace's own UDP counters
// (/proc/net/snmp: RcvbufErrors; this namespace holds only our sockets), and what is missing
// beyond it must be said as lost inside lcm-logger, no more than the namespace delivered.
// Returns 0 when every check passed.
static int burst_in_netns(const std::string& dir) {
  constexpr int kBurst = 5000;
  const std::string url = "udpm://239.255.76.67:7667?ttl=0";
  const std::string log = dir + "/burst.lcmlog";
  auto bad = [](const std::string& what) {
    std::fprintf(stderr, "burst: %s\n", what.c_str());
    return 1;
  };
  const UdpCounters before = udp_counters();
  Child logger;
  if (!logger.start({SOFTGRASP_BIN, "log", log, "--lcm-url", url + "&recv_buf_size=2048", "--channels", "SOFTGRASP_SETPOINTS"}, "burst-log"))
    return bad("cannot start softgrasp log");
  lcm::LCM pub(url);
  if (!pub.good()) return bad("cannot open " + url);
  usleep(400000);  // subscribed
  softgrasp::hand_setpoints_t m{};
  auto send = [&](int seq) {
    m.seq = seq;
    m.utime = comm::monotonic_us();
    pub.publish(channels::kSetpoints, &m);
  };
  send(1);
  usleep(200000);
  // softgrasp log's one child is lcm-logger.
  const std::string kids = slurp("/proc/" + std::to_string(logger.pid) + "/task/" + std::to_string(logger.pid) + "/children");
  const pid_t lcm_logger = static_cast<pid_t>(std::atol(kids.c_str()));
  if (lcm_logger <= 0) return bad("no lcm-logger under softgrasp log");
  kill(lcm_logger, SIGSTOP);
  const int64_t t0 = comm::monotonic_us();
  for (int i = 0; i < kBurst; ++i) send(2 + i);
  const double rate_hz = kBurst / (static_cast<double>(comm::monotonic_us() - t0) / 1e6);
  usleep(100000);
  kill(lcm_logger, SIGCONT);
  usleep(400000);
  send(kBurst + 2);
  usleep(500000);  // lcm-logger flushes every 100 ms
  const int rc = logger.stop(SIGINT);
  const std::string out = slurp(logger.out), err = slurp(logger.err);
  std::fprintf(stderr, "burst of %d at %.0f Hz:\n%s%s", kBurst, rate_hz, out.c_str(), err.c_str());
  const size_t at = out.find("SOFTGRASP_SETPOINTS");
  if (at == std::string::npos) return bad("no count of SOFTGRASP_SETPOINTS");
  const long recorded = std::atol(out.c_str() + at + std::strlen("SOFTGRASP_SETPOINTS"));
  const size_t mk = err.find("SOFTGRASP_SETPOINTS: ");
  const long missing = mk == std::string::npos ? 0 : std::atol(err.c_str() + mk + std::strlen("SOFTGRASP_SETPOINTS: "));
  if (recorded + missing != kBurst + 2)
    return bad("recorded " + std::to_string(recorded) + " + missing " + std::to_string(missing) + " != " + std::to_string(kBurst + 2) + " sent");
  if (missing == 0) return bad("nothing was lost behind a stopped logger: nothing was tested");
  if (rc != 1) return bad("softgrasp log exited " + std::to_string(rc) + " after losing messages (1 expected)");
  if (err.find("LOST") == std::string::npos || err.find("--allow-loss") == std::string::npos) return bad("the loss was not said");
  const size_t kd = err.find("datagrams dropped by the kernel");
  if (kd == std::string::npos) return bad("the kernel's drops were not reported");
  const size_t line = err.rfind('\n', kd);
  const long kernel = std::atol(err.c_str() + (line == std::string::npos ? 0 : line + 1));
  const UdpCounters after = udp_counters();
  const long rcvbuf_errors = static_cast<long>(after.rcvbuf_errors - before.rcvbuf_errors);
  if (kernel != rcvbuf_errors)
    return bad("kernel drops said " + std::to_string(kernel) + " != " + std::to_string(rcvbuf_errors) + " by the namespace's RcvbufErrors");
  const long inside = missing - kernel;
  if (inside < 0) return bad("more kernel drops (" + std::to_string(kernel) + ") than missing messages (" + std::to_string(missing) + ")");
  const size_t il = err.find("messages lost inside lcm-logger");
  if (inside > 0) {
    if (il == std::string::npos) return bad(std::to_string(inside) + " messages lost beyond the kernel's drops, not said");
    const size_t ls = err.rfind("at least ", il);
    if (ls == std::string::npos || std::atol(err.c_str() + ls + 9) != inside) return bad("the loss inside lcm-logger is not said as " + std::to_string(inside));
    const long delivered = static_cast<long>(after.in_datagrams - before.in_datagrams);
    if (recorded + inside > delivered)
      return bad(std::to_string(recorded) + " recorded + " + std::to_string(inside) + " lost inside > " + std::to_string(delivered) + " delivered");
  } else if (il != std::string::npos) {
    return bad("a loss inside lcm-logger said where the kernel's drops account for all");
  }
  struct stat sb{};
  if (stat(log.c_str(), &sb) != 0) return bad("the log was not written");
  return 0;
}

static void the_chain_runs_over_udpm_in_a_private_namespace(void** state) {
  (void)state;
  if (geteuid() != 0 || std::system("ip -V >/dev/null 2>&1") != 0) {
    std::printf("SKIPPED: udpm end-to-end needs root and iproute2 for a private network namespace (never the real interfaces)\n");
    skip();  // counted as skipped by run_suites.sh, not as passed
  }
  const std::string ns = "sg-lcm-" + std::to_string(getpid());
  const std::string setup = "ip netns add " + ns + " && ip netns exec " + ns + " ip link set lo up && ip netns exec " + ns +
                            " ip route add 224.0.0.0/4 dev lo";
  const int s = std::system(setup.c_str());
  int rc = -1;
  if (s == 0) {
    // A clean bus, then one that drops 3 % and corrupts 3 % of the frames.
    mkdir((scratch() + "/clean").c_str(), 0777);
    mkdir((scratch() + "/lossy").c_str(), 0777);
    const std::string cmd = "ip netns exec " + ns + " " + g_self + " --in-netns " + scratch() + "/clean";
    const int st = std::system(cmd.c_str());
    rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
    if (rc == 0) {
      mkdir((scratch() + "/options").c_str(), 0777);
      const std::string opt = "ip netns exec " + ns + " " + g_self + " --in-netns " + scratch() + "/options --options";
      const int st3 = std::system(opt.c_str());
      rc = WIFEXITED(st3) ? WEXITSTATUS(st3) : 128;
    }
    if (rc == 0) {
      const std::string lossy = "ip netns exec " + ns + " " + g_self + " --in-netns " + scratch() + "/lossy --drop 0.03 --corrupt 0.03";
      const int st2 = std::system(lossy.c_str());
      rc = WIFEXITED(st2) ? WEXITSTATUS(st2) : 128;
    }
  }
  std::system(("ip netns del " + ns + " 2>/dev/null").c_str());
  assert_int_equal(s, 0);
  assert_int_equal(rc, 0);
}

// Issue 17 item 9: a burst beyond what the logger's socket holds is counted and said (exit 1).
static void a_burst_beyond_the_receive_buffer_is_counted_and_said(void** state) {
  (void)state;
  if (geteuid() != 0 || std::system("ip -V >/dev/null 2>&1") != 0) {
    std::printf("SKIPPED: udpm needs root and iproute2 for a private network namespace (never the real interfaces)\n");
    skip();
  }
  const std::string ns = "sg-lcmb-" + std::to_string(getpid());
  const int s = std::system(("ip netns add " + ns + " && ip netns exec " + ns + " ip link set lo up && ip netns exec " + ns +
                             " ip route add 224.0.0.0/4 dev lo").c_str());
  int rc = -1;
  if (s == 0) {
    mkdir((scratch() + "/burst").c_str(), 0777);
    const int st = std::system(("ip netns exec " + ns + " " + g_self + " --in-netns-burst " + scratch() + "/burst").c_str());
    rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
  }
  std::system(("ip netns del " + ns + " 2>/dev/null").c_str());
  assert_int_equal(s, 0);
  assert_int_equal(rc, 0);
}

static void bad_command_lines_exit_2_naming_what_is_wrong(void** state) {
  (void)state;
  std::string err;
  const std::string bin = SOFTGRASP_BIN;
  assert_int_equal(run_cmd({bin, "log", scratch() + "/x.lcmlog", "--channels", "SOFTGRASP_(", "--duration", "1"}, "e1", &err), 2);
  assert_true(err.find("--channels") != std::string::npos);
  struct stat sb{};
  assert_true(stat((scratch() + "/x.lcmlog").c_str(), &sb) != 0);
  std::ofstream(scratch() + "/text.lcmlog") << "no log\n";
  assert_int_equal(run_cmd({bin, "log2csv", scratch() + "/text.lcmlog", "--out", scratch() + "/o"}, "e2", &err), 2);
  assert_true(err.find("text.lcmlog") != std::string::npos);
  std::ofstream(scratch() + "/eval.json") << R"({"format": "softgrasp-eval/1"})";
  assert_int_equal(run_cmd({bin, "run", scratch() + "/eval.json", "--lcm-url", "memq://"}, "e3", &err), 2);
  assert_true(err.find("format") != std::string::npos);
  std::ofstream(scratch() + "/four.json") << R"({"format": "softgrasp-plan/1", "feasible": true, "contacts": [)"
                                             R"({"point_m": [0,0,0], "push_dir": [1,0,0], "mu": 0.3, "planned_normal_force_N": 1, "penetration_setpoint_m": 1e-4},)"
                                             R"({"point_m": [0,0,0], "push_dir": [1,0,0], "mu": 0.3, "planned_normal_force_N": 1, "penetration_setpoint_m": 1e-4},)"
                                             R"({"point_m": [0,0,0], "push_dir": [1,0,0], "mu": 0.3, "planned_normal_force_N": 1, "penetration_setpoint_m": 1e-4},)"
                                             R"({"point_m": [0,0,0], "push_dir": [1,0,0], "mu": 0.3, "planned_normal_force_N": 1, "penetration_setpoint_m": 1e-4}]})";
  assert_int_equal(run_cmd({bin, "run", scratch() + "/four.json", "--lcm-url", "memq://"}, "e4", &err), 2);
  assert_true(err.find("3 fingers") != std::string::npos);
  assert_int_equal(run_cmd({std::string(SOFTGRASP_BIN_DIR) + "/softgrasp-bridge", "--can", "bogus:x", "--lcm-url", "memq://"}, "e5", &err), 2);
  assert_true(err.find("bogus") != std::string::npos);
  assert_int_equal(run_cmd({std::string(SOFTGRASP_BIN_DIR) + "/softgrasp-bridge", "--can", "sim:nohub", "--lcm-url", "memq://"}, "e6", &err), 2);
  assert_int_equal(run_cmd({bin, "log", scratch() + "/y.lcmlog", "--lcm-url", "nonsense"}, "e7", &err), 2);
  assert_true(err.find("nonsense") != std::string::npos);
  // No hand: softgrasp run on a memq:// of its own hears nothing and says so (exit 1).
  std::ofstream(scratch() + "/plan.json") << kPlan;
  // The placement and command options name what is wrong (exit 2) before anything is sent.
  const std::string pl = scratch() + "/plan.json";
  assert_int_equal(run_cmd({bin, "run", pl, "--lcm-url", "memq://", "--object-quat", "1,1,0,0"}, "e9", &err), 2);
  assert_true(err.find("--object-quat") != std::string::npos);
  assert_int_equal(run_cmd({bin, "run", pl, "--lcm-url", "memq://", "--force-scale", "2"}, "e10", &err), 2);
  assert_true(err.find("--target force") != std::string::npos);
  assert_int_equal(run_cmd({bin, "run", pl, "--lcm-url", "memq://", "--fingertip-radius-m", "-1"}, "e11", &err), 2);
  assert_true(err.find("--fingertip-radius-m") != std::string::npos);
  assert_int_equal(run_cmd({bin, "run", pl, "--lcm-url", "memq://", "--fingertip-radius-m", "plan"}, "e12", &err), 2);  // kPlan has no input
  assert_true(err.find("--fingertip-radius-m") != std::string::npos || err.find("input") != std::string::npos);
  // --place-for-hand computes the pose softgrasp-hil uses: a pose given too, or a height without it, is refused.
  assert_int_equal(run_cmd({bin, "run", pl, "--lcm-url", "memq://", "--place-for-hand", "--object-position", "0,0,0.1"}, "e13", &err), 2);
  assert_true(err.find("--place-for-hand") != std::string::npos);
  assert_int_equal(run_cmd({bin, "run", pl, "--lcm-url", "memq://", "--contact-height-m", "0.1"}, "e14", &err), 2);
  assert_true(err.find("--contact-height-m") != std::string::npos && err.find("--place-for-hand") != std::string::npos);
  assert_int_equal(run_cmd({bin, "run", scratch() + "/plan.json", "--lcm-url", "memq://", "--hand-timeout", "0.3"}, "e8", &err), 1);
  assert_true(err.find("no hand") != std::string::npos);
}

int main(int argc, char** argv) {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  g_self = n > 0 ? std::string(self, static_cast<size_t>(n)) : argv[0];
  if (argc >= 3 && std::string(argv[1]) == "--in-netns") {
    const int rc = chain_in_netns(argv[2], std::vector<std::string>(argv + 3, argv + argc));
    std::system(("rm -rf '" + scratch() + "'").c_str());  // this process's own scratch
    return rc;
  }
  if (argc >= 3 && std::string(argv[1]) == "--in-netns-burst") {
    const int rc = burst_in_netns(argv[2]);
    std::system(("rm -rf '" + scratch() + "'").c_str());
    return rc;
  }
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(bad_command_lines_exit_2_naming_what_is_wrong),
      cmocka_unit_test(a_burst_beyond_the_receive_buffer_is_counted_and_said),
      cmocka_unit_test(the_chain_runs_over_udpm_in_a_private_namespace),
  };
  const int failed = cmocka_run_group_tests(tests, nullptr, nullptr);
  if (failed == 0) std::system(("rm -rf '" + scratch() + "'").c_str());  // kept for a look when something failed
  return failed;
}

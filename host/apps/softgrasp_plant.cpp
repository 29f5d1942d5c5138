// softgrasp-plant --servo P0 P1 P2 --can URL [--can-dir DIR] --plan PLAN.json
//                 [--object-position X,Y,Z] [--object-quat W,X,Y,Z] [--lcm-url URL]
//                 [--report FILE] [--seed N] [--duration S] [--quiet]
// The hand's hardware in real time (host/softgrasp/plant/plant.hpp): the simulator stepped
// against CLOCK_MONOTONIC as the three-finger hand, its nine AX-12A servos answering on the three
// serial lines P0..P2 (the firmware's servo ptys, opened raw and non-blocking), its three F/T
// sensors answering on the CAN bus URL (sim:NAME), the plan's object held by the fixture.
// LCM: subscribes SOFTGRASP_PLANT_COMMAND (plant_command_t) and SOFTGRASP_SETPOINTS (for the
// latency), publishes SOFTGRASP_PLANT_STATE (plant_state_t) at 100 Hz.
// One thread, one ppoll() loop over the three lines, the CAN and the LCM descriptors, with a
// 1 ms physics tick; a servo's reply goes out as soon as its return delay has passed (the
// firmware's reply timeout is 1 ms), the simulator first stepped to the bytes' arrival.
// Prints "softgrasp-plant ready" once everything is open. SIGINT/SIGTERM or a "quit" command:
// the report (--report, JSON, written atomically), a summary on stderr, exit 0.
// Exit 2: bad arguments or files (the message names the flag or file); 1: a device (line, bus,
// LCM) could not be opened.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <memory>
#include <iterator>
#include <string>
#include <vector>

#include "softgrasp/comm/hand_frame.hpp"
#include "softgrasp/io/build_info.hpp"
#include "tool_main.hpp"
#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/comm/channels.hpp"
#include "softgrasp/comm/lcm_util.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/hand_setpoints_t.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/plant/plant.hpp"

using namespace softgrasp;
using namespace softgrasp::plant;

namespace {

bool g_quiet = false;
void log_line(const std::string& s) {
  if (g_quiet) return;
  std::fprintf(stderr, "softgrasp-plant: %s\n", s.c_str());
  std::fflush(stderr);
}

int open_line(const std::string& path, std::string& err) {
  const int fd = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    err = path + ": " + std::strerror(errno);
    return -1;
  }
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) {
    err = path + ": not a serial line (" + std::strerror(errno) + ")";
    close(fd);
    return -1;
  }
  cfmakeraw(&tio);
  cfsetispeed(&tio, B1000000);  // the AX-12A's factory 1 Mbps (a pty ignores it)
  cfsetospeed(&tio, B1000000);
  tcsetattr(fd, TCSANOW, &tio);
  return fd;
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  {
    std::ofstream o(tmp, std::ios::binary | std::ios::trunc);
    if (!o) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
    o << text;
    o.flush();
    if (!o) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string e = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + e);
  }
}

/// Bytes of status packets waiting for their send time, per line.
struct OutBytes {
  double send_at_s = 0;
  std::vector<uint8_t> bytes;
  size_t off = 0;
};

/// The LCM side: raw subscriptions, checked decoding (a malformed message is counted, never fatal).
struct LcmIn {
  const PlantModel* m = nullptr;
  PlantData* d = nullptr;
  double t_s = 0;
  bool quit = false;
  uint64_t malformed = 0;
  void on_raw(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    if (channel == channels::kSetpoints) {
      softgrasp::hand_setpoints_t sp;
      if (comm::decode_checked(rb->data, rb->data_size, sp) != comm::DecodeStatus::kOk) {
        ++malformed;
        return;
      }
      plant_setpoints(*d, sp.utime, comm::utime_now());
      return;
    }
    softgrasp::plant_command_t c;
    const comm::DecodeStatus st = comm::decode_checked(rb->data, rb->data_size, c);
    if (st != comm::DecodeStatus::kOk) {
      ++malformed;
      log_line(std::string("malformed plant_command_t (") + comm::to_string(st) + "), ignored");
      return;
    }
    std::string why;
    const CommandResult r = plant_command(*m, *d, c, t_s, &why);
    if (r == CommandResult::kRefused) log_line("command '" + c.kind + "' refused: " + why);
    else log_line("command " + c.kind + (c.note.empty() ? "" : " (" + c.note + ")"));
    if (r == CommandResult::kQuit) quit = true;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"softgrasp-plant: the simulated three-finger hand (servos, F/T sensors, object) in real time"};
  softgrasp::tool::prepare_app(app, "softgrasp-plant");
  std::vector<std::string> servo_paths;
  std::string can_url, can_dir, plan_path, lcm_url = channels::kDefaultUrl, report_path;
  std::vector<double> pos(std::begin(hand_frame::kDefaultObjectPosition_m), std::end(hand_frame::kDefaultObjectPosition_m)),
      quat{1.0, 0.0, 0.0, 0.0};
  uint64_t seed = 1;
  double duration_s = 0;
  app.add_option("--servo", servo_paths, "the three servo lines (finger 0, 1, 2): the firmware's pty slaves")
      ->expected(3)
      ->required();
  app.add_option("--can", can_url, "the CAN bus of the F/T sensors: sim:NAME (or any can_bus.hpp URL)")->required();
  app.add_option("--can-dir", can_dir, "socket directory of a sim: bus (sets SOFTGRASP_CAN_DIR)");
  app.add_option("--plan", plan_path, "the plan (softgrasp plan --out): its object block")->required();
  app.add_option("--object-position", pos, "object centre in the hand frame, X,Y,Z [m] (softgrasp-hil prints the pose it uses)")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--object-quat", quat, "object orientation in the hand frame, unit quaternion W,X,Y,Z")->delimiter(',')->expected(4);
  app.add_option("--lcm-url", lcm_url, "LCM provider (default udpm://239.255.76.67:7667?ttl=0; memq:// for none)");
  app.add_option("--report", report_path, "write the report (JSON) here at the end");
  app.add_option("--seed", seed, "seed of the F/T noise (default 1)");
  app.add_option("--duration", duration_s, "stop after this many seconds (default: until a signal or quit)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", g_quiet, "no progress lines on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return softgrasp::tool::parse_exit("softgrasp-plant", app, e);
  }
  if (!can_dir.empty()) setenv("SOFTGRASP_CAN_DIR", can_dir.c_str(), 1);

  // Files and numbers first (exit 2), then the devices (exit 1).
  PlantOptions opt;
  opt.object_p_H_m = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  opt.object_q_HO = Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]);
  opt.seed = seed;
  std::unique_ptr<PlantModel> model;
  try {
    parse_can_url(can_url);
  } catch (const InputError& e) {
    std::fprintf(stderr, "softgrasp-plant: --can: %s\n", e.what());
    return 2;
  }
  nlohmann::json doc;
  try {
    doc = load_document(plan_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softgrasp-plant: --plan %s: %s\n", plan_path.c_str(), e.what());
    return 2;
  }
  try {
    model = std::make_unique<PlantModel>(make_plant_model(doc, opt));
  } catch (const InputError& e) {
    if (e.field().rfind("--", 0) == 0) std::fprintf(stderr, "softgrasp-plant: %s\n", e.what());
    else std::fprintf(stderr, "softgrasp-plant: --plan %s: %s\n", plan_path.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "softgrasp-plant: --plan %s: %s\n", plan_path.c_str(), e.what());
    return 2;
  }
  PlantData data = make_plant_data(*model);

  std::array<int, kFingers> line{{-1, -1, -1}};
  for (int f = 0; f < kFingers; ++f) {
    std::string err;
    line[f] = open_line(servo_paths[static_cast<size_t>(f)], err);
    if (line[f] < 0) {
      std::fprintf(stderr, "softgrasp-plant: --servo (finger %d): %s\n", f, err.c_str());
      return 1;
    }
  }
  std::unique_ptr<CanBus> bus;
  std::unique_ptr<lcm::LCM> lcm;
  try {
    bus = open_can_bus(can_url);
  } catch (const InputError& e) {
    std::fprintf(stderr, "softgrasp-plant: --can: %s\n", e.what());
    return 1;
  }
  try {
    lcm = comm::open_lcm(lcm_url);
  } catch (const InputError& e) {
    std::fprintf(stderr, "softgrasp-plant: %s\n", e.what());
    return 1;
  }
  LcmIn in;
  in.m = model.get();
  in.d = &data;
  lcm->subscribe(channels::kPlantCommand, &LcmIn::on_raw, &in);
  lcm->subscribe(channels::kSetpoints, &LcmIn::on_raw, &in);

  tool::install_stop_handlers();  // no SA_RESTART: ppoll returns at once

  std::printf("softgrasp-plant ready\n");
  std::fflush(stdout);
  log_line("object '" + model->object_name + "' at (" + std::to_string(pos[0]) + ", " + std::to_string(pos[1]) + ", " +
           std::to_string(pos[2]) + ") m in the fixture; servos on " + servo_paths[0] + " " + servo_paths[1] + " " +
           servo_paths[2] + "; sensors on " + can_url + "; LCM " + lcm_url);

  const int64_t t0 = comm::monotonic_us();
  auto plant_t = [t0](int64_t mono) { return 1e-6 * static_cast<double>(mono - t0); };
  constexpr int64_t kTickUs = 1000, kStateUs = 10000;
  int64_t next_tick = t0 + kTickUs, next_state = t0 + kStateUs;
  std::array<std::deque<OutBytes>, kFingers> out;
  std::vector<CanFrame> can_out;
  DurationHistogram step_cost, reply_delay, lag;
  double step_cpu_s = 0;
  uint64_t can_send_fail = 0, line_write_fail = 0;
  bool can_down_logged = false;
  int64_t last_reopen = t0;
  std::array<bool, kFingers> line_hup{{false, false, false}};

  auto step = [&](int64_t mono) {
    const double t = plant_t(mono);
    if (!(t > data.sim.t_s)) return;
    lag.add(mono - t0 - static_cast<int64_t>(data.sim.t_s * 1e6));
    const int64_t a = comm::monotonic_us();
    const IntegrateStatus st = plant_step_to(*model, data, t);
    const int64_t b = comm::monotonic_us();
    step_cost.add(b - a);
    step_cpu_s += 1e-6 * static_cast<double>(b - a);
    if (st != IntegrateStatus::kOk) log_line(std::string("integrator: ") + to_string(st) + " at t = " + std::to_string(data.sim.t_s));
  };
  auto flush_lines = [&](int64_t mono) {
    const double t = plant_t(mono);
    for (int f = 0; f < kFingers; ++f) {
      auto& q = out[static_cast<size_t>(f)];
      while (!q.empty() && q.front().send_at_s <= t + 1e-9) {
        OutBytes& o = q.front();
        const ssize_t n = write(line[f], o.bytes.data() + o.off, o.bytes.size() - o.off);
        if (n < 0) {
          if (errno == EAGAIN) o.send_at_s = t + 5e-4;  // the line is full: retry later, do not spin
          if (errno == EAGAIN || errno == EINTR) break;
          ++line_write_fail;
          q.pop_front();
          continue;
        }
        o.off += static_cast<size_t>(n);
        if (o.off < o.bytes.size()) break;
        reply_delay.add(mono - t0 - static_cast<int64_t>(o.send_at_s * 1e6));
        q.pop_front();
      }
    }
  };

  int64_t end_us = duration_s > 0 ? t0 + static_cast<int64_t>(duration_s * 1e6) : 0;
  while (!tool::stop_requested() && !in.quit) {
    int64_t now = comm::monotonic_us();
    if (end_us && now >= end_us) break;
    // Sleep until the next tick, state message or due reply.
    int64_t wake = std::min(next_tick, next_state);
    for (int f = 0; f < kFingers; ++f)
      if (!out[static_cast<size_t>(f)].empty())
        wake = std::min(wake, t0 + static_cast<int64_t>(out[static_cast<size_t>(f)].front().send_at_s * 1e6));
    if (end_us) wake = std::min(wake, end_us);
    pollfd fds[5];
    int nf = 0;
    for (int f = 0; f < kFingers; ++f) fds[nf++] = {line_hup[f] ? -1 : line[f], POLLIN, 0};
    const int can_fd = bus ? bus->poll_fd() : -1;
    fds[nf++] = {can_fd, POLLIN, 0};
    fds[nf++] = {lcm->getFileno(), POLLIN, 0};
    const int64_t wait_us = std::max<int64_t>(0, wake - now);
    timespec ts{static_cast<time_t>(wait_us / 1000000), static_cast<long>((wait_us % 1000000) * 1000)};
    const int pr = ppoll(fds, static_cast<nfds_t>(nf), &ts, nullptr);
    if (pr < 0 && errno != EINTR) {
      log_line(std::string("ppoll: ") + std::strerror(errno));
      break;
    }
    now = comm::monotonic_us();
    const int64_t wall = comm::utime_now();

    // 1. Servo lines: the simulator to the bytes' arrival, then the servos answer.
    std::array<std::vector<uint8_t>, kFingers> got;
    // Each line and each frame is stamped when it is read, not when ppoll returned: a physics
    // step between the two (hundreds of us) would date a COMMAND before the setpoint that it
    // commits, and the latency would count the next COMMAND, 10 ms later (timing_stats.hpp).
    std::array<int64_t, kFingers> got_wall{}, got_mono{};
    bool any = false;
    for (int f = 0; f < kFingers; ++f) {
      if (pr <= 0 || line_hup[f]) continue;
      if (fds[f].revents & POLLIN) {
        uint8_t buf[512];
        for (;;) {
          const ssize_t n = read(line[f], buf, sizeof buf);
          if (n > 0) {
            got[static_cast<size_t>(f)].insert(got[static_cast<size_t>(f)].end(), buf, buf + n);
            continue;
          }
          if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
            got_wall[static_cast<size_t>(f)] = comm::utime_now();
            got_mono[static_cast<size_t>(f)] = comm::monotonic_us();
            break;
          }
          // EIO / end of file: the firmware closed its side of the pty.
          line_hup[f] = true;
          log_line("servo line " + servo_paths[static_cast<size_t>(f)] + " closed by its peer; no longer read");
          break;
        }
      } else if (fds[f].revents & (POLLHUP | POLLERR | POLLNVAL)) {
        line_hup[f] = true;
        log_line("servo line " + servo_paths[static_cast<size_t>(f)] + " hung up; no longer read");
      }
      any = any || !got[static_cast<size_t>(f)].empty();
    }
    if (any) {
      step(now);
      for (int f = 0; f < kFingers; ++f) {
        auto& g = got[static_cast<size_t>(f)];
        if (g.empty()) continue;
        const size_t fi = static_cast<size_t>(f);
        const int64_t w = got_wall[fi] ? got_wall[fi] : wall, mo = got_mono[fi] ? got_mono[fi] : now;
        for (TimedReply& r : plant_servo_bytes(*model, data, f, g.data(), g.size(), plant_t(now), w, mo))
          out[static_cast<size_t>(f)].push_back(OutBytes{r.send_at_s, std::move(r.bytes), 0});
      }
      flush_lines(now);
    }

    // 2. CAN: the sensors answer.
    if (bus && pr > 0 && can_fd >= 0 && (fds[3].revents & POLLIN)) {
      bool stepped = false;
      for (int k = 0; k < 256; ++k) {
        CanFrame f{};
        const CanStatus s = bus->receive(f, 0);
        if (s == CanStatus::kTimeout) break;
        if (s == CanStatus::kMalformed) continue;
        if (s == CanStatus::kDown) {
          if (!can_down_logged) log_line("CAN bus " + can_url + " went down; reopening every second");
          can_down_logged = true;
          bus.reset();
          break;
        }
        if (!stepped) {
          step(now);
          stepped = true;
        }
        can_out.clear();
        plant_can_frame(*model, data, f, comm::utime_now(), comm::monotonic_us(), can_out);
        for (const CanFrame& r : can_out)
          if (bus->send(r, 0) != CanStatus::kOk) ++can_send_fail;
      }
    } else if (!bus && now - last_reopen >= 1000000) {
      last_reopen = now;
      try {
        bus = open_can_bus(can_url);
        log_line("CAN bus " + can_url + " open again");
        can_down_logged = false;
      } catch (const InputError&) {
      }
    }

    // 3. LCM.
    if (pr > 0 && (fds[4].revents & POLLIN)) {
      in.t_s = plant_t(now);
      step(now);
      for (int k = 0; k < 64 && lcm->handleTimeout(0) > 0; ++k) {
      }
    }

    // 4. The physics tick, the due replies, the state message.
    if (now >= next_tick) {
      step(now);
      next_tick += kTickUs;
      if (next_tick <= now) next_tick = now + kTickUs;  // fell behind: skip, do not burst
    }
    flush_lines(comm::monotonic_us());
    if (now >= next_state) {
      softgrasp::plant_state_t s;
      fill_plant_state(*model, data, s, comm::utime_now());
      lcm->publish(channels::kPlantState, &s);
      next_state += kStateUs;
      if (next_state <= now) next_state = now + kStateUs;
    }
  }

  const int64_t now = comm::monotonic_us();
  nlohmann::json rep = plant_report_json(*model, data, now);
  rep["realtime"] = {{"step_cost_us", histogram_json(step_cost)},
                     {"lag_us", histogram_json(lag)},
                     {"servo_reply_delay_us", histogram_json(reply_delay)},
                     {"step_cpu_s", step_cpu_s},
                     {"wall_s", 1e-6 * static_cast<double>(now - t0)},
                     {"realtime_factor", step_cpu_s > 0 ? data.sim.t_s / step_cpu_s : 0.0},
                     {"can_send_failures", can_send_fail},
                     {"servo_write_failures", line_write_fail},
                     {"lcm_malformed", in.malformed}};
  rep["softgrasp"] = softgrasp::build_info_json();
  int rc = 0;
  if (!report_path.empty()) {
    try {
      write_atomically(report_path, rep.dump(2) + "\n");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "softgrasp-plant: --report: %s\n", e.what());
      rc = 1;
    }
  }
  const auto& c = rep["counters"];
  log_line("stopped at t = " + std::to_string(data.sim.t_s) + " s: servo packets " + c["servo_packets"].dump() + " (bad " +
           c["servo_bad_packets"].dump() + "), CAN rx " + c["can_frames_rx"].dump() + " tx " + c["can_frames_tx"].dump() +
           ", F/T requests " + c["ft_requests"].dump() + ", step cost median " + std::to_string(step_cost.median()) +
           " us, p99 " + std::to_string(step_cost.percentile(99)) + " us");
  for (int f = 0; f < kFingers; ++f) close(line[f]);
  return rc;
}

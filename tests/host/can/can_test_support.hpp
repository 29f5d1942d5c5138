// Shared fixtures of the CAN suites: a private socket directory per test, the hub running
// in-process on its own thread, frames with a sequence number, and a child process that the
// test always stops (kill + waitpid). Include after sg_test.hpp.
#pragma once

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "softgrasp/can/can_bus.hpp"
#include "softgrasp/can/can_hub.hpp"

namespace cantest {

// mkdtemp'd directory, removed with its content at the end.
struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/sgcan_XXXXXX";
    path = mkdtemp(t);
  }
  ~TempDir() {
    if (DIR* d = opendir(path.c_str())) {
      while (dirent* e = readdir(d)) {
        const std::string n = e->d_name;
        if (n != "." && n != "..") unlink((path + "/" + n).c_str());
      }
      closedir(d);
    }
    rmdir(path.c_str());
  }
};

// A CanHub on a thread; stop() joins it, the destructor stops it.
struct HubThread {
  std::unique_ptr<softgrasp::CanHub> hub;
  std::atomic<bool> stop_flag{false};
  std::thread th;
  explicit HubThread(const softgrasp::HubOptions& o) : hub(std::make_unique<softgrasp::CanHub>(o)) {
    th = std::thread([this] { hub->run(stop_flag); });
  }
  void stop() {
    stop_flag = true;
    if (th.joinable()) th.join();
  }
  ~HubThread() { stop(); }
  // Waits (bounded) until the hub has taken `received` valid frames and nothing is pending
  // but possibly one held frame (allow_held).
  bool wait_received(uint64_t received, bool allow_held = false, int timeout_ms = 3000) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      const softgrasp::HubStats s = hub->stats();
      if (s.received >= received && s.pending <= (allow_held ? 1u : 0u) && s.backlog == 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }
  bool wait_clients(uint64_t n, int timeout_ms = 3000) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      if (hub->stats().clients == n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return false;
  }
};

inline softgrasp::CanFrame seq_frame(uint16_t id, uint16_t seq) {
  softgrasp::CanFrame f{};
  f.id = id;
  f.dlc = 3;
  f.data[0] = static_cast<uint8_t>(seq);
  f.data[1] = static_cast<uint8_t>(seq >> 8);
  f.data[2] = 0x5A;
  return f;
}
inline uint16_t seq_of(const softgrasp::CanFrame& f) { return static_cast<uint16_t>(f.data[0] | (f.data[1] << 8)); }

// A child process with its stdout (and optionally stderr) on pipes.
struct Child {
  pid_t pid = -1;
  int out = -1, err = -1;
  Child() = default;
  Child(const Child&) = delete;
  void start(const std::vector<std::string>& argv, bool capture_stderr = false) {
    int po[2] = {-1, -1}, pe[2] = {-1, -1};
    if (pipe(po) != 0) return;
    if (capture_stderr && pipe(pe) != 0) return;
    pid = fork();
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      dup2(po[1], 1);
      close(po[0]);
      if (capture_stderr) { dup2(pe[1], 2); close(pe[0]); }
      std::vector<char*> a;
      for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
      a.push_back(nullptr);
      execv(a[0], a.data());
      _exit(127);
    }
    close(po[1]);
    out = po[0];
    if (capture_stderr) { close(pe[1]); err = pe[0]; }
  }
  // One line of stdout within timeout_ms (false on timeout or EOF).
  bool read_line(std::string& line, int timeout_ms) { return read_line_from(out, line, timeout_ms); }
  static bool read_line_from(int fd, std::string& line, int timeout_ms) {
    line.clear();
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{fd, POLLIN, 0};
      if (poll(&p, 1, 20) <= 0) continue;
      char c;
      if (read(fd, &c, 1) != 1) return false;
      if (c == '\n') return true;
      line += c;
    }
    return false;
  }
  // Everything left on stderr after the child exited.
  std::string drain_err() {
    std::string s;
    if (err < 0) return s;
    char buf[4096];
    ssize_t n;
    while ((n = read(err, buf, sizeof buf)) > 0) s.append(buf, static_cast<size_t>(n));
    return s;
  }
  // Waits (bounded) for the exit; returns the exit status, or -1 (killed by a signal, or still
  // running at the deadline: then it is killed).
  int wait(int timeout_ms) {
    if (pid <= 0) return -1;
    int st = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    pid_t r = 0;
    while ((r = waitpid(pid, &st, WNOHANG)) == 0 && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (r == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      pid = -1;
      return -1;
    }
    pid = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  }
  // Sends sig, then wait().
  int stop(int sig = SIGTERM, int timeout_ms = 3000) {
    if (pid <= 0) return -1;
    kill(pid, sig);
    return wait(timeout_ms);
  }
  // Runs argv to completion (bounded); returns the exit status, stderr in *err.
  static int run(const std::vector<std::string>& argv, std::string* err, int timeout_ms = 10000) {
    Child c;
    c.start(argv, true);
    const int st = c.wait(timeout_ms);
    if (err) *err = c.drain_err();
    return st;
  }
  ~Child() {
    if (pid > 0) { kill(pid, SIGKILL); waitpid(pid, nullptr, 0); }
    if (out >= 0) close(out);
    if (err >= 0) close(err);
  }
};

}  // namespace cantest

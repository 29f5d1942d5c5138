// Test-side helpers of the pty harness (README.md here): run a program inside sg-pty-ns, start a
// device simulator that prints its pty path, stop what was started. Header-only; every wait is
// bounded and every child is reaped (SIGTERM, then SIGKILL after a grace period).
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace sg_pty {

// <build>/tests/support/sg-pty-ns (needs SOFTGRASP_BUILD_DIR, which every suite is given).
inline std::string ns_tool() { return std::string(SOFTGRASP_BUILD_DIR) + "/tests/support/sg-pty-ns"; }

inline bool inside_ns() {
  const char* v = std::getenv("SG_PTY_NS");
  return v && std::string(v) == "1";
}

// Re-executes this test program inside sg-pty-ns (with extra sg-pty-ns options before "--"),
// unless already inside. Returns only when already inside (or on failure to exec: then -1).
inline int reexec_inside(int argc, char** argv, const std::vector<std::string>& ns_options = {}) {
  if (inside_ns()) return 0;
  std::vector<std::string> args = {ns_tool()};
  args.insert(args.end(), ns_options.begin(), ns_options.end());
  args.push_back("--");
  for (int i = 0; i < argc; ++i) args.push_back(argv[i]);
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  execv(cargs[0], cargs.data());
  return -1;
}

// Waits up to timeout_s for pid; kills it (SIGKILL) when it does not end. Returns the exit code,
// 128 + signal, or -1 on timeout.
inline int wait_bounded(pid_t pid, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int st = 0;
  for (;;) {
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    if (r < 0) return -1;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// SIGTERM, up to grace_s to exit, then SIGKILL; always reaped.
inline int stop(pid_t pid, double grace_s = 3.0) {
  if (pid <= 0) return -1;
  kill(pid, SIGTERM);
  return wait_bounded(pid, grace_s);
}

struct Run {
  int code = -1;  // exit code, 128 + signal, -1 when it had to be killed at the timeout
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs argv to completion (bounded), stdout/stderr captured through files in scratch_dir.
inline Run run(const std::vector<std::string>& argv, const std::string& scratch_dir, double timeout_s = 30.0,
               const std::vector<std::string>& extra_env = {}) {
  const std::string out = scratch_dir + "/run.stdout", err = scratch_dir + "/run.stderr";
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), e = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o, 1);
    dup2(e, 2);
    for (const auto& kv : extra_env) putenv(const_cast<char*>(kv.c_str()));
    std::vector<char*> c;
    for (const auto& a : argv) c.push_back(const_cast<char*>(a.c_str()));
    c.push_back(nullptr);
    execv(c[0], c.data());
    _exit(127);
  }
  Run r;
  r.code = wait_bounded(pid, timeout_s);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// A device simulator that prints its pty path as its first stdout line.
struct Device {
  pid_t pid = -1;
  std::string pty;
};

// Starts argv with stdout on a pipe and reads the first line (bounded); stderr to stderr_path.
inline Device start_device(const std::vector<std::string>& argv, const std::string& stderr_path, double timeout_s = 5.0) {
  int fds[2];
  Device d;
  if (pipe(fds) != 0) return d;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(fds[1], 1);
    close(fds[0]);
    close(fds[1]);
    const int e = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(e, 2);
    std::vector<char*> c;
    for (const auto& a : argv) c.push_back(const_cast<char*>(a.c_str()));
    c.push_back(nullptr);
    execv(c[0], c.data());
    _exit(127);
  }
  close(fds[1]);
  d.pid = pid;
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (line.find('\n') == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, 50) <= 0) continue;
    char buf[256];
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;
    line.append(buf, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  const auto nl = line.find('\n');
  if (nl == std::string::npos) {
    stop(pid);
    d.pid = -1;
    return d;
  }
  d.pty = line.substr(0, nl);
  return d;
}

}  // namespace sg_pty

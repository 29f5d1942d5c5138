// Child processes of a hardware-in-the-loop run, and the private network namespace it runs in.
// Every process the orchestrator starts is a Process: spawned into its own process group (a
// Ctrl-C at the terminal reaches only the orchestrator, which then stops its children in order:
// the LCM logger must get SIGINT to close its log), stdout and stderr into files of the run's
// directory, every wait bounded, stopped (signal, then SIGKILL after a grace time) and reaped on
// every path: stop(), the destructor, a ProcessGroup going out of scope while an exception
// unwinds. The approach of tests/host/comm/test_log_record.cpp, factored for reuse.
#pragma once

#include <csignal>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace softgrasp::hil {

/// Monotonic microseconds.
int64_t now_us();
/// Whole file, "" when it cannot be read.
std::string slurp_file(const std::string& path);

/// SIGINT / SIGTERM set a flag (interrupt_requested) instead of killing the orchestrator, so
/// every path can stop its children and delete the namespace. SIGPIPE is ignored.
void install_interrupt_handlers();
bool interrupt_requested();
int interrupt_signal();   // the signal that set the flag (0 when none)

class Process {
 public:
  Process() = default;
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  /// Spawns args[0] (a path) with stdout/stderr into out_path/err_path ("": inherited). Throws
  /// std::runtime_error naming the program when it cannot be started.
  void start(const std::vector<std::string>& args, const std::string& out_path, const std::string& err_path,
             const std::string& name);
  /// Waits until stdout holds a line starting with `line` (true), or the process exits, the
  /// timeout passes or an interrupt arrives (false).
  bool wait_for_line(const std::string& line, double timeout_s);
  /// True while running (reaps it when it has exited).
  bool alive();
  /// Exit status (128 + signal when killed by one), -1 while running or never started.
  int status() const { return status_; }
  /// Sends sig, waits up to grace_s, then SIGKILL; reaps; returns status(). Idempotent.
  int stop(int sig = SIGTERM, double grace_s = 2.0);
  /// Sends a signal without waiting (false when not running).
  bool signal(int sig);
  /// Waits up to timeout_s for a normal exit; false when it still runs.
  bool wait_exit(double timeout_s);
  pid_t pid() const { return pid_; }
  const std::string& name() const { return name_; }
  std::string out() const { return slurp_file(out_); }
  std::string err() const { return slurp_file(err_); }
  const std::string& out_path() const { return out_; }
  const std::string& err_path() const { return err_; }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  std::string name_, out_, err_;
};

/// The processes of one scenario, stopped in reverse start order when the group is destroyed.
class ProcessGroup {
 public:
  ~ProcessGroup() { stop_all(); }
  Process& add(const std::string& name);
  void stop_all(double grace_s = 2.0);

 private:
  std::vector<std::unique_ptr<Process>> procs_;
};

/// Runs a command to completion with a bound (SIGKILL after timeout_s); stdout + stderr into
/// *output. Returns the exit status, -1 when it could not start, 124 on the timeout.
int run_bounded(const std::vector<std::string>& args, double timeout_s, std::string* output = nullptr);

/// Deletes namespaces PREFIX<pid> (from /run/netns) whose process is gone: left behind by a run
/// that was killed with SIGKILL (every other way out deletes its own). Returns how many.
int remove_stale_namespaces(const std::string& prefix);

/// `ip netns add NAME`, loopback up, the multicast route on lo (LCM udpm stays inside); deleted
/// by the destructor. Throws std::runtime_error saying why (not root, no iproute2).
class NetNamespace {
 public:
  explicit NetNamespace(const std::string& name);
  ~NetNamespace();
  NetNamespace(const NetNamespace&) = delete;
  NetNamespace& operator=(const NetNamespace&) = delete;
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  bool created_ = false;
};

}  // namespace softgrasp::hil

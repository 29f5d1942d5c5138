#pragma once
// Shared by the suites that drive the real `softgrasp` binary (SOFTGRASP_BIN): a scratch
// directory per process, files written into it, and one run of the CLI with its exit code,
// stdout and stderr captured.
#include "sg_test.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

struct Run {
  int code = -1;  // exit status, or 128 + signal when the process was killed
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Fixture: a private scratch directory per test process, made on first use.
inline std::string scratch() {
  static std::string dir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/softgrasp-test-XXXXXX";
    const char* made = mkdtemp(tmpl);
    if (!made) fail_msg("cannot create a scratch directory under /tmp");
    dir = made;
  }
  return dir;
}

inline std::string path_of(const std::string& name) { return scratch() + "/" + name; }

inline std::string write_file(const std::string& name, const std::string& text) {
  std::ofstream(path_of(name)) << text;
  return path_of(name);
}

// Runs a shell command line, its output captured.
inline Run run_shell(const std::string& command_line) {
  const std::string out = path_of("stdout"), err = path_of("stderr");
  const std::string cmd = command_line + " >" + out + " 2>" + err;
  const int st = std::system(cmd.c_str());
  Run r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// Runs `softgrasp ARGS` (ARGS as a shell would split them).
inline Run run(const std::string& args) { return run_shell(std::string(SOFTGRASP_BIN) + " " + args); }

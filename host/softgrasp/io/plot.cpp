#include "softgrasp/io/plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "softgrasp/common/error.hpp"

extern char** environ;

namespace softgrasp {
namespace {

// Debian's interpreter: python3-matplotlib serves /usr/bin/python3 only (a pyenv python3 on
// PATH, as on the CI machines, does not see Debian's python3-* packages).
constexpr const char* kPython = "/usr/bin/python3";

// The plot script: $SOFTGRASP_TOOLS_DIR, else an installed tree's (PREFIX/bin/../share/softgrasp/
// tools, `make install`), else this source tree's (the build's SOFTGRASP_TOOLS_DIR).
std::string tools_dir() {
  const char* env = std::getenv("SOFTGRASP_TOOLS_DIR");
  if (env && *env) return env;
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    std::string dir(exe, static_cast<size_t>(n));
    dir = dir.substr(0, dir.find_last_of('/'));
    const std::string installed = dir + "/../share/softgrasp/tools";
    if (access((installed + "/plot_csv.py").c_str(), R_OK) == 0) return installed;
  }
#ifdef SOFTGRASP_TOOLS_DIR
  return SOFTGRASP_TOOLS_DIR;
#else
  return "tools";
#endif
}

std::string join(const std::vector<std::string>& v, const std::string& field) {
  std::string s;
  for (const std::string& x : v) {
    if (x.find_first_of("|,") != std::string::npos)
      throw InputError(field, "column pattern '" + x + "' may not contain '|' or ','");
    s += (s.empty() ? "" : ",") + x;
  }
  return s;
}

}  // namespace

void plot_csv(const std::string& csv_path, const std::string& png_path, const PlotSpec& spec) {
  if (spec.panels.empty()) throw InputError("plot", "no panels to draw into '" + png_path + "'");
  const std::string script = tools_dir() + "/plot_csv.py";
  if (access(script.c_str(), R_OK) != 0)
    throw InputError("plot", "cannot find " + script + " (set SOFTGRASP_TOOLS_DIR to the tools/ folder)");
  if (access(kPython, X_OK) != 0)
    throw InputError("plot", std::string(kPython) + " is missing; run `make deps` (python3-matplotlib)");
  std::vector<std::string> args = {kPython, script, csv_path, "-o", png_path, "--x", spec.x_column};
  if (!spec.title.empty()) args.insert(args.end(), {"--title", spec.title});
  if (!spec.x_label.empty()) args.insert(args.end(), {"--xlabel", spec.x_label});
  for (const PlotPanel& p : spec.panels) {
    if ((p.title + p.ylabel).find('|') != std::string::npos)
      throw InputError("plot", "panel title '" + p.title + "' may not contain '|'");
    std::string panel = p.title + "|" + p.ylabel + "|" + join(p.columns, "plot");
    if (!p.point_columns.empty()) panel += "|" + join(p.point_columns, "plot");
    args.insert(args.end(), {"--panel", panel});
  }
  for (const PlotMask& m : spec.masks) {
    if (m.bit < 0 || m.bit > 31) throw InputError("plot", "mask bit " + std::to_string(m.bit) + " of '" + m.mask_column + "' is outside 0..31");
    args.insert(args.end(), {"--mask", join(m.columns, "plot") + "=" + m.mask_column + ":" + std::to_string(m.bit)});
  }

  // stderr of the script goes to a pipe so its one-line message becomes the exception's.
  int err_pipe[2];
  if (pipe(err_pipe) != 0) throw InputError("plot", "cannot create a pipe to run plot_csv.py");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, err_pipe[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&fa, err_pipe[0]);
  posix_spawn_file_actions_addclose(&fa, err_pipe[1]);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, kPython, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(err_pipe[1]);
  std::string err;
  char buf[512];
  for (ssize_t n; (n = read(err_pipe[0], buf, sizeof buf)) > 0;) err.append(buf, static_cast<size_t>(n));
  close(err_pipe[0]);
  if (rc != 0) throw InputError("plot", std::string("cannot run ") + kPython);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
    const size_t nl = err.rfind('\n');
    const std::string last = nl == std::string::npos ? err : err.substr(nl + 1);
    throw InputError("plot", "drawing '" + png_path + "' failed: " + (last.empty() ? "plot_csv.py crashed" : last));
  }
}

}  // namespace softgrasp

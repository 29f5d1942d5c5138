// tool_main.hpp - the one frame of softgrasp's stand-alone tools (softgrasp-canhub, -candump,
// -canplayer, -bridge, ...), so each main() holds only what the tool does:
//   prepare_app(app, name): right after the App is made, before its options: `--version` (the
//   version and commit, common/version.hpp) and every option's default shown in --help;
//   run_tool(name, app, argc, argv, body): CLI11 parse errors -> message, exit 2 (--help,
//   --version: 0; CLI11's own codes 105..115 mean nothing to a script);
//   body's InputError -> "name: what" exit 2 (bad input names the flag or file);
//   any other exception -> "name: internal error: what" exit 3; otherwise body's exit code.
//   install_stop_handlers(): SIGINT/SIGTERM set stop_requested() (sigaction without SA_RESTART,
//   so a poll() or read() in the loop returns early with EINTR); SIGPIPE ignored (a peer that
//   went away is an error return of send(), not the death of the tool).
#pragma once

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "softgrasp/common/error.hpp"
#include "softgrasp/common/version.hpp"

namespace softgrasp::tool {

inline volatile std::sig_atomic_t g_stop_requested = 0;

inline void on_stop_signal(int) { g_stop_requested = 1; }

inline void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

inline bool stop_requested() { return g_stop_requested != 0; }

inline void prepare_app(CLI::App& app, const char* name) {
  app.option_defaults()->always_capture_default();
  app.set_version_flag("--version", version_line(name), "print the program's version and git commit, and exit");
}

/// The exit code of a CLI11 parse exception, its message printed: 0 for --help and --version, 2
/// otherwise. An unknown argument is named even when CLI11 stopped first at a missing required
/// option ("--can is required" hid the typo that caused it).
inline int parse_exit(const char* name, CLI::App& app, const CLI::ParseError& e) {
  if (e.get_exit_code() != 0) {
    const std::vector<std::string> extra = app.remaining();
    if (!extra.empty()) {
      std::fprintf(stderr, "%s: unknown argument '%s' (see --help)\n", name, extra.front().c_str());
      return 2;
    }
  }
  return app.exit(e) == 0 ? 0 : 2;
}

template <typename Body>
int run_tool(const char* name, CLI::App& app, int argc, char** argv, Body&& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return parse_exit(name, app, e);
  }
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", name, e.what());
    return 3;
  }
}

}  // namespace softgrasp::tool

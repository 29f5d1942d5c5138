// softgrasp: command-line front end of the grasp library. Run `softgrasp --help` for the
// commands; each lives in cmd_<name>.cpp beside this file (see command.hpp).
// Exit codes: 0 success, 1 a negative answer (infeasible grasp, object not held), 2 bad input
// (the message on stderr names the file and field), 3 internal error.
// This is the API boundary: library exceptions are caught here and turned into messages.

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "../tool_main.hpp"
#include "command.hpp"
#include "softgrasp/common/error.hpp"

namespace softgrasp::cli {

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError("", "cannot write '" + path + "': " + std::strerror(errno));
  errno = 0;
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  int why = ok ? 0 : errno;
  if (std::fclose(f) != 0 && why == 0) why = errno;
  if (!ok || why != 0 || std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (why == 0) why = errno;
    std::remove(tmp.c_str());
    throw InputError("", "cannot write '" + path + "': " + std::strerror(why ? why : EIO));
  }
}

void check_writable(const std::string& path, const std::string& option) {
  struct stat st {};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw InputError(option, "'" + path + "' is a directory: give a file name");
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(option, "cannot write '" + path + "': " + std::strerror(errno) + " (checked before any work)");
  std::fclose(f);
  std::remove(tmp.c_str());
}

std::string one_line(const std::string& text) {
  std::string s;
  for (char ch : text) {
    if (ch == '\n') s += "\\n";
    else if (ch == '\r') s += "\\r";
    else if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t') s += '?';
    else s += ch;
  }
  return s;
}

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

}  // namespace softgrasp::cli

int main(int argc, char** argv) {
  using namespace softgrasp::cli;
  CLI::App app{"softgrasp: optimal grasps of compliant objects"};
  softgrasp::tool::prepare_app(app, "softgrasp");
  app.require_subcommand(1);
  std::vector<Command> commands;
#define SOFTGRASP_COMMAND(name) commands.push_back(add_##name##_command(app));
#include "softgrasp_commands.inc"
#undef SOFTGRASP_COMMAND

  // CLI11 reports an unknown first word only as "A subcommand is required": name it instead.
  // ... and an unknown option before any command only as that too.
  if (argc > 1 && argv[1][0] == '-') {
    const std::string opt = argv[1];
    if (opt != "-h" && opt != "--help" && opt != "--version") {
      std::cerr << "softgrasp: unknown option '" << opt << "' (the options are -h/--help and --version; a command comes first: see --help)\n";
      return kExitBadInput;
    }
  }
  if (argc > 1 && argv[1][0] != '-') {
    const std::string cmd = argv[1];
    std::string names;
    bool known = false;
    for (const Command& c : commands) {
      known = known || c.app->get_name() == cmd;
      names += (names.empty() ? "" : ", ") + c.app->get_name();
    }
    if (!known) {
      std::cerr << "softgrasp: unknown command '" << cmd << "' (expected: " << names << "; see --help)\n";
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {  // --help and --version: 0; anything else: 2
    return softgrasp::tool::parse_exit("softgrasp", app, e);
  }

  for (const Command& c : commands) {
    if (!c.app->parsed()) continue;
    // The input file is named once: not again when the message names it already.
    auto where = [&c](const std::string& what) {
      return c.file && !c.file->empty() && what.find(*c.file) == std::string::npos ? *c.file + ": " : std::string();
    };
    try {
      return c.run();
    } catch (const softgrasp::InputError& e) {
      std::cerr << "softgrasp " << c.app->get_name() << ": " << one_line(where(e.what()) + e.what()) << "\n";
      return kExitBadInput;
    } catch (const std::invalid_argument& e) {
      std::cerr << "softgrasp " << c.app->get_name() << ": " << one_line(where(e.what()) + e.what()) << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "softgrasp " << c.app->get_name() << ": internal error: " << one_line(e.what())
                << " (please report it with the input file)\n";
      return kExitInternal;
    }
  }
  return kExitBadInput;
}

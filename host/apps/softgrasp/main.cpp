// softgrasp: command-line front end of the grasp library. Run `softgrasp --help` for the
// commands; each lives in cmd_<name>.cpp beside this file (see command.hpp).
// Exit codes: 0 success, 1 a negative answer (infeasible grasp, object not held), 2 bad input
// (the message on stderr names the file and field), 3 internal error.
// This is the API boundary: library exceptions are caught here and turned into messages.

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"
#include "softgrasp/common/error.hpp"

namespace softgrasp::cli {

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError("", "cannot write '" + path + "' (does its directory exist?)");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError("", "cannot write '" + path + "'");
  }
}

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
  std::fflush(stdout);
}

}  // namespace softgrasp::cli

int main(int argc, char** argv) {
  using namespace softgrasp::cli;
  CLI::App app{"softgrasp: optimal grasps of compliant objects"};
  app.require_subcommand(1);
  std::vector<Command> commands;
#define SOFTGRASP_COMMAND(name) commands.push_back(add_##name##_command(app));
#include "softgrasp_commands.inc"
#undef SOFTGRASP_COMMAND

  // CLI11 reports an unknown first word only as "A subcommand is required": name it instead.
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
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  for (const Command& c : commands) {
    if (!c.app->parsed()) continue;
    const std::string where = c.file && !c.file->empty() ? *c.file + ": " : "";
    try {
      return c.run();
    } catch (const softgrasp::InputError& e) {
      std::cerr << "softgrasp " << c.app->get_name() << ": " << where << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::invalid_argument& e) {
      std::cerr << "softgrasp " << c.app->get_name() << ": " << where << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "softgrasp " << c.app->get_name() << ": internal error: " << e.what()
                << " (please report it with the input file)\n";
      return kExitInternal;
    }
  }
  return kExitBadInput;
}

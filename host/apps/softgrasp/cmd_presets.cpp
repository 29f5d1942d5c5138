// softgrasp presets [--json]: list the built-in objects and fingertips with their sources.
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "softgrasp/io/report.hpp"

softgrasp::cli::Command add_presets_command(CLI::App& parent) {
  using namespace softgrasp;
  auto json = std::make_shared<bool>(false);
  cli::Command c;
  c.app = parent.add_subcommand("presets", "List the built-in objects and fingertips with sources");
  c.app->add_flag("--json", *json, "print JSON");
  c.run = [json]() {
    cli::print(*json ? presets_json().dump(2) + "\n" : presets_table());
    return cli::kExitOk;
  };
  return c;
}

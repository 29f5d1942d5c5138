// softgrasp export mjcf PLAN.json [--out FILE] [--tip-mass KG]: a plan as a MuJoCo model
// (host/softgrasp/io/mjcf_export.hpp: what the file holds and how the Hertz contact is mapped).
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/mjcf_export.hpp"

softgrasp::cli::Command add_export_command(CLI::App& parent) {
  using namespace softgrasp;
  struct Args {
    std::string out;
    double tip_mass_kg = MjcfOptions{}.fingertip_mass_kg;
  };
  auto a = std::make_shared<Args>();
  cli::Command c;
  c.file = std::make_shared<std::string>();
  c.app = parent.add_subcommand("export", "Write a plan in another tool's format (mjcf: MuJoCo)");
  c.app->require_subcommand(1);
  CLI::App* mj = c.app->add_subcommand("mjcf", "The plan's object and fingertips as a MuJoCo MJCF model");
  mj->add_option("PLAN", *c.file, "plan JSON (softgrasp plan --out PLAN.json)")->required();
  mj->add_option("--out", a->out, "write the MJCF here (default: standard output)");
  mj->add_option("--tip-mass", a->tip_mass_kg, "mass of each fingertip body [kg] (default 0.02)");
  c.run = [a, file = c.file]() {
    if (!(a->tip_mass_kg > 0) || !std::isfinite(a->tip_mass_kg)) throw InputError("--tip-mass", "must be > 0 kg");
    if (!a->out.empty()) cli::check_writable(a->out, "--out");
    MjcfOptions o;
    o.fingertip_mass_kg = a->tip_mass_kg;
    const std::string xml = plan_mjcf(load_document(*file), o);
    if (a->out.empty()) {
      cli::print(xml);
    } else {
      cli::write_file_atomically(a->out, xml);
      cli::print("mjcf       written to " + a->out + "\n");
    }
    return cli::kExitOk;
  };
  return c;
}

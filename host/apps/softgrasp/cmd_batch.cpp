// softgrasp batch FILE [--shard i/N] [--allow-implausible]: plan objects x load sets, one JSON line per job.
#include <nlohmann/json.hpp>

#include <iostream>

#include "command.hpp"
#include "softgrasp/io/batch.hpp"
#include "softgrasp/io/document.hpp"

softgrasp::cli::Command add_batch_command(CLI::App& parent) {
  using namespace softgrasp;
  auto shard_text = std::make_shared<std::string>();
  auto allow = std::make_shared<bool>(false);
  cli::Command c;
  c.file = std::make_shared<std::string>();
  c.app = parent.add_subcommand("batch", "Plan many objects x load sets; one JSON line per job");
  c.app->add_option("FILE", *c.file, "objects, load_sets and plan settings, YAML or JSON")->required();
  c.app->add_option("--shard", *shard_text, "run only jobs with job % N == i (i/N, 0 <= i < N)");
  c.app->add_flag("--allow-implausible", *allow,
                  "plan objects whose sizes, moduli, friction or masses are outside their plausible ranges (a warning each) "
                  "instead of exit 2");
  c.run = [shard_text, allow, file = c.file]() {
    const Shard shard = shard_text->empty() ? Shard{} : parse_shard(*shard_text);
    const std::vector<BatchJob> jobs = read_batch(load_document(*file), *allow, &std::cerr);
    for (const BatchJob& j : jobs) {
      if (j.job % shard.count != shard.index) continue;
      cli::print(run_batch_job(j).dump() + "\n");  // one complete line per job, as soon as it is done
    }
    return cli::kExitOk;
  };
  return c;
}

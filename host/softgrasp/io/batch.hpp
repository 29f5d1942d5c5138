#pragma once
// Batch planning over many objects (proposal step 4: "repeat steps 1-3 for all B"):
//
//   objects:                       # each in the plan/eval object schema
//     - {preset: apple}
//     - {preset: tomato, mu: 0.3}
//   load_sets:                     # each a label and a loads list (the eval schema)
//     - {label: weight, loads: [{family: gravity, directions: 26}]}
//   plan: {k: 3, model: point, criterion: linf, fingertip: {preset: dragon_skin_30},
//          constraints: {...}, method: continuous}
//
// Jobs are objects x load sets in that order (job = object_index * n_sets + set_index);
// `--shard i/N` runs the jobs with job % N == i (0 <= i < N), so any job runner (GNU parallel,
// a cluster's array jobs) can split a batch with no scheduler of ours. One JSON line per job.

#include <nlohmann/json.hpp>
#include <iosfwd>
#include <string>
#include <vector>

namespace softgrasp {

struct Shard {
  int index = 0;  ///< 0 <= index < count
  int count = 1;
};

/// Parses "i/N"; throws InputError("--shard", ...) when malformed.
Shard parse_shard(const std::string& text);

/// One plan document (plan_input.hpp schema) per job, with its labels.
struct BatchJob {
  int job = 0;
  std::string object_label, load_set_label;
  nlohmann::json plan_document;
};

/// Every job of the batch document (validated as a whole first, so a bad entry stops the
/// batch before any work, naming the field). An implausible input (io/plausibility.hpp) is a bad
/// entry too, unless `allow_implausible`: then a warning line on `warn` each.
std::vector<BatchJob> read_batch(const nlohmann::json& doc, bool allow_implausible = false, std::ostream* warn = nullptr);

/// Runs one job: the JSON line of its result (never throws for an infeasible object).
nlohmann::json run_batch_job(const BatchJob& job);

}  // namespace softgrasp

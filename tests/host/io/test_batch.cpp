// Tests for io/batch: shards partition the jobs, jobs are objects x load sets in order, and a
// bad entry is named in the batch's own terms before any work is done.
#include "sg_test.hpp"

#include <set>
#include <sstream>
#include <string>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/batch.hpp"
#include "softgrasp/io/document.hpp"

using namespace softgrasp;

static const char* kBatch = R"(
objects: [{preset: apple}, {preset: tomato}, {preset: proposal_ellipsoid}]
load_sets:
  - {label: weight, loads: [{family: gravity, directions: 6}]}
  - {label: pull, loads: [{family: pull, magnitude_N: 1, direction: [0, 0, 1]}]}
plan: {k: 3}
)";

static void jobs_are_objects_times_sets(void** /*state*/) {
  const auto jobs = read_batch(parse_document(kBatch, "b.yaml"));
  assert_int_equal(static_cast<int>(jobs.size()), 6);
  assert_string_equal(jobs[3].object_label.c_str(), "tomato");
  assert_string_equal(jobs[3].load_set_label.c_str(), "pull");
  for (size_t i = 0; i < jobs.size(); ++i) assert_int_equal(jobs[i].job, static_cast<int>(i));
}

static void shards_partition_the_jobs(void** /*state*/) {
  // Every job runs in exactly one of the N shards.
  for (int n : {1, 2, 4, 7}) {
    std::multiset<int> seen;
    for (int i = 0; i < n; ++i) {
      const Shard s = parse_shard(std::to_string(i) + "/" + std::to_string(n));
      for (int job = 0; job < 6; ++job) if (job % s.count == s.index) seen.insert(job);
    }
    assert_int_equal(static_cast<int>(seen.size()), 6);
    for (int job = 0; job < 6; ++job) assert_int_equal(static_cast<int>(seen.count(job)), 1);
  }
}

static void bad_shards_rejected(void** /*state*/) {
  for (const char* bad : {"", "3", "1/0", "2/2", "-1/3", "a/b", "1/2/3", "1/"}) {
    bool threw = false;
    try { (void)parse_shard(bad); } catch (const InputError& e) { threw = e.field() == "--shard"; }
    SG_ASSERT_TRUE_MSG(threw, "accepted shard '%s'", bad);
  }
}

static void bad_entries_named_in_batch_terms(void** /*state*/) {
  std::string text = kBatch;
  text.replace(text.find("{preset: tomato}"), 16, "{preset: kiwi}");
  try {
    (void)read_batch(parse_document(text, "b.yaml"));
    fail_msg("accepted an unknown preset");
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(e.field() == "objects[1].preset", "field '%s' (%s)", e.field().c_str(), e.what());
  }
}

// Issue 18: an object in millimetres is a bad entry, named in the batch's terms; allowed, a
// warning names the same field.
static void implausible_objects_named_in_batch_terms(void** /*state*/) {
  std::string text = kBatch;
  text.replace(text.find("{preset: tomato}"), 16, "{superquadric: {semi_axes_m: [30, 30, 40]}, material: {E_Pa: 2.0e6, nu: 0.35}, mu: 0.5, mass_kg: 0.2}");
  try {
    (void)read_batch(parse_document(text, "b.yaml"));
    fail_msg("accepted a 60-80 m object");
  } catch (const InputError& e) {
    SG_ASSERT_TRUE_MSG(e.field() == "objects[1].superquadric.semi_axes_m[0]", "field '%s' (%s)", e.field().c_str(), e.what());
  }
  std::ostringstream warn;
  const auto jobs = read_batch(parse_document(text, "b.yaml"), true, &warn);
  assert_int_equal(static_cast<int>(jobs.size()), 6);
  SG_ASSERT_TRUE_MSG(warn.str().find("warning: objects[1].superquadric.semi_axes_m[2]: 40 m") != std::string::npos, "%s",
                     warn.str().c_str());
}

// Issue 17, item 2: a job that finds no grasp has no "stability" in its plan document, and
// run_batch_job read that key from a const json with operator[] (undefined behaviour: the line
// came out as `"stability":}` or `"stability":2.26e-306`, exit 0). Its line must be valid JSON
// with stability null.
static void a_job_without_a_grasp_writes_valid_json(void** /*state*/) {
  const auto jobs = read_batch(parse_document(R"(
objects: [{preset: apple}]
load_sets: [{label: crush, loads: [{family: pull, magnitude_N: 5000, direction: [0, 0, 1]}]}]
plan: {k: 2, method: exhaustive}
)", "b.yaml"));
  const nlohmann::json line = run_batch_job(jobs.at(0));
  assert_false(line.at("found").get<bool>());
  const nlohmann::json back = nlohmann::json::parse(line.dump());  // throws on invalid JSON
  SG_ASSERT_TRUE_MSG(back.at("stability").is_null(), "stability %s", back.at("stability").dump().c_str());
  assert_true(back.at("contacts").is_array());
  assert_true(back.at("message").is_string());
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(jobs_are_objects_times_sets),
      cmocka_unit_test(shards_partition_the_jobs),
      cmocka_unit_test(bad_shards_rejected),
      cmocka_unit_test(bad_entries_named_in_batch_terms),
      cmocka_unit_test(implausible_objects_named_in_batch_terms),
      cmocka_unit_test(a_job_without_a_grasp_writes_valid_json),
  };
  return cmocka_run_group_tests_name("io/batch", tests, nullptr, nullptr);
}

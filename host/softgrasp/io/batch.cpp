#include "softgrasp/io/batch.hpp"

#include <cmath>
#include <cstdlib>
#include <iostream>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/json_reader.hpp"
#include "softgrasp/io/plan_input.hpp"
#include "softgrasp/io/plan_report.hpp"
#include "softgrasp/io/plausibility.hpp"
#include "softgrasp/io/build_info.hpp"

namespace softgrasp {

Shard parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  Shard s;
  char* end = nullptr;
  bool ok = slash != std::string::npos && slash > 0 && slash + 1 < text.size();
  if (ok) {
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    s.index = static_cast<int>(std::strtol(a.c_str(), &end, 10));
    ok = *end == '\0';
    s.count = static_cast<int>(std::strtol(b.c_str(), &end, 10));
    ok = ok && *end == '\0' && s.count >= 1 && s.index >= 0 && s.index < s.count;
  }
  if (!ok) throw InputError("--shard", "expected i/N with 0 <= i < N (e.g. 0/4), got '" + text + "'");
  return s;
}

std::vector<BatchJob> read_batch(const nlohmann::json& doc, bool allow_implausible, std::ostream* warn) {
  const JsonReader root(doc, "");
  root.expect_object({"objects", "load_sets", "plan"});
  const JsonReader objs = root.child("objects"), sets = root.child("load_sets");
  if (objs.array_size() == 0) objs.fail("empty: list at least one object");
  if (sets.array_size() == 0) sets.fail("empty: list at least one load set");
  nlohmann::json base = nlohmann::json::object();
  if (root.has("plan")) {
    const JsonReader p = root.child("plan");
    p.expect_object({"k", "mu", "model", "criterion", "hand", "safety", "fingertip", "constraints", "method", "nodes", "starts", "seed"});
    base = p.node();
  }
  std::vector<BatchJob> jobs;
  for (size_t o = 0; o < objs.array_size(); ++o) {
    const JsonReader obj = objs.element(o);
    for (size_t s = 0; s < sets.array_size(); ++s) {
      const JsonReader set = sets.element(s);
      set.expect_object({"label", "loads"});
      BatchJob j;
      j.job = static_cast<int>(o * sets.array_size() + s);
      j.plan_document = base;
      j.plan_document["object"] = obj.node();
      j.plan_document["loads"] = set.child("loads").node();
      j.load_set_label = set.has("label") ? set.child("label").string() : "set" + std::to_string(s);
      // Validate now, naming the batch's own fields.
      try {
        const PlanSetup ps = read_plan_input(j.plan_document);
        j.object_label = ps.problem.object.name;
        std::vector<Implausible> found = check_plausible(ps.problem);
        if (allow_implausible)
          for (Implausible& i : found) i.field = "objects[" + std::to_string(o) + "]" + (i.field.rfind("object", 0) == 0 ? i.field.substr(6) : "." + i.field);
        enforce_plausible(found, allow_implausible, warn ? *warn : std::cerr);
      } catch (const InputError& e) {
        const std::string f = e.field();
        const bool in_obj = f.rfind("object", 0) == 0, in_loads = f.rfind("loads", 0) == 0;
        const std::string where = in_obj ? "objects[" + std::to_string(o) + "]" + f.substr(6)
                                  : in_loads ? "load_sets[" + std::to_string(s) + "]." + f
                                             : "plan." + f;
        const std::string what = e.what();
        const size_t colon = what.find(": ");
        throw InputError(where, colon != std::string::npos && !f.empty() ? what.substr(colon + 2) : what);
      }
      jobs.push_back(std::move(j));
    }
  }
  return jobs;
}

nlohmann::json run_batch_job(const BatchJob& job) {
  PlanSetup setup = read_plan_input(job.plan_document);
  setup.options.quiet = true;
  const Plan plan = plan_grasp(setup.problem, setup.options);
  const nlohmann::json full = plan_json(setup, plan);
  nlohmann::json line;
  line["job"] = job.job;
  line["softgrasp"] = build_info_json();
  line["object"] = job.object_label;
  line["load_set"] = job.load_set_label;
  line["found"] = plan.found;
  line["quality"] = full.contains("quality") ? full["quality"] : nlohmann::json(nullptr);
  line["damage_margin"] = full.contains("damage_margin") ? full["damage_margin"] : nlohmann::json(nullptr);
  line["slip_margin"] = full.contains("slip_margin") ? full["slip_margin"] : nlohmann::json(nullptr);
  // full is const: a key it lacks (no grasp found: no stability) must not be read with [] (UB).
  line["stability"] = full.contains("stability") ? full["stability"] : nlohmann::json(nullptr);
  line["contacts"] = full.contains("contacts") ? full["contacts"] : nlohmann::json::array();
  line["seconds"] = plan.seconds;
  if (!plan.found) line["message"] = plan.message;
  return line;
}

}  // namespace softgrasp

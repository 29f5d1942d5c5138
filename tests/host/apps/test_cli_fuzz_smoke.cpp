// The CLI fuzz harness's smoke run inside `make test` (issue 17): tools/cli_fuzz.py, seeded, for
// about 40 s of cases (mutated example documents, plans, fit CSVs, meshes, LCM logs; each case
// under a time and a memory limit) must end with no crash, no hang, no internal error and no
// memory blow-up. `make fuzz` runs the same harness for longer (CLI_FUZZ_SECONDS).
#include "host/cli_run.hpp"

#include <unistd.h>

static void a_seeded_fuzz_run_finds_no_defect(void** /*state*/) {
  const std::string py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  const std::string out = path_of("fuzz.json"), err = path_of("fuzz.err");
  const std::string cmd = py + " " + SOFTGRASP_SOURCE_DIR + "/tools/cli_fuzz.py --bin " + SOFTGRASP_BIN +
                          " --seed 17 --seconds 40 --timeout 60 --json --keep " + path_of("defects") + " >" + out + " 2>" + err;
  const int st = std::system(cmd.c_str());
  const std::string text = slurp(out);
  std::printf("%s", text.c_str());
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    fail_msg("no summary from cli_fuzz.py (%s): %s", e.what(), slurp(err).c_str());
  }
  SG_ASSERT_TRUE_MSG(WIFEXITED(st) && WEXITSTATUS(st) == 0 && j.at("defects").get<int>() == 0,
                     "defects (kept in %s): %s", path_of("defects").c_str(), slurp(err).c_str());
  assert_true(j.at("cases").get<int>() > 0);
}

// `make fuzz` passes the binary as a relative path (build/bin/softgrasp) while every case runs
// in a directory of its own: the harness must resolve it first (it did not: no case ran).
static void a_relative_binary_path_is_resolved(void** /*state*/) {
  const std::string py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  const std::string bin = SOFTGRASP_BIN;
  const size_t slash = bin.rfind('/');
  const size_t slash2 = bin.rfind('/', slash - 1);
  const std::string dir = bin.substr(0, slash2), rel = bin.substr(slash2 + 1);  // build, bin/softgrasp
  const std::string out = path_of("relative.json"), err = path_of("relative.err");
  const std::string cmd = "cd " + dir + " && " + py + " " + SOFTGRASP_SOURCE_DIR + "/tools/cli_fuzz.py --bin " + rel +
                          " --seed 3 --cases 4 --json >" + out + " 2>" + err;
  const int st = std::system(cmd.c_str());
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(slurp(out));
  } catch (const std::exception& e) {
    fail_msg("no summary from cli_fuzz.py --bin %s (%s): %s", rel.c_str(), e.what(), slurp(err).c_str());
  }
  SG_ASSERT_TRUE_MSG(WIFEXITED(st) && WEXITSTATUS(st) == 0, "%s", slurp(err).c_str());
  assert_int_equal(j.at("cases").get<int>(), 4);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(a_relative_binary_path_is_resolved),
      cmocka_unit_test(a_seeded_fuzz_run_finds_no_defect),
  };
  return cmocka_run_group_tests_name("cli fuzz smoke", tests, nullptr, nullptr);
}

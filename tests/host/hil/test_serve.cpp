// softgrasp-hil --serve and `make hand` (host/softgrasp/hil/serve.hpp): the README's walk-through
// "Run a plan on the simulated hand yourself", run as written. Its commands are read from the
// README (between <!-- hand-walkthrough --> and <!-- /hand-walkthrough -->): the first keeps the
// hand up, the second runs the plan on it from a second terminal. The hand must reach HOLD, the
// served side must take the support away and report the object held (moved < 10 mm, the HIL's
// "dropped" bound), the run must exit 0, and Ctrl-C must stop everything and delete the network
// namespace. Also: the command the server prints is the README's; the refusals (exit 2, 3).
// Needs root (network namespaces); without it the walk-through says it is skipped and why.
#include <sys/stat.h>

#include <regex>

#include "softgrasp/hil/process.hpp"

#include "host/cli_run.hpp"

using softgrasp::hil::Process;

namespace {

const std::string kSrc = SOFTGRASP_SOURCE_DIR;
const std::string kBuild = SOFTGRASP_BUILD_DIR;
const std::string kHil = std::string(SOFTGRASP_BIN_DIR) + "/softgrasp-hil";

// The commands of the README's walk-through block: the lines of its fenced code, without
// comments (a trailing "# ..." included) and blank lines.
std::vector<std::string> walkthrough_commands() {
  const std::string readme = slurp(kSrc + "/README.md");
  const size_t a = readme.find("<!-- hand-walkthrough -->"), b = readme.find("<!-- /hand-walkthrough -->");
  if (a == std::string::npos || b == std::string::npos || b < a) return {};
  std::stringstream block(readme.substr(a, b - a));
  std::vector<std::string> cmds;
  std::string line;
  bool in_code = false;
  while (std::getline(block, line)) {
    if (line.rfind("```", 0) == 0) {
      in_code = !in_code;
      continue;
    }
    if (!in_code) continue;
    const size_t hash = line.find(" #");
    if (hash != std::string::npos) line = line.substr(0, hash);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (!line.empty() && line[0] != '#') cmds.push_back(line);
  }
  return cmds;
}

// The README's paths are relative to the source tree with the build in build/; a test build
// elsewhere (SAN=1: build-san) is passed to make as BUILD= and put in place of build/.
std::string for_this_build(std::string cmd) {
  const std::string rel = kBuild.rfind(kSrc + "/", 0) == 0 ? kBuild.substr(kSrc.size() + 1) : kBuild;
  if (rel == "build") return cmd;
  if (cmd.rfind("make ", 0) == 0) return cmd + " BUILD=" + rel;
  return std::regex_replace(cmd, std::regex("(^| )build/"), "$1" + rel + "/");
}

bool namespace_exists(const std::string& name) {
  struct stat sb{};
  return stat(("/run/netns/" + name).c_str(), &sb) == 0;
}

bool root_with_iproute() { return geteuid() == 0 && std::system("ip -V >/dev/null 2>&1") == 0; }

}  // namespace

static void the_readme_block_has_the_two_commands(void**) {
  const std::vector<std::string> cmds = walkthrough_commands();
  assert_int_equal(cmds.size(), 2);
  assert_string_equal(cmds[0].c_str(), "make hand");
  assert_true(cmds[1].rfind("ip netns exec softgrasp-hand build/bin/softgrasp run build/demo/apple_plan.json", 0) == 0);
}

static void the_walkthrough_runs_as_written(void**) {
  if (!root_with_iproute()) {
    std::printf("SKIPPED: the served hand needs root and iproute2 for its network namespace (never the real interfaces)\n");
    skip();
  }
  if (namespace_exists("softgrasp-hand")) {
    std::printf("SKIPPED: a hand is already served in network namespace softgrasp-hand (someone's make hand): not touched\n");
    skip();
  }
  const std::vector<std::string> cmds = walkthrough_commands();
  assert_int_equal(cmds.size(), 2);
  // Fixture: terminal 1, from the source tree.
  Process hand;
  hand.start({"/bin/sh", "-c", "cd '" + kSrc + "' && exec " + for_this_build(cmds[0])}, path_of("hand.out"), path_of("hand.err"), "make hand");
  const bool ready = hand.wait_for_line("softgrasp-hil: hand ready", 300.0);  // make hand may plan the demo's plan first
  if (!ready) {
    hand.stop(SIGINT, 20.0);
    fail_msg("make hand: no ready line: %s\n%s", slurp(path_of("hand.out")).c_str(), slurp(path_of("hand.err")).c_str());
  }
  // The command the server prints is the README's (with absolute paths).
  const std::string served = slurp(path_of("hand.out"));
  std::string readme_abs = std::regex_replace(for_this_build(cmds[1]), std::regex(" (build[^ ]*/)"), " " + kSrc + "/$1");
  assert_non_null(strstr(served.c_str(), readme_abs.c_str()));

  // Act: terminal 2, the README's command as written.
  const Run run = run_shell("cd '" + kSrc + "' && " + for_this_build(cmds[1]));
  usleep(1500000);  // the release reaches the server, which reports the hold
  const std::string report = slurp(path_of("hand.out"));
  const int stopped = hand.stop(SIGINT, 30.0);  // Ctrl-C at terminal 1
  const std::string final_out = slurp(path_of("hand.out"));

  // Assert: the run completed, the hand held the object on its own, everything stopped.
  if (run.code != 0) fail_msg("the README's run exited %d:\n%s\n%s", run.code, run.out.c_str(), run.err.c_str());
  assert_non_null(strstr(run.out.c_str(), "placed for the hand"));
  assert_non_null(strstr(run.out.c_str(), "done: approach, grasp, hold and release completed"));
  assert_non_null(strstr(report.c_str(), "the support is away, the grasp alone holds the object"));
  std::smatch m;
  if (!std::regex_search(report, m, std::regex("hold 1: held without the support for ([0-9.]+) s; object moved at most ([0-9.]+) mm")))
    fail_msg("no held report from the server:\n%s", report.c_str());
  assert_true(std::stod(m[1].str()) > 1.0);   // the README's run holds 2 s (its default --hold)
  assert_true(std::stod(m[2].str()) < 10.0);  // the HIL's "dropped" bound
  assert_non_null(strstr(final_out.c_str(), "softgrasp-hil: stopping the hand"));
  assert_false(namespace_exists("softgrasp-hand"));
  struct stat sb{};
  assert_true(stat("/run/softgrasp-hand.pid", &sb) != 0);
  (void)stopped;
}

static void a_second_server_on_the_same_namespace_is_refused(void**) {
  if (!root_with_iproute()) {
    std::printf("SKIPPED: needs root and iproute2 (network namespaces)\n");
    skip();
  }
  // Fixture: the demo's plan, planned into this test's scratch directory (a fresh clone has no
  // build/demo/ yet).
  const std::string plan = path_of("apple_plan.json");
  const Run planned = run("plan " + kSrc + "/examples/apple_plan.yaml --out " + plan);
  if (planned.code != 0) fail_msg("softgrasp plan exited %d: %s", planned.code, planned.err.c_str());
  const std::string ns = "sg-serve-" + std::to_string(getpid());
  Process first;
  first.start({kHil, "--serve", "--duration", "60", "--netns", ns, "--plan", plan, "--out", path_of("first")}, path_of("first.out"), path_of("first.err"),
              "softgrasp-hil --serve");
  const bool ready = first.wait_for_line("softgrasp-hil: hand ready", 60.0);
  const Run second = run_shell(kHil + " --serve --duration 5 --netns " + ns + " --plan " + plan + " --out " + path_of("second"));
  first.stop(SIGINT, 30.0);
  assert_true(ready);
  assert_int_equal(second.code, 3);
  assert_non_null(strstr(second.err.c_str(), "already served"));
  assert_non_null(strstr(second.err.c_str(), ns.c_str()));
  assert_false(namespace_exists(ns));
}

static void scenario_options_with_serve_and_serve_options_without_are_refused(void**) {
  Run r = run_shell(kHil + " --serve --scenario nominal");
  assert_int_equal(r.code, 2);
  assert_non_null(strstr(r.err.c_str(), "--scenario"));
  r = run_shell(kHil + " --serve --loads 3");
  assert_int_equal(r.code, 2);
  assert_non_null(strstr(r.err.c_str(), "--loads"));
  r = run_shell(kHil + " --duration 5");
  assert_int_equal(r.code, 2);
  assert_non_null(strstr(r.err.c_str(), "only with --serve"));
  r = run_shell(kHil + " --serve --netns 'bad/name'");
  assert_int_equal(r.code, 2);
  assert_non_null(strstr(r.err.c_str(), "--netns"));
}

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_readme_block_has_the_two_commands),
      cmocka_unit_test(scenario_options_with_serve_and_serve_options_without_are_refused),
      cmocka_unit_test(a_second_server_on_the_same_namespace_is_refused),
      cmocka_unit_test(the_walkthrough_runs_as_written),
  };
  const int rc = cmocka_run_group_tests_name("serve", tests, nullptr, nullptr);
  std::system(("rm -rf '" + scratch() + "'").c_str());
  return rc;
}

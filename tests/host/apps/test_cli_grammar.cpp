// The one command-line grammar of every softgrasp program (README "One command-line grammar";
// host/apps/tool_main.hpp, firmware/ports/posix/main_posix.c): `--version` prints the version
// and git commit and exits 0; `--help` exits 0; an unknown option exits 2 naming it (CLI11's own
// codes, 105..115, were what softgrasp-sim-bootloader returned); lengths carry `-m` in their
// option names; vectors are written X,Y,Z. The expected version is read from CMakeLists.txt and
// the commit from git here, not from the programs' shared source.
// <regex> before cmocka (through cli_run.hpp): cmocka's `fail` macro breaks libstdc++'s regex.
#include <cstdio>
#include <fstream>
#include <regex>
#include <vector>

#include "host/cli_run.hpp"

static const char* const kPrograms[] = {"softgrasp",        "softgrasp-bridge", "softgrasp-candump",        "softgrasp-canhub",
                                        "softgrasp-canplayer", "softgrasp-flash", "softgrasp-hil",           "softgrasp-plant",
                                        "softgrasp-shapes",  "softgrasp-sim-bootloader", "softgrasp_fw_posix"};
static const char* const kSubcommands[] = {"eval", "plan", "batch", "fit normal", "fit tangential", "fit path", "fit fingertip",
                                           "fit shape", "sim", "run", "log", "log2csv", "presets"};

static Run run_program(const std::string& program, const std::string& args) {
  return run_shell(std::string(SOFTGRASP_BIN_DIR) + "/" + program + " " + args + " </dev/null");
}

static std::string shell_line(const std::string& cmd) {
  std::FILE* p = popen(cmd.c_str(), "r");
  if (!p) return "";
  char b[256] = {0};
  std::string s = std::fgets(b, sizeof b, p) ? b : "";
  pclose(p);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

static void every_program_says_its_version(void** /*state*/) {
  // project(softgrasp ... VERSION x.y.z) in the top-level CMakeLists.txt.
  const std::string cmake = slurp(std::string(SOFTGRASP_SOURCE_DIR) + "/CMakeLists.txt");
  std::smatch m;
  assert_true(std::regex_search(cmake, m, std::regex(R"(project\(softgrasp[^)]*VERSION ([0-9.]+)\))")));
  const std::string version = m[1];
  std::string commit = shell_line("git -C " + std::string(SOFTGRASP_SOURCE_DIR) + " rev-parse --short=12 HEAD 2>/dev/null");
  for (const char* p : kPrograms) {
    const Run r = run_program(p, "--version");
    SG_ASSERT_TRUE_MSG(r.code == 0, "%s --version: exit %d: %s", p, r.code, r.err.c_str());
    const std::string want = std::string(p) + " " + version + " (commit ";
    SG_ASSERT_TRUE_MSG(r.out.rfind(want, 0) == 0, "%s --version printed '%s', expected it to start '%s'", p, r.out.c_str(), want.c_str());
    // The commit the build came from: HEAD's (a build before the last commit would differ: rebuild).
    const std::string said = r.out.substr(want.size());
    SG_ASSERT_TRUE_MSG(commit.empty() ? said.rfind("unknown", 0) == 0 : said.rfind(commit, 0) == 0, "%s: commit '%s', git HEAD %s", p,
                       said.c_str(), commit.c_str());
  }
  // And every JSON output carries them.
  const Run e = run("eval --json " + std::string(SOFTGRASP_SOURCE_DIR) + "/examples/apple_default.yaml");
  const nlohmann::json j = nlohmann::json::parse(e.out);
  assert_string_equal(j.at("softgrasp").at("version").get<std::string>().c_str(), version.c_str());
}

static void help_exits_0_and_unknown_options_exit_2(void** /*state*/) {
  for (const char* p : kPrograms) {
    const Run h = run_program(p, "--help");
    SG_ASSERT_TRUE_MSG(h.code == 0 && h.out.find("--version") != std::string::npos, "%s --help: exit %d, stdout %s", p, h.code,
                       h.out.c_str());
    const Run u = run_program(p, "--no-such-option");
    SG_ASSERT_TRUE_MSG(u.code == 2 && u.err.find("--no-such-option") != std::string::npos, "%s --no-such-option: exit %d, stderr %s", p,
                       u.code, u.err.c_str());
  }
}

// Every option of every help page: a length is named with -m; a vector is X,Y,Z (not X Y Z).
static void option_names_carry_units(void** /*state*/) {
  std::vector<std::pair<std::string, std::string>> pages;
  for (const char* p : kPrograms) pages.push_back({p, run_program(p, "--help").out});
  for (const char* s : kSubcommands) pages.push_back({std::string("softgrasp ") + s, run_program("softgrasp", std::string(s) + " --help").out});
  const std::regex option(R"((^|\n)\s+(-\w,)?(--[a-zA-Z0-9-]+))");
  int seen = 0;
  for (const auto& [name, text] : pages) {
    SG_ASSERT_TRUE_MSG(text.find("X Y Z") == std::string::npos, "%s --help writes a vector as X Y Z (the grammar: X,Y,Z)", name.c_str());
    for (std::sregex_iterator it(text.begin(), text.end(), option), end; it != end; ++it) {
      const std::string o = (*it)[3];
      ++seen;
      const bool length = std::regex_search(o, std::regex("radius|height|length|distance|depth"));
      SG_ASSERT_TRUE_MSG(!length || std::regex_search(o, std::regex("-m$")), "%s: %s is a length without -m in its name", name.c_str(), o.c_str());
      SG_ASSERT_TRUE_MSG(!std::regex_search(o, std::regex("-(sec|secs|seconds|msec|millis)$")), "%s: %s: seconds are -s or none, milliseconds -ms",
                         name.c_str(), o.c_str());
    }
  }
  SG_ASSERT_TRUE_MSG(seen > 100, "only %d options found in the help pages: the pattern no longer reads them", seen);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(every_program_says_its_version),
      cmocka_unit_test(help_exits_0_and_unknown_options_exit_2),
      cmocka_unit_test(option_names_carry_units),
  };
  const int rc = cmocka_run_group_tests_name("apps/cli_grammar", tests, nullptr, nullptr);
  std::system(("rm -rf " + scratch()).c_str());
  return rc;
}

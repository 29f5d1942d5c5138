// `make install PREFIX=...` (the install rules of CMakeLists.txt): into a scratch prefix, every
// program is there and runs from it, the examples are where share/softgrasp says, and an installed
// `softgrasp fit --plot` finds the installed plot script with no source tree named (its own
// PREFIX/share/softgrasp/tools, io/plot.cpp).
#include "host/cli_run.hpp"

#include <unistd.h>

#include <fstream>

static void install_into_a_prefix_runs_from_it(void** /*state*/) {
  const std::string prefix = path_of("prefix");
  const Run i = run_shell("cmake --install " + std::string(SOFTGRASP_BUILD_DIR) + " --prefix " + prefix);
  SG_ASSERT_TRUE_MSG(i.code == 0, "cmake --install: exit %d: %s", i.code, i.err.c_str());
  for (const char* p : {"softgrasp", "softgrasp-bridge", "softgrasp-candump", "softgrasp-canhub", "softgrasp-canplayer", "softgrasp-flash",
                        "softgrasp-hil", "softgrasp-plant", "softgrasp-shapes", "softgrasp-sim-bootloader", "softgrasp_fw_posix"}) {
    const Run v = run_shell(prefix + "/bin/" + p + " --version");
    SG_ASSERT_TRUE_MSG(v.code == 0 && v.out.rfind(p, 0) == 0, "%s --version: exit %d %s", p, v.code, v.out.c_str());
  }
  const std::string share = prefix + "/share/softgrasp";
  for (const char* f : {"/examples/apple_plan.yaml", "/examples/objects/pepper_lobed.ply", "/examples/fit/apple_plate.csv", "/tools/plot_csv.py"})
    SG_ASSERT_TRUE_MSG(access((share + f).c_str(), R_OK) == 0, "%s%s not installed", share.c_str(), f);
  assert_int_equal(access((prefix + "/share/doc/softgrasp/README.md").c_str(), R_OK), 0);
  // The README's links point into docs/: the installed copy has it beside the README.
  for (const char* f : {"/docs/README.md", "/docs/hil.md", "/docs/sources.md"})
    SG_ASSERT_TRUE_MSG(access((prefix + "/share/doc/softgrasp" + f).c_str(), R_OK) == 0, "share/doc/softgrasp%s not installed", f);
  // Run from elsewhere, the source tree's tools hidden (SOFTGRASP_TOOLS_DIR pointing nowhere would
  // override; unset, the installed copy must be found before the build's compiled-in path, which
  // a real install may not have).
  // The installed script is made to leave a mark (then run the real one), so the test sees which
  // copy the installed program ran.
  const std::string mark = path_of("installed_script_ran");
  std::ofstream(share + "/tools/plot_csv.py")
      << "import runpy, sys\nopen('" << mark << "', 'w').write('x')\nsys.argv[0] = '" << SOFTGRASP_SOURCE_DIR
      << "/tools/plot_csv.py'\nrunpy.run_path(sys.argv[0], run_name='__main__')\n";
  const std::string png = path_of("fit.png");
  const Run f = run_shell("cd / && env -u SOFTGRASP_TOOLS_DIR " + prefix + "/bin/softgrasp fit normal " + share +
                          "/examples/fit/apple_plate.csv --object-radius-m 0.04 --plot " + png + " --json");
  SG_ASSERT_TRUE_MSG(f.code == 0, "installed fit --plot: exit %d: %s", f.code, f.err.c_str());
  assert_int_equal(access(png.c_str(), R_OK), 0);
  SG_ASSERT_TRUE_MSG(access(mark.c_str(), F_OK) == 0, "the installed softgrasp ran the source tree's plot script, not its own");
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(install_into_a_prefix_runs_from_it)};
  const int rc = cmocka_run_group_tests_name("apps/install", tests, nullptr, nullptr);
  std::system(("rm -rf " + scratch()).c_str());
  return rc;
}

// Tests for `softgrasp fit` (host/apps/softgrasp/cmd_fit.cpp): the example measurements of
// examples/fit/ (written by tools/make_fit_examples.py from E = 3 MPa, nu = 0.35, mu_s = 0.45,
// mu_k = 0.40, a Dragon Skin fingertip of E = 0.9 MPa) give those constants back within the
// reported intervals; the material file is read by `softgrasp eval`; F/T log columns are mapped
// with --columns; bad files exit 2 naming the line or column and write nothing.
#include "host/cli_run.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "softgrasp/io/presets.hpp"


static std::string ex(const char* name) { return std::string(SOFTGRASP_EXAMPLES) + "/fit/" + name; }

static bool in_ci(const nlohmann::json& p, double x) {
  return p["ci"][0].get<double>() <= x && x <= p["ci"][1].get<double>();
}

static nlohmann::json run_json(const std::string& args, int expect_code = 0) {
  const Run r = run(args + " --json");
  SG_ASSERT_TRUE_MSG(r.code == expect_code, "exit %d (expected %d) for %s: %s", r.code, expect_code, args.c_str(), r.err.c_str());
  return nlohmann::json::parse(r.out);
}

static void normal_fit_recovers_the_apple(void** /*state*/) {
  const nlohmann::json j = run_json("fit normal " + ex("apple_plate.csv") + " --object-radius-m 0.04");
  SG_ASSERT_TRUE_MSG(in_ci(j["E_Pa"], 3.0e6), "E %g", j["E_Pa"]["value"].get<double>());
  assert_true(in_ci(j["E_star_Pa"], 3.0e6 / (1 - 0.35 * 0.35)));
  assert_true(in_ci(j["onset_m"], 0.8e-3));
  assert_true(in_ci(j["G_Pa"], 3.0e6 / 2.7));
  assert_true(j["yield_knee"].is_null());
  assert_true(j["warnings"].empty());
  assert_true(j["stats"]["r2"].get<double>() > 0.999);
  // Hemisphere R = 5 mm on the apple.
  const nlohmann::json h = run_json("fit normal " + ex("apple_indenter.csv") + " --indenter-radius-m 0.005 --object-radius-m 0.04");
  assert_true(in_ci(h["E_Pa"], 3.0e6));
  assert_true(in_ci(h["onset_m"], 0.5e-3));
  // The yield example: knee flagged near 0.8 + 0.6 mm, E still right.
  const nlohmann::json y = run_json("fit normal " + ex("apple_yield.csv") + " --object-radius-m 0.04");
  assert_false(y["yield_knee"].is_null());
  const double dk = y["yield_knee"]["displacement_m"].get<double>();
  SG_ASSERT_TRUE_MSG(dk > 1.25e-3 && dk <= 1.4e-3, "knee at %g", dk);
  assert_true(in_ci(y["E_Pa"], 3.0e6));
  assert_true(y["data"]["rows_used"].get<int>() < 200);
}

static void material_file_feeds_eval(void** /*state*/) {
  const std::string mat = path_of("apple.yaml");
  const Run r = run("fit normal " + ex("apple_plate.csv") + " --object-radius-m 0.04 --preset apple --out " + mat);
  assert_int_equal(r.code, 0);
  const std::string text = slurp(mat);
  assert_true(text.find("preset: apple") != std::string::npos);
  // The material file plus contacts, loads and a rigid fingertip is an eval input. (With a
  // 10 mm fingertip the fitted, stiffer apple's bruise limit, 0.7 N, would bind: exit 1.)
  const char* rest = R"(
fingertip: {radius_m: 0.02, material: rigid}
contacts:
  - {surface: [0, 0]}
  - {surface: [0, 3.141592653589793]}
loads:
  - {wrench: [0, 0, -1, 0, 0, 0]}
)";
  const std::string fitted = write_file("eval_fitted.yaml", text + rest);
  const Run e = run("eval " + fitted + " --json");
  SG_ASSERT_TRUE_MSG(e.code == 0, "eval exit %d: %s", e.code, e.err.c_str());
  const std::string preset = write_file("eval_preset.yaml", std::string("object: {preset: apple}\n") + rest);
  const Run p = run("eval " + preset + " --json");
  assert_int_equal(p.code, 0);
  // Same forces, other modulus: penetration scales as E*^(-2/3) (Hertz, rigid fingertip).
  const nlohmann::json jf = nlohmann::json::parse(e.out), jp = nlohmann::json::parse(p.out);
  const double df = jf["loads"][0]["contacts"][0]["penetration_m"].get<double>();
  const double dp = jp["loads"][0]["contacts"][0]["penetration_m"].get<double>();
  SG_ASSERT_REL(jf["loads"][0]["contacts"][0]["normal_force_N"].get<double>(),
                jp["loads"][0]["contacts"][0]["normal_force_N"].get<double>(), 1e-9);
  const softgrasp::ObjectPreset* ap = softgrasp::find_object_preset("apple");
  const double Es_preset = ap->material.E_Pa / (1 - ap->material.nu * ap->material.nu);
  const nlohmann::json fitj = run_json("fit normal " + ex("apple_plate.csv") + " --object-radius-m 0.04");
  const double Es_fit = fitj["E_Pa"]["value"].get<double>() / (1 - 0.35 * 0.35);
  SG_ASSERT_REL(df / dp, std::pow(Es_preset / Es_fit, 2.0 / 3.0), 1e-6);

  // Tangential on top of it: mu added, the normal fit's material kept, consistency reported.
  const std::string mat2 = path_of("apple2.yaml");
  const nlohmann::json t = run_json("fit tangential " + ex("apple_tangential.csv") + " --object-radius-m 0.04 --material " +
                                    mat + " --out " + mat2);
  assert_true(in_ci(t["mu"], 0.45));
  assert_true(in_ci(t["G_star_Pa"], 3.0e6 / 2.7 / 1.65));
  assert_true(in_ci(t["G_star_fitted_over_predicted"], 1.0));
  assert_true(in_ci(t["nu_implied"], 0.35));
  SG_ASSERT_NEAR(t["slip"]["mu_kinetic"].get<double>(), 0.40, 0.01);
  const std::string t2 = slurp(mat2);
  assert_true(t2.find("mu: 0.45") != std::string::npos);
  assert_true(t2.find("normal:") != std::string::npos && t2.find("tangential:") != std::string::npos);
  const Run e2 = run("eval " + write_file("eval_fitted2.yaml", t2 + rest) + " --json");
  SG_ASSERT_TRUE_MSG(e2.code == 0, "eval exit %d: %s", e2.code, e2.err.c_str());
  SG_ASSERT_REL(nlohmann::json::parse(e2.out)["contacts"][0]["mu"].get<double>(), t["mu"]["value"].get<double>(), 1e-9);

  // The load path against that material: the model holds (exit 0); a wrong E* does not (exit 1).
  const nlohmann::json pj = run_json("fit path " + ex("apple_path.csv") + " --object-radius-m 0.04 --material " + mat2);
  assert_true(pj["pass"].get<bool>());
  assert_int_equal(static_cast<int>(pj["segments"].size()), 5);
  const nlohmann::json pw = run_json("fit path " + ex("apple_path.csv") + " --object-radius-m 0.04 --material " + mat2 +
                                     " --E-star-Pa 2e6", 1);
  assert_false(pw["pass"].get<bool>());
}

static void fingertip_calibration(void** /*state*/) {
  const std::string out = path_of("tip.yaml");
  const nlohmann::json j = run_json("fit fingertip " + ex("fingertip.csv") + " --fingertip-radius-m 0.0125 --out " + out);
  assert_true(in_ci(j["gamma"], 1.0 / 3.0));
  assert_true(in_ci(j["hertz"]["E_Pa"], 0.9e6));
  assert_true(in_ci(j["c_m_per_N_gamma"], std::cbrt(3 * 0.0125 * (1 - 0.49 * 0.49) / (4 * 0.9e6))));
  const std::string text = slurp(out) + R"(
object: {preset: apple}
contacts: [{surface: [0, 0]}, {surface: [0, 3.141592653589793]}]
loads: [{wrench: [0, 0, -1, 0, 0, 0]}]
)";
  const Run e = run("eval " + write_file("eval_tip.yaml", text));
  SG_ASSERT_TRUE_MSG(e.code == 0, "eval exit %d: %s", e.code, e.err.c_str());
}

static void log_columns_are_mapped(void** /*state*/) {
  // The plate curve as a F/T log would have it: compression is -z on the sensor.
  std::ifstream in(ex("apple_plate.csv"));
  std::string line;
  std::getline(in, line);
  std::ostringstream log;
  // Column names as `softgrasp log2csv` flattens fingertip_wrench_t (force_N[finger][xyz]), with
  // the rig's displacement joined in.
  log << "# wrench log\nt_s,utime,force_N_0_0,force_N_0_1,force_N_0_2,z_m\n";
  for (int i = 0; std::getline(in, line); ++i) {
    const size_t c = line.find(',');
    log << 0.02 * i << "," << 20000 * i << ",0,0," << -std::stod(line.substr(c + 1)) << "," << line.substr(0, c) << "\n";
  }
  const std::string f = write_file("log.csv", log.str());
  const nlohmann::json m = run_json("fit normal " + f + " --object-radius-m 0.04 --columns displacement_m=z_m,force_N=-force_N_0_2");
  const nlohmann::json d = run_json("fit normal " + ex("apple_plate.csv") + " --object-radius-m 0.04");
  SG_ASSERT_REL(m["E_Pa"]["value"].get<double>(), d["E_Pa"]["value"].get<double>(), 1e-6);
  assert_string_equal(m["data"]["columns"]["force_N"].get<std::string>().c_str(), "-force_N_0_2");
}

static void expect_bad(const std::string& args, const char* words, const std::string& out_file = "") {
  const Run r = run(args);
  SG_ASSERT_TRUE_MSG(r.code == 2, "exit %d for %s (stderr %s)", r.code, args.c_str(), r.err.c_str());
  SG_ASSERT_TRUE_MSG(r.err.find(words) != std::string::npos, "stderr '%s' lacks '%s'", r.err.c_str(), words);
  SG_ASSERT_TRUE_MSG(r.out.empty(), "stdout not empty: %s", r.out.c_str());
  if (!out_file.empty()) SG_ASSERT_TRUE_MSG(access(out_file.c_str(), F_OK) != 0, "%s was written", out_file.c_str());
}

static void bad_input_exits_2_naming_the_place(void** /*state*/) {
  const std::string out = path_of("never.yaml");
  const std::string g = " --object-radius-m 0.04 --out " + out;
  expect_bad("fit normal " + write_file("b1.csv", "displacement_m,force_N\n0,0\n1e-4,x1\n") + g,
             "line 3, column 'force_N': 'x1' is not a number", out);
  expect_bad("fit normal " + write_file("b2.csv", "displacement_m,load_N\n0,0\n") + g,
             "column 'force_N': missing (the file has: displacement_m, load_N)", out);
  expect_bad("fit normal " + write_file("b3.csv", "displacement_m,force_N\n0,0\n0,0,0\n") + g,
             "line 3: 3 cells, but the header has 2", out);
  expect_bad("fit normal " + write_file("b4.csv", "displacement_m,force_N\n0,0\n1e-4,\n") + g,
             "line 3, column 'force_N': empty cell", out);
  expect_bad("fit normal " + ex("apple_plate.csv") + g + " --columns weight_N=fz", "--columns: 'weight_N' is not a column", out);
  expect_bad("fit normal " + path_of("absent.csv") + g, "cannot read", out);
  expect_bad("fit normal " + ex("apple_plate.csv") + " --out " + out, "--object-radius-m", out);
  expect_bad("fit normal " + ex("apple_plate.csv") + g + " --preset banana", "unknown preset 'banana'", out);
  expect_bad("fit tangential " + write_file("b5.csv", "normal_force_N,tangential_displacement_m,tangential_force_N\n"
                                                        "10,0,0\n-2,1e-6,0.1\n10,2e-6,0.2\n") + g,
             "only 3 rows", out);
  expect_bad("fit path " + ex("apple_path.csv") + " --object-radius-m 0.04", "needs E*");
  expect_bad("fit fingertip " + write_file("b6.csv", "contact_radius_m,normal_force_N\n0.001,1\n0.002,2\n-0.001,3\n0.002,4\n"),
             "data row 3, column 'contact_radius_m': must be > 0 m");
  expect_bad("fit nonsense x.csv", "subcommand");
  std::string down = "displacement_m,force_N\n";
  for (int i = 0; i < 20; ++i) down += std::to_string(-1e-4 * i) + "," + std::to_string(0.1 * i) + "\n";
  expect_bad("fit normal " + write_file("b7.csv", down) + g, "column 'displacement_m': the largest displacement is at data row 1", out);
}

static void millimetres_under_an_m_header_are_refused(void** /*state*/) {
  // The apple's curve with its displacements in mm under `displacement_m` (issue 18: E = 95 Pa went
  // through). Scaling delta by 1000 scales the fitted E by 1000^(-3/2) exactly (P = E* kappa
  // (delta - delta0)^(3/2): the same fit in other units), so the warned run's E is that of the
  // metre file times 1000^-1.5 = 3.162e-5: the 95 Pa of the issue.
  std::istringstream in(slurp(ex("apple_plate.csv")));
  std::string line, mm;
  std::getline(in, line);
  mm = line + "\n";
  while (std::getline(in, line)) {
    const size_t comma = line.find(',');
    char b[64];
    std::snprintf(b, sizeof b, "%.12g", std::stod(line.substr(0, comma)) * 1e3);
    mm += b + line.substr(comma) + "\n";
  }
  const std::string file = write_file("apple_mm.csv", mm), out = path_of("mm.yaml");
  expect_bad("fit normal " + file + " --object-radius-m 0.04 --out " + out,
             "column 'displacement_m': reaches 1.7 m", out);
  const Run r = run("fit normal " + file + " --object-radius-m 0.04 --allow-implausible --json");
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  SG_ASSERT_TRUE_MSG(r.err.find("warning: column 'displacement_m'") != std::string::npos &&
                         r.err.find("(the value in mm)") != std::string::npos &&
                         r.err.find("warning: E_Pa (fitted)") != std::string::npos,
                     "%s", r.err.c_str());
  const nlohmann::json m = nlohmann::json::parse(r.out);
  const nlohmann::json d = run_json("fit normal " + ex("apple_plate.csv") + " --object-radius-m 0.04");
  SG_ASSERT_REL(m["E_Pa"]["value"].get<double>(), d["E_Pa"]["value"].get<double>() * std::pow(1e3, -1.5), 1e-6);
}

static void plot_is_written(void** /*state*/) {
  const std::string png = path_of("normal.png");
  const Run r = run("fit normal " + ex("apple_plate.csv") + " --object-radius-m 0.04 --plot " + png);
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  const std::string bytes = slurp(png);
  assert_true(bytes.size() > 1000 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
  const std::string csv = slurp(path_of("normal.csv"));
  assert_true(csv.rfind("displacement_m,force_N,model_force_N,residual_N,fitted\n", 0) == 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(normal_fit_recovers_the_apple),
      cmocka_unit_test(material_file_feeds_eval),
      cmocka_unit_test(fingertip_calibration),
      cmocka_unit_test(log_columns_are_mapped),
      cmocka_unit_test(bad_input_exits_2_naming_the_place),
      cmocka_unit_test(millimetres_under_an_m_header_are_refused),
      cmocka_unit_test(plot_is_written),
  };
  const int rc = cmocka_run_group_tests(tests, nullptr, nullptr);
  std::system(("rm -rf " + scratch()).c_str());
  return rc;
}

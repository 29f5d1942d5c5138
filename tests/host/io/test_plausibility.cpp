// Tests for io/plausibility (issue 18, item 1): well-formed but wrong input went through
// silently (`semi_axes_m: [30, 30, 40]` planned a 60-80 m object, `E_Pa: 2` gave a 2.5 m
// penetration, `mu: 36` and `mass_kg: 100` were taken, eval took contacts 40 m off the surface
// and push directions pointing out). Each is now a finding naming the field, the value, the range
// and the likely slip; the CLI exits 2 unless --allow-implausible.
#include "host/cli_run.hpp"

#include <cmath>
#include <sstream>

#include "softgrasp/io/document.hpp"
#include "softgrasp/io/plausibility.hpp"
#include "softgrasp/io/plan_input.hpp"
#include "softgrasp/io/presets.hpp"

using namespace softgrasp;

static bool has(const std::vector<Implausible>& f, const std::string& field, const std::string& text) {
  for (const Implausible& i : f)
    if (i.field == field && i.message.find(text) != std::string::npos) return true;
  return false;
}

static std::string listing(const std::vector<Implausible>& f) {
  std::string s;
  for (const Implausible& i : f) s += i.field + ": " + i.message + "\n";
  return s;
}

// A 40 mm ball of apple flesh, mass and friction as given (sphere volume 4/3 pi 0.04^3 = 268 cm^3).
static nlohmann::json ball(const std::string& extra_object = "", const std::string& contacts = "") {
  const std::string t = R"({"object": {"superquadric": {"semi_axes_m": [0.04, 0.04, 0.04]}, "material": {"E_Pa": 2e6, "nu": 0.35},
    "mass_kg": 0.23, "mu": 0.5)" + extra_object + R"(}, "fingertip": {"radius_m": 0.01, "material": "rigid"},
    "contacts": )" + (contacts.empty() ? R"([{"surface": [0, 0]}, {"surface": [0, 3.141592653589793]}])" : contacts) +
                        R"(, "loads": [{"wrench": [0, 0, -2.26, 0, 0, 0]}]})";
  return nlohmann::json::parse(t);
}

static void a_value_out_of_range_names_the_slip(void** /*state*/) {
  std::vector<Implausible> f;
  check_range("a", 40, plausible_semi_axis(), f);          // 40 mm written as metres
  check_range("b", 2, plausible_modulus(), f);             // 2 MPa written as Pa
  check_range("c", 36, plausible_friction(), f);           // 0.36 written as per cent
  check_range("d", 0.04, plausible_semi_axis(), f);        // plausible: no finding
  check_range("e", 2e6, plausible_modulus(), f);
  check_range("g", 0.36, plausible_friction(), f);
  assert_int_equal(f.size(), 3);
  SG_ASSERT_TRUE_MSG(has(f, "a", "did you mean 0.04 (the value in mm)") && has(f, "a", "2.5 mm"), "%s", listing(f).c_str());
  SG_ASSERT_TRUE_MSG(has(f, "b", "did you mean 2e+06 (the value in MPa)"), "%s", listing(f).c_str());
  SG_ASSERT_TRUE_MSG(has(f, "c", "did you mean 0.36 (the value in per cent)"), "%s", listing(f).c_str());
  // Out of range with no power of ten that brings it in: the range, no guess.
  f.clear();
  check_range("mu", 1e9, plausible_friction(), f);
  assert_int_equal(f.size(), 1);
  assert_true(f[0].message.find("did you mean") == std::string::npos);
}

static void the_issue_cases_are_found(void** /*state*/) {
  // semi_axes_m in millimetres: each axis named.
  nlohmann::json d = ball();
  d["object"]["superquadric"]["semi_axes_m"] = {30, 30, 40};
  d["object"].erase("mass_kg");
  std::vector<Implausible> f = check_plausible(read_eval_input(d));
  for (int i = 0; i < 3; ++i)
    SG_ASSERT_TRUE_MSG(has(f, "object.superquadric.semi_axes_m[" + std::to_string(i) + "]", "(the value in mm)"), "%s", listing(f).c_str());
  // E_Pa: 2, mu: 36.
  d = ball();
  d["object"]["material"]["E_Pa"] = 2;
  d["object"]["mu"] = 36;
  f = check_plausible(read_eval_input(d));
  SG_ASSERT_TRUE_MSG(has(f, "object.material.E_Pa", "MPa") && has(f, "object.mu", "0.36"), "%s", listing(f).c_str());
  // mass_kg: 100 in 268 cm^3 (4/3 pi 0.04^3) is 100 / 2.681e-4 = 3.73e5 kg/m^3; as grams it would be
  // 373 kg/m^3, a light fruit: hinted. 1e4 kg would be 3.73e4 kg/m^3 even as grams: no guess.
  d = ball();
  d["object"]["mass_kg"] = 100;
  f = check_plausible(read_eval_input(d));
  SG_ASSERT_TRUE_MSG(has(f, "object.mass_kg", "3.73e+05 kg/m^3") && has(f, "object.mass_kg", "did you mean 0.1 (the mass in g)"), "%s",
                     listing(f).c_str());
  d["object"]["mass_kg"] = 1e4;
  f = check_plausible(read_eval_input(d));
  SG_ASSERT_TRUE_MSG(has(f, "object.mass_kg", "3.73e+07 kg/m^3") && !has(f, "object.mass_kg", "did you mean"), "%s", listing(f).c_str());
  d["object"]["mass_kg"] = 230;
  f = check_plausible(read_eval_input(d));
  SG_ASSERT_TRUE_MSG(has(f, "object.mass_kg", "did you mean 0.23 (the mass in g)"), "%s", listing(f).c_str());
  // A contact 40 m off the surface (the point in mm), and one pushing out of the object.
  d = ball("", R"([{"point_m": [40, 0, 0], "push_dir": [-1, 0, 0]}, {"point_m": [-0.04, 0, 0], "push_dir": [-1, 0, 0]},
                  {"point_m": [0, 0.04, 0], "push_dir": [0, -1, 0]}])");
  f = check_plausible(read_eval_input(d));
  SG_ASSERT_TRUE_MSG(has(f, "contacts[0].point_m", "3.996e+04 mm outside") && has(f, "contacts[1].push_dir", "180 degrees"),
                     "%s", listing(f).c_str());
  assert_int_equal(f.size(), 2);  // contacts[2] pushes in, on the surface
}

static void plausible_documents_have_no_finding(void** /*state*/) {
  std::vector<Implausible> f = check_plausible(read_eval_input(ball()));
  SG_ASSERT_TRUE_MSG(f.empty(), "%s", listing(f).c_str());
  // Every preset is real data: none is implausible.
  for (const ObjectPreset& p : object_presets()) {
    nlohmann::json d = ball();
    d["object"] = {{"preset", p.name}};
    f = check_plausible(read_eval_input(d));
    SG_ASSERT_TRUE_MSG(f.empty(), "preset %s: %s", p.name.c_str(), listing(f).c_str());
  }
  for (const FingertipPreset& p : fingertip_presets()) {
    nlohmann::json d = ball();
    d["fingertip"] = {{"preset", p.name}};
    f = check_plausible(read_eval_input(d));
    SG_ASSERT_TRUE_MSG(f.empty(), "fingertip preset %s: %s", p.name.c_str(), listing(f).c_str());
  }
  // The shipped examples: plan documents and eval documents.
  for (const char* name : {"apple_plan.yaml", "plan_pepper_mesh.yaml", "plan_pepper_composite.yaml"}) {
    const std::string path = std::string(SOFTGRASP_SOURCE_DIR) + "/examples/" + name;
    f = check_plausible(read_plan_input(load_document(path)).problem);
    SG_ASSERT_TRUE_MSG(f.empty(), "%s: %s", name, listing(f).c_str());
  }
  for (const char* name : {"apple_default.yaml", "sphere_two_fingers.json"}) {
    const std::string path = std::string(SOFTGRASP_SOURCE_DIR) + "/examples/" + name;
    f = check_plausible(read_eval_input(load_document(path)));
    SG_ASSERT_TRUE_MSG(f.empty(), "%s: %s", name, listing(f).c_str());
  }
}

static void the_cli_refuses_or_warns(void** /*state*/) {
  nlohmann::json d = ball();
  d["object"]["material"]["E_Pa"] = 2;
  const std::string file = write_file("soft.json", d.dump());
  Run r = run("eval " + file);
  SG_ASSERT_TRUE_MSG(r.code == 2 && r.err.find("object.material.E_Pa") != std::string::npos && r.err.find("--allow-implausible") != std::string::npos,
                     "exit %d: %s", r.code, r.err.c_str());
  SG_ASSERT_TRUE_MSG(r.err.find('\n') == r.err.size() - 1, "more than one line: %s", r.err.c_str());
  r = run("eval --allow-implausible " + file);
  SG_ASSERT_TRUE_MSG((r.code == 0 || r.code == 1) && r.err.find("warning: object.material.E_Pa") != std::string::npos, "exit %d: %s", r.code,
                     r.err.c_str());
  // plan: the object in millimetres is refused before any search.
  const std::string plan = write_file("mm.yaml",
                                      "object: {superquadric: {semi_axes_m: [30, 30, 40]}, material: {E_Pa: 2.0e6, nu: 0.35}, mu: 0.5}\n"
                                      "fingertip: {radius_m: 0.01, material: rigid}\nk: 2\nloads: [{wrench: [0, 0, -2, 0, 0, 0]}]\n");
  r = run("plan --quiet " + plan);
  SG_ASSERT_TRUE_MSG(r.code == 2 && r.err.find("object.superquadric.semi_axes_m[0]") != std::string::npos &&
                         r.err.find("and 2 more implausible inputs") != std::string::npos,
                     "exit %d: %s", r.code, r.err.c_str());
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(a_value_out_of_range_names_the_slip),
      cmocka_unit_test(the_issue_cases_are_found),
      cmocka_unit_test(plausible_documents_have_no_finding),
      cmocka_unit_test(the_cli_refuses_or_warns),
  };
  return cmocka_run_group_tests_name("io/plausibility", tests, nullptr, nullptr);
}

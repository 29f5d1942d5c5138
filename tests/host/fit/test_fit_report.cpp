// Tests for fit/fit_report: the material file is in the eval schema — read back by
// read_eval_input (the `fit` provenance block accepted and ignored, object and fingertip alike) —
// keeps a base document's other fields, and the JSON/CSV helpers say what they carry.
#include "sg_test.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/fit/fit_report.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/eval_input.hpp"

using namespace softgrasp;

static const char* kContactsAndLoads = R"(
contacts:
  - {surface: [0, 0]}
  - {surface: [0, 3.141592653589793]}
loads:
  - {wrench: [0, 0, -1, 0, 0, 0]}
)";

static nlohmann::json fit_block() {
  ParamEstimate E{3.0e6, 1e4, 2.98e6, 3.02e6};
  return {{"format", "softgrasp-fit/1"}, {"E_Pa", param_json(E)}, {"warnings", nlohmann::json::array({"a note"})}};
}

static void material_file_reads_as_eval_input(void** /*state*/) {
  const nlohmann::json doc =
      material_document(nullptr, "object", "normal", fit_block(), make_elastic(3.0e6, 0.35), 0.45, "apple");
  const std::string yaml = to_yaml(doc);
  // `fit` comes after the values people read.
  assert_true(yaml.find("preset: apple") < yaml.find("fit:"));
  const EvalSetup s = read_eval_input(parse_document(yaml + kContactsAndLoads, "m.yaml"));
  assert_string_equal(s.object->name.c_str(), "apple");
  SG_ASSERT_NEAR(s.object->material->E_Pa, 3.0e6, 1e-3);
  SG_ASSERT_NEAR(s.object->material->nu, 0.35, 0);
  SG_ASSERT_NEAR(s.model.contacts[0].frame.mu, 0.45, 0);
  // JSON syntax alike.
  nlohmann::json j = doc;
  const nlohmann::json cl = parse_document(kContactsAndLoads, "c.yaml");
  j["contacts"] = cl["contacts"];
  j["loads"] = cl["loads"];
  const EvalSetup sj = read_eval_input(parse_document(j.dump(), "m.json"));
  SG_ASSERT_NEAR(sj.object->material->E_Pa, 3.0e6, 0);
  // A key the schema does not know is still refused (the exception is `fit` only).
  nlohmann::json bad = j;
  bad["object"]["fitted"] = 1;
  try {
    read_eval_input(bad);
    fail_msg("unknown key accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "object.fitted");
  }
}

static void base_document_is_updated_not_replaced(void** /*state*/) {
  const nlohmann::json base = parse_document(R"(
object:
  superquadric: {semi_axes_m: [0.04, 0.04, 0.038]}
  material: {E_Pa: 2.0e6, nu: 0.38}
  mass_kg: 0.2
  fit: {normal: {format: softgrasp-fit/1}}
fingertip: {radius_m: 0.01, material: rigid}
)", "b.yaml");
  const nlohmann::json doc = material_document(base, "object", "tangential", fit_block(), std::nullopt, 0.5, "");
  SG_ASSERT_NEAR(doc["object"]["material"]["E_Pa"].get<double>(), 2.0e6, 0);  // kept
  SG_ASSERT_NEAR(doc["object"]["mass_kg"].get<double>(), 0.2, 0);
  assert_true(doc["object"]["fit"].contains("normal"));                        // earlier fit kept
  assert_true(doc["object"]["fit"].contains("tangential"));
  SG_ASSERT_NEAR(doc["object"]["mu"].get<double>(), 0.5, 0);
  // A preset replaces the shape.
  const nlohmann::json p = material_document(base, "object", "normal", fit_block(), std::nullopt, std::nullopt, "tomato");
  assert_false(p["object"].contains("superquadric"));
  assert_string_equal(p["object"]["preset"].get<std::string>().c_str(), "tomato");
  // The fingertip section, as `fit fingertip` writes it.
  nlohmann::json t = material_document(base, "fingertip", "fingertip", fit_block(), make_elastic(0.9e6, 0.49), std::nullopt, "");
  const nlohmann::json cl = parse_document(kContactsAndLoads, "c.yaml");
  t["contacts"] = cl["contacts"];
  t["loads"] = cl["loads"];
  t["object"]["mu"] = 0.5;
  const EvalSetup s = read_eval_input(parse_document(to_yaml(t), "t.yaml"));
  SG_ASSERT_NEAR(s.fingertip.material.E_Pa, 0.9e6, 1e-6);
  SG_ASSERT_NEAR(s.fingertip.radius_m, 0.01, 0);
  try {
    material_document(nlohmann::json::array(), "object", "normal", fit_block(), std::nullopt, std::nullopt, "");
    fail_msg("non-mapping base accepted");
  } catch (const InputError& e) {
    assert_string_equal(e.field().c_str(), "--material");
  }
}

static void json_and_csv_helpers(void** /*state*/) {
  const nlohmann::json p = param_json(ParamEstimate{1.5, 0.1, 1.3, 1.7});
  SG_ASSERT_NEAR(p["ci"][1].get<double>(), 1.7, 0);
  assert_true(param_json(ParamEstimate{1.0, std::numeric_limits<double>::infinity(), 0, 2})["std_error"].is_null());
  Eigen::VectorXd a(2), b(2);
  a << 1, 2;
  b << 0.5, std::nan("");
  assert_string_equal(csv_text({"x", "y"}, {a, b}).c_str(), "x,y\n1,0.5\n2,\n");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(material_file_reads_as_eval_input),
      cmocka_unit_test(base_document_is_updated_not_replaced),
      cmocka_unit_test(json_and_csv_helpers),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

// Tests for mesh/mesh_object (the schema's `object: {mesh: ...}`) and mesh/mesh_file, through
// the real `softgrasp` binary: OBJ, ASCII STL and PLY files read in both units; the example
// plans on a generated mesh; a scan fitted by `softgrasp fit shape` is planned; bad meshes are
// rejected with exit 2 and a message naming the problem (empty, open, flipped, units missing,
// unknown or wrong).
#include "host/cli_run.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "softgrasp/mesh/mesh_file.hpp"
#include "softgrasp/mesh/mesh_object.hpp"
#include "softgrasp/mesh/test_shapes.hpp"

using namespace softgrasp;


// A 40 mm sphere mesh as OBJ text in the given unit scale (vertices / scale).
static std::string sphere_obj(double scale, int drop_triangle = -1, int flip_triangle = -1) {
  TriangleMesh m = icosphere(2);
  std::ostringstream s;
  for (const auto& v : m.vertices_m) s << "v " << 0.04 * v.x() / scale << " " << 0.04 * v.y() / scale << " " << 0.04 * v.z() / scale << "\n";
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    if (static_cast<int>(t) == drop_triangle) continue;
    auto f = m.triangles[t];
    if (static_cast<int>(t) == flip_triangle) std::swap(f[1], f[2]);
    s << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
  }
  return s.str();
}

static std::string sphere_stl() {
  const TriangleMesh m = icosphere(2);
  std::ostringstream s;
  s << "solid sphere\n";
  for (const auto& t : m.triangles) {
    s << " facet normal 0 0 0\n  outer loop\n";
    for (int v : t) {
      const Eigen::Vector3d p = 0.04 * m.vertices_m[static_cast<size_t>(v)];
      s << "   vertex " << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
    s << "  endloop\n endfacet\n";
  }
  s << "endsolid sphere\n";
  return s.str();
}

static std::string plan_file(const std::string& name, const std::string& mesh_fields) {
  return write_file(name, "object: {preset: apple, mesh: {" + mesh_fields + "}}\nk: 2\nloads:\n  - {wrench: [0, 0, -2, 0, 0, 0]}\n");
}

static void three_formats_and_two_units_read_alike(void** /*state*/) {
  write_file("sphere_mm.obj", sphere_obj(1e-3));
  write_file("sphere.stl", sphere_stl());
  write_ply(scratch() + "/sphere.ply", [] {
    TriangleMesh m = icosphere(2);
    for (auto& v : m.vertices_m) v *= 0.04;
    return m;
  }(), 1e-3);
  const auto a = load_mesh_surface(scratch() + "/sphere_mm.obj", "mm");
  const auto b = load_mesh_surface(scratch() + "/sphere.stl", "m");
  const auto c = load_mesh_surface(scratch() + "/sphere.ply", "mm");
  const int nv = static_cast<int>(icosphere(2).vertices_m.size());
  for (const auto& s : {a, b, c}) {
    assert_string_equal(s->kind(), "mesh");
    SG_ASSERT_REL(s->extent_m(), 0.04, 1e-5);
    assert_int_equal(static_cast<int>(s->triangles().vertices_m.size()), nv);  // STL welded back to shared vertices
  }
  SG_ASSERT_REL(a->volume_m3(), c->volume_m3(), 1e-5);
  SG_ASSERT_REL(a->volume_m3(), b->volume_m3(), 1e-5);
}

static void bad_meshes_exit_2_naming_the_problem(void** /*state*/) {
  struct Case { std::string file, text, fields, words; };
  const Case cases[] = {
      {"empty.obj", "", "file: empty.obj, units: m", "empty"},
      {"cloud.obj", "v 0 0 0\nv 0.01 0 0\nv 0 0.01 0\n", "file: cloud.obj, units: m", "no triangles"},
      {"open.obj", sphere_obj(1.0, 5), "file: open.obj, units: m", "open"},
      {"flipped.obj", sphere_obj(1.0, -1, 9), "file: flipped.obj, units: m", "inconsistent normals: triangle 9"},
      {"sphere_mm2.obj", sphere_obj(1e-3), "file: sphere_mm2.obj, units: m", "wrong units"},
      {"sphere_m.obj", sphere_obj(1.0), "file: sphere_m.obj", "units: missing"},
      {"sphere_m2.obj", sphere_obj(1.0), "file: sphere_m2.obj, units: inch", "unknown units 'inch'"},
      {"missing.obj", "", "file: does_not_exist.obj, units: m", "cannot open"},
  };
  for (const Case& c : cases) {
    write_file(c.file, c.text);
    const std::string plan = plan_file("plan_" + c.file + ".yaml", c.fields);
    const Run r = run("plan " + plan);
    SG_ASSERT_TRUE_MSG(r.code == 2, "%s: exit %d (%s)", c.file.c_str(), r.code, r.err.c_str());
    SG_ASSERT_TRUE_MSG(r.err.find(c.words) != std::string::npos, "%s: message '%s' lacks '%s'", c.file.c_str(), r.err.c_str(),
                       c.words.c_str());
    SG_ASSERT_TRUE_MSG(r.err.find("object.mesh") != std::string::npos, "%s: message '%s' names no field", c.file.c_str(), r.err.c_str());
    assert_true(r.out.empty());
  }
  // Surface coordinates do not exist on a mesh: eval says so at the contact.
  write_file("good.obj", sphere_obj(1.0));
  const std::string ev = write_file("eval_mesh.yaml",
                                    "object: {preset: apple, mesh: {file: good.obj, units: m}}\ncontacts:\n  - {surface: [0, 0]}\n"
                                    "loads:\n  - {wrench: [0, 0, -1, 0, 0, 0]}\n");
  const Run r = run("eval " + ev);
  assert_int_equal(r.code, 2);
  SG_ASSERT_TRUE_MSG(r.err.find("contacts[0].surface") != std::string::npos, "%s", r.err.c_str());
}

static void a_mesh_plan_round_trips_through_eval(void** /*state*/) {
  write_file("round.obj", sphere_obj(1.0));
  const std::string plan = write_file("plan_round.yaml",
                                      "object: {preset: apple, mesh: {file: round.obj, units: m}}\nk: 2\nmu: 0.5\n"
                                      "loads:\n  - {wrench: [0, 0, -2, 0, 0, 0]}\n");
  const Run r = run("plan " + plan + " --json --out " + scratch() + "/plan_round.json");
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  assert_true(j["found"].get<bool>());
  // One load W down, k point contacts on a sphere: t = W / (k sqrt(1 + mu^2)), reached below
  // the equator at atan(1/mu) from horizontal (test_planner), up to the mesh's chords.
  SG_ASSERT_REL(j["quality"].get<double>(), 2.0 / (2 * std::sqrt(1 + 0.25)), 0.01);
  assert_true(j["input"]["object"].contains("mesh"));
  assert_true(j["input"]["contacts"][0].contains("point_m"));
  const Run e = run("eval " + scratch() + "/plan_round.json --json");
  SG_ASSERT_TRUE_MSG(e.code == 0, "eval exit %d: %s", e.code, e.err.c_str());
  SG_ASSERT_REL(nlohmann::json::parse(e.out)["quality"].get<double>(), j["quality"].get<double>(), 1e-6);
}

static void the_example_plans_the_generated_pepper(void** /*state*/) {
  // The committed example objects are what the generator writes (no stale files).
  write_ply(scratch() + "/pepper_lobed.ply", lobed_pepper_mesh(), 1e-3);
  assert_true(slurp(scratch() + "/pepper_lobed.ply") == slurp(std::string(SOFTGRASP_EXAMPLES) + "/objects/pepper_lobed.ply"));
  write_ply(scratch() + "/apple_dimpled.ply", dimpled_apple_mesh(), 1e-3);
  assert_true(slurp(scratch() + "/apple_dimpled.ply") == slurp(std::string(SOFTGRASP_EXAMPLES) + "/objects/apple_dimpled.ply"));
  const Run r = run(std::string("plan ") + SOFTGRASP_EXAMPLES + "/plan_pepper_mesh.yaml --json");
  SG_ASSERT_TRUE_MSG(r.code == 0, "exit %d: %s", r.code, r.err.c_str());
  const nlohmann::json j = nlohmann::json::parse(r.out);
  assert_true(j["found"].get<bool>());
  // No contact within the example's stem zone (outward normal within 0.5 rad of +z).
  for (const auto& c : j["contacts"]) {
    const double nz = -c["push_dir"][2].get<double>();
    SG_ASSERT_TRUE_MSG(nz <= std::cos(0.5) + 1e-6, "contact normal z %g inside the stem zone", nz);
  }
}

static void a_fitted_scan_is_planned(void** /*state*/) {
  const std::string out = scratch() + "/pepper_fit.yaml";
  const Run f = run(std::string("fit shape ") + SOFTGRASP_EXAMPLES + "/objects/pepper_lobed.ply --units mm --like sweet_pepper --json --out " + out);
  SG_ASSERT_TRUE_MSG(f.code == 0, "exit %d: %s", f.code, f.err.c_str());
  const nlohmann::json doc = nlohmann::json::parse(f.out);
  // The lobes (7 %) and the shoulder are what a superquadric cannot follow: about a mm.
  const double rms = doc["object"]["fit"]["shape"]["rms_residual_m"].get<double>();
  SG_ASSERT_TRUE_MSG(rms > 0.2e-3 && rms < 3e-3, "rms residual %g m", rms);
  const nlohmann::json& sq = doc["object"]["superquadric"];
  SG_ASSERT_NEAR(sq["semi_axes_m"][2].get<double>(), 0.045 * 0.97, 0.004);  // the body's c, less the shoulder
  // The generated pepper has its stem at +z (mesh/test_shapes.hpp): the fitted frame keeps it there,
  // so a stem exclusion `axis: [0, 0, 1]` guards the stem (issue 18: it came out at -z).
  SG_ASSERT_TRUE_MSG(doc["object"]["fit"]["shape"]["axes"][2][2].get<double>() > 0.999, "z axis %s",
                     doc["object"]["fit"]["shape"]["axes"][2].dump().c_str());
  // --out x.yaml writes YAML (it wrote JSON), which plan reads; x.json writes JSON.
  const std::string yaml = slurp(out);
  SG_ASSERT_TRUE_MSG(yaml.find("object:\n") != std::string::npos && yaml.find("\"object\"") == std::string::npos, "%s", yaml.c_str());
  const std::string jout = scratch() + "/pepper_fit.json";
  assert_int_equal(run(std::string("fit shape ") + SOFTGRASP_EXAMPLES + "/objects/pepper_lobed.ply --units mm --out " + jout).code, 0);
  assert_true(nlohmann::json::parse(slurp(jout))["object"]["superquadric"].is_object());
  // --up reverses it; --units m on the millimetre scan is a 40 m pepper: exit 2 naming the slip.
  const Run down = run(std::string("fit shape ") + SOFTGRASP_EXAMPLES + "/objects/pepper_lobed.ply --units mm --up 0,0,-1 --json");
  SG_ASSERT_TRUE_MSG(nlohmann::json::parse(down.out)["object"]["fit"]["shape"]["axes"][2][2].get<double>() < -0.999, "%s",
                     down.out.c_str());
  const Run metres = run(std::string("fit shape ") + SOFTGRASP_EXAMPLES + "/objects/pepper_lobed.ply --units m");
  SG_ASSERT_TRUE_MSG(metres.code == 2 && metres.err.find("(the value in mm)") != std::string::npos, "exit %d: %s", metres.code,
                     metres.err.c_str());
  const Run p = run("plan " + out + " -k 3 --method exhaustive --nodes 60 --json");
  SG_ASSERT_TRUE_MSG(p.code == 0, "plan of the fitted object: exit %d: %s", p.code, p.err.c_str());
  // A point cloud (PLY, vertices only) fits too; units are required.
  std::ostringstream ply;
  const TriangleMesh cloud = superquadric_mesh(make_superquadric({0.04, 0.03, 0.05}, 1.0, 1.0), 3);
  ply << "ply\nformat ascii 1.0\nelement vertex " << cloud.vertices_m.size() << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (const auto& v : cloud.vertices_m) ply << v.x() << " " << v.y() << " " << v.z() << "\n";
  const std::string cp = write_file("cloud.ply", ply.str());
  const Run c = run("fit shape " + cp + " --units m --json");
  SG_ASSERT_TRUE_MSG(c.code == 0, "cloud: exit %d: %s", c.code, c.err.c_str());
  const nlohmann::json cj = nlohmann::json::parse(c.out)["object"];
  SG_ASSERT_TRUE_MSG(cj["fit"]["shape"]["rms_residual_m"].get<double>() < 1e-5, "%s", c.out.c_str());
  SG_ASSERT_REL(cj["superquadric"]["semi_axes_m"][2].get<double>(), 0.05, 1e-3);
  const Run u = run("fit shape " + cp);
  assert_int_equal(u.code, 2);
  SG_ASSERT_TRUE_MSG(u.err.find("--units") != std::string::npos, "%s", u.err.c_str());
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(three_formats_and_two_units_read_alike),
      cmocka_unit_test(bad_meshes_exit_2_naming_the_problem),
      cmocka_unit_test(a_mesh_plan_round_trips_through_eval),
      cmocka_unit_test(the_example_plans_the_generated_pepper),
      cmocka_unit_test(a_fitted_scan_is_planned),
  };
  const int rc = cmocka_run_group_tests_name("mesh/mesh_object", tests, nullptr, nullptr);
  std::system(("rm -rf " + scratch()).c_str());
  return rc;
}

#include "softgrasp/io/eval_input.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "softgrasp/common/error.hpp"
#include "softgrasp/contact/hertz.hpp"
#include "softgrasp/geometry/composite_surface.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/hand_input.hpp"
#include "softgrasp/io/json_reader.hpp"
#include "softgrasp/io/presets.hpp"
#include "softgrasp/mesh/mesh_object.hpp"

namespace softgrasp {
namespace {

// Wraps a library constructor's std::invalid_argument into an InputError at `field`.
template <typename F>
auto checked(const JsonReader& r, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
}

ElasticMaterial read_material(const JsonReader& r) {
  if (r.node().is_string() && r.node().get<std::string>() == "rigid") return rigid_material();
  r.expect_object({"E_Pa", "G_Pa", "nu"});
  const double nu = r.child("nu").number();
  if (r.has("E_Pa") && r.has("G_Pa")) r.fail("give E_Pa or G_Pa, not both");
  if (r.has("E_Pa")) {
    const JsonReader e = r.child("E_Pa");
    if (!(e.number() > 0)) e.fail("Young's modulus must be > 0 Pa (e.g. 2.0e6 for an apple)");
    return checked(r, [&] { return make_elastic(e.number(), nu); });
  }
  if (r.has("G_Pa")) {
    const JsonReader g = r.child("G_Pa");
    if (!(g.number() > 0)) g.fail("shear modulus must be > 0 Pa");
    return checked(r, [&] { return make_elastic_from_shear(g.number(), nu); });
  }
  r.fail("give E_Pa (Young's modulus) or G_Pa (shear modulus), with nu");
}

Superquadric read_superquadric(const JsonReader& sq) {
  sq.expect_object({"semi_axes_m", "exponents"});
  const JsonReader ax = sq.child("semi_axes_m");
  const Eigen::Vector3d axes = ax.vector(3);
  for (int i = 0; i < 3; ++i) if (!(axes[i] > 0)) ax.element(static_cast<size_t>(i)).fail("semi-axis must be > 0 m");
  Eigen::Vector2d ex(1.0, 1.0);
  if (sq.has("exponents")) ex = sq.child("exponents").vector(2);
  return checked(sq, [&] { return make_superquadric(axes, ex[0], ex[1]); });
}

// object.mesh: {file: NAME (relative to the document), units: m | mm} (mesh/mesh_object.hpp).
std::shared_ptr<const Surface> read_mesh(const JsonReader& m) {
  m.expect_object({"file", "units"});
  const std::string file = resolve_document_path(m.child("file").string());
  if (!m.has("units")) m.fail("units: missing: say what the file's numbers are, m or mm (scans rarely record it)");
  const JsonReader u = m.child("units");
  const std::string units = u.string();
  if (units != "m" && units != "mm") u.fail("unknown units '" + units + "' (expected m or mm)");
  try {
    return load_mesh_surface(file, units);
  } catch (const std::invalid_argument& e) {
    m.child("file").fail(file + ": " + e.what());
  }
}

// object.composite: [{name, superquadric: {...}, position_m: [x, y, z], exclude: bool}, ...]
// (geometry/composite_surface.hpp). The parts are moved so the union's centroid is the origin.
std::shared_ptr<const Surface> read_composite(const JsonReader& c) {
  const size_t n = c.array_size();
  if (n == 0) c.fail("empty: give at least one part {superquadric: {...}, position_m: [x, y, z]}");
  std::vector<CompositePart> parts;
  for (size_t i = 0; i < n; ++i) {
    const JsonReader e = c.element(i);
    e.expect_object({"name", "superquadric", "position_m", "exclude"});
    CompositePart p;
    if (e.has("name")) p.name = e.child("name").string();
    p.shape = read_superquadric(e.child("superquadric"));
    if (e.has("position_m")) p.centre_m = e.child("position_m").vector(3);
    if (e.has("exclude")) p.exclude = e.child("exclude").boolean();
    parts.push_back(p);
  }
  const auto first = checked(c, [&] { return CompositeSurface(parts); });
  if (first.centroid_m().norm() <= 1e-9 * first.extent_m()) return std::make_shared<CompositeSurface>(first);
  for (auto& p : parts) p.centre_m -= first.centroid_m();
  return std::make_shared<CompositeSurface>(parts);
}

ObjectSpec read_object(const JsonReader& r) {
  // `fit`: provenance and uncertainties written by `softgrasp fit` (README); not read here.
  r.expect_object({"preset", "superquadric", "mesh", "composite", "material", "mass_kg", "density_kg_m3", "mu", "damage",
                   "name", "fit"});
  ObjectSpec o;
  o.name = "custom";
  int shapes = 0;
  for (const char* k : {"superquadric", "mesh", "composite"}) shapes += r.has(k) ? 1 : 0;
  if (shapes > 1) r.fail("give one shape: superquadric, mesh or composite (a preset may come with a mesh or composite)");
  if (r.has("preset") && (r.has("mesh") || r.has("composite"))) {
    // A preset supplies material, mass, friction and damage; the scan supplies the shape.
    const JsonReader pr = r.child("preset");
    const ObjectPreset* p = find_object_preset(pr.string());
    if (!p) pr.fail("unknown preset '" + pr.string() + "' (`softgrasp presets` lists them)");
    o = grasp_object(*p);
  }
  if (r.has("mesh")) {
    o.surface = read_mesh(r.child("mesh"));
  } else if (r.has("composite")) {
    o.surface = read_composite(r.child("composite"));
  } else if (r.has("preset")) {
    if (r.has("superquadric")) r.fail("give preset or superquadric, not both");
    const JsonReader pr = r.child("preset");
    const ObjectPreset* p = find_object_preset(pr.string());
    if (!p) {
      std::string names;
      for (const auto& q : object_presets()) names += (names.empty() ? "" : ", ") + q.name;
      pr.fail("unknown preset '" + pr.string() + "' (known: " + names + "; `softgrasp presets` lists them)");
    }
    o = grasp_object(*p);
  } else if (r.has("superquadric")) {
    o.shape = read_superquadric(r.child("superquadric"));
  } else {
    r.fail("give preset: NAME, superquadric: {semi_axes_m: [a, b, c], exponents: [e1, e2]}, mesh: {file, units} or composite: [parts]");
  }
  if (r.has("name")) o.name = r.child("name").string();
  if (r.has("material")) o.material = read_material(r.child("material"));
  if (r.has("mass_kg") && r.has("density_kg_m3")) r.fail("give mass_kg or density_kg_m3, not both");
  if (r.has("mass_kg")) o.mass_kg = r.child("mass_kg").positive();
  if (r.has("density_kg_m3")) o.mass_kg = r.child("density_kg_m3").positive() * object_surface(o)->volume_m3();
  if (r.has("mu")) o.mu = r.child("mu").nonnegative();
  if (r.has("damage")) {
    const JsonReader d = r.child("damage");
    d.expect_object({"max_pressure_Pa", "max_normal_force_N"});
    o.damage = DamageLimit{};
    if (d.has("max_pressure_Pa")) o.damage.max_pressure_Pa = d.child("max_pressure_Pa").positive();
    if (d.has("max_normal_force_N")) o.damage.max_normal_force_N = d.child("max_normal_force_N").positive();
  }
  if (std::isfinite(o.damage.max_pressure_Pa) && !o.material)
    r.fail("damage.max_pressure_Pa needs the object's material (E_Pa or G_Pa, nu) to compute contact pressures");
  return o;
}

void read_fingertip(const JsonReader& r, Fingertip& tip, std::string& tip_name) {
  r.expect_object({"preset", "radius_m", "material", "fit"});  // fit: as in read_object
  if (r.has("preset")) {
    const JsonReader pr = r.child("preset");
    const FingertipPreset* p = find_fingertip_preset(pr.string());
    if (!p) {
      std::string names;
      for (const auto& q : fingertip_presets()) names += (names.empty() ? "" : ", ") + q.name;
      pr.fail("unknown fingertip preset '" + pr.string() + "' (known: " + names + ")");
    }
    tip = p->tip;
    tip_name = p->name;
  } else {
    tip_name = "custom";
  }
  if (r.has("radius_m")) tip.radius_m = r.child("radius_m").positive();
  if (r.has("material")) tip.material = read_material(r.child("material"));
}

GraspContact read_contact(const JsonReader& r, const EvalSetup& s, std::string& source) {
  r.expect_object({"point_m", "push_dir", "surface", "mu", "model", "preload_N"});
  double mu;
  if (r.has("mu")) {
    mu = r.child("mu").nonnegative();
  } else if (s.object && s.object->mu) {
    mu = *s.object->mu;
  } else {
    r.fail("mu: missing (no object.mu to default to): give the friction coefficient");
  }
  ContactModel model = ContactModel::kPoint;
  if (r.has("model")) {
    const std::string m = r.child("model").string();
    if (m == "soft") model = ContactModel::kSoft;
    else if (m != "point") r.child("model").fail("expected point or soft, got '" + m + "'");
  }
  if (r.has("surface")) {
    if (r.has("point_m") || r.has("push_dir")) r.fail("give surface: [u, v] or point_m and push_dir, not both");
    if (!s.object) r.fail("surface: [u, v] needs an object (object: {preset: ...} or superquadric)");
    if (!object_surface(*s.object)->superquadric())
      r.child("surface").fail(std::string("surface coordinates (eta, omega) exist only on a superquadric; on a ") +
                              object_surface(*s.object)->kind() + " give point_m and push_dir (or plan the contacts)");
    const Eigen::Vector2d uv = r.child("surface").vector(2);
    std::ostringstream m;
    m << "surface (" << uv[0] << ", " << uv[1] << ")";
    source = m.str();
    const SurfacePoint sp = surface_point(s.object->shape, uv[0], uv[1]);
    return checked(r, [&] { return make_surface_contact(*s.object, s.fingertip, sp, mu, model); });
  }
  const Eigen::Vector3d p = r.child("point_m").vector(3);
  const Eigen::Vector3d n = r.child("push_dir").unit3();
  source = "point";
  return checked(r, [&] { return make_point_contact(s.object ? &*s.object : nullptr, s.fingertip, p, n, mu, model); });
}

double object_mass(const std::optional<ObjectSpec>& object, const JsonReader& load) {
  if (load.has("mass_kg")) return load.child("mass_kg").positive();
  if (object && object->mass_kg) return *object->mass_kg;
  load.fail("needs a mass: give mass_kg here or object.mass_kg / object.density_kg_m3");
}

void read_loads(const JsonReader& r, const std::optional<ObjectSpec>& object, std::vector<LoadCase>& out) {
  const size_t n = r.array_size();
  if (n == 0) r.fail("empty: give at least one load");
  for (size_t i = 0; i < n; ++i) {
    const JsonReader l = r.element(i);
    if (!l.node().is_object()) l.fail("expected a mapping: {wrench: [...]} or {family: NAME, ...}");
    const std::string label = l.has("label") ? l.child("label").string() : "";
    if (l.has("wrench")) {
      l.expect_object({"wrench", "label"});
      const Eigen::VectorXd w = l.child("wrench").vector(6);
      out.push_back({label.empty() ? "wrench[" + std::to_string(i) + "]" : label, Vector6d(w)});
      continue;
    }
    if (!l.has("family")) l.fail("give wrench: [fx, fy, fz, tx, ty, tz] or family: gravity|acceleration|pull");
    const std::string fam = l.child("family").string();
    const std::string prefix = label.empty() ? "" : label + ":";
    if (fam == "gravity") {
      l.expect_object({"family", "label", "directions", "mass_kg", "g_m_s2"});
      const int dirs = l.has("directions") ? l.child("directions").integer(1, 100000) : 64;
      const double g = l.has("g_m_s2") ? l.child("g_m_s2").positive() : kStandardGravity_m_s2;
      for (auto& lc : gravity_loads(object_mass(object, l), g, dirs, Eigen::Vector3d::Zero())) {
        lc.label = prefix + lc.label;
        out.push_back(lc);
      }
    } else if (fam == "acceleration") {
      l.expect_object({"family", "label", "directions", "mass_kg", "linear_m_s2", "angular_rad_s2",
                       "with_gravity", "gravity_dir", "g_m_s2"});
      AccelerationFamily f;
      f.mass_kg = object_mass(object, l);
      f.linear_m_s2 = l.has("linear_m_s2") ? l.child("linear_m_s2").nonnegative() : 0.0;
      f.angular_rad_s2 = l.has("angular_rad_s2") ? l.child("angular_rad_s2").nonnegative() : 0.0;
      if (f.linear_m_s2 == 0 && f.angular_rad_s2 == 0) l.fail("give linear_m_s2 and/or angular_rad_s2 > 0");
      if (f.angular_rad_s2 > 0) {
        if (!object) l.fail("angular_rad_s2 needs the object's shape for its inertia");
        f.inertia_kg_m2 = object_surface(*object)->inertia_kg_m2(f.mass_kg);
      }
      f.n_directions = l.has("directions") ? l.child("directions").integer(1, 10000) : 26;
      f.with_gravity = l.has("with_gravity") ? l.child("with_gravity").boolean() : true;
      if (l.has("gravity_dir")) f.gravity_dir_B = l.child("gravity_dir").unit3();
      if (l.has("g_m_s2")) f.g_m_s2 = l.child("g_m_s2").positive();
      for (auto& lc : acceleration_loads(f)) {
        lc.label = prefix + lc.label;
        out.push_back(lc);
      }
    } else if (fam == "pull") {
      l.expect_object({"family", "label", "magnitude_N", "direction", "point_m"});
      const double F = l.child("magnitude_N").positive();
      const Eigen::Vector3d d = l.child("direction").unit3();
      const Eigen::Vector3d c = l.has("point_m") ? Eigen::Vector3d(l.child("point_m").vector(3)) : Eigen::Vector3d::Zero();
      out.push_back({label.empty() ? "pull[" + std::to_string(i) + "]" : label, wrench_of_force(F * d, c)});
    } else {
      l.child("family").fail("unknown load family '" + fam + "' (known: gravity, acceleration, pull)");
    }
  }
}

}  // namespace

ObjectSpec read_object_spec(const nlohmann::json& node, const std::string& path) {
  return read_object(JsonReader(node, path));
}

void read_fingertip_spec(const nlohmann::json& node, const std::string& path, Fingertip& tip, std::string& name) {
  read_fingertip(JsonReader(node, path), tip, name);
}

void read_load_list(const nlohmann::json& node, const std::string& path, const std::optional<ObjectSpec>& object,
                    std::vector<LoadCase>& out) {
  read_loads(JsonReader(node, path), object, out);
}

const char* to_string(Criterion c) { return c == Criterion::kLinf ? "linf" : "l2"; }

Criterion parse_criterion(const std::string& s, const std::string& field) {
  if (s == "linf") return Criterion::kLinf;
  if (s == "l2") return Criterion::kL2;
  if (s == "stiffness" || s == "preload")  // plan's objectives (plan_input.cpp takes them before this)
    throw InputError(field, "'" + s + "' chooses where the contacts go (softgrasp plan --criterion " + s +
                                "); eval judges a given grasp's forces by linf or l2 and reports its stiffness and preload "
                                "whatever the criterion");
  throw InputError(field, "expected linf or l2, got '" + s + "'");
}

EvalSetup read_eval_input(const nlohmann::json& doc, std::optional<Criterion> criterion_override) {
  const JsonReader root(doc, "");
  root.expect_object({"object", "fingertip", "contacts", "loads", "criterion", "hand", "safety"});
  EvalSetup s;
  if (root.has("object")) s.object = read_object(root.child("object"));
  const FingertipPreset* def = find_fingertip_preset(kDefaultFingertip);
  s.fingertip = def->tip;
  s.fingertip_name = def->name;
  if (root.has("fingertip")) read_fingertip(root.child("fingertip"), s.fingertip, s.fingertip_name);
  const JsonReader cs = root.child("contacts");
  const size_t k = cs.array_size();
  if (k == 0) cs.fail("empty: give at least one contact");
  for (size_t i = 0; i < k; ++i) {
    std::string src;
    s.model.contacts.push_back(read_contact(cs.element(i), s, src));
    s.contact_sources.push_back(src);
  }
  size_t with_preload = 0;
  for (size_t i = 0; i < k; ++i) with_preload += cs.element(i).has("preload_N") ? 1 : 0;
  if (with_preload != 0) {
    for (size_t i = 0; i < k; ++i) {
      const JsonReader c = cs.element(i);
      if (!c.has("preload_N")) c.fail("preload_N: missing (give every contact's setpoint, or none)");
      s.preload_N.push_back(c.child("preload_N").nonnegative());
    }
  }
  s.hand = hand_compliance_preset(kDefaultHandPreset);
  if (root.has("hand")) {
    s.hand = read_hand_spec(root.child("hand").node(), "hand", k);
    s.hand_given = true;
  }
  s.friction_safety = kDefaultFrictionSafety;
  if (root.has("safety")) s.friction_safety = read_friction_safety(root.child("safety").node(), "safety");
  read_loads(root.child("loads"), s.object, s.model.loads);
  s.model.criterion = Criterion::kLinf;
  if (root.has("criterion")) s.model.criterion = parse_criterion(root.child("criterion").string(), "criterion");
  if (criterion_override) s.model.criterion = *criterion_override;
  return s;
}

}  // namespace softgrasp

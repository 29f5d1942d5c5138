#include "softgrasp/io/plan_input.hpp"

#include <stdexcept>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/hand_input.hpp"
#include "softgrasp/io/json_reader.hpp"
#include "softgrasp/io/presets.hpp"

namespace softgrasp {

PlanMethod parse_plan_method(const std::string& s, const std::string& field) {
  if (s == "continuous") return PlanMethod::kContinuous;
  if (s == "exhaustive") return PlanMethod::kExhaustive;
  if (s == "fd") return PlanMethod::kFd;
  if (s == "stochastic") return PlanMethod::kStochastic;
  throw InputError(field, "expected continuous, exhaustive, fd or stochastic, got '" + s + "'");
}

void apply_plan_criterion(const std::string& c, const std::string& field, PlanSetup& s) {
  // stiffness: maximise the Lin-Burdick-Rimon quality among grasps that resist every load
  // (their forces, and so the preload, from the linf distribution). preload: one set of
  // setpoints for every load (preload_synthesis.hpp); its eq. 3.4 part is linf.
  if (c == "stiffness") {
    s.options.objective = PlanObjective::kStiffness;
  } else if (c == "preload") {
    s.options.objective = PlanObjective::kPreload;
    s.problem.criterion = Criterion::kLinf;
  } else {
    if (c != "linf" && c != "l2") throw InputError(field, "expected linf, l2, stiffness or preload, got '" + c + "'");
    s.options.objective = PlanObjective::kForce;
    s.problem.criterion = parse_criterion(c, field);
  }
}

void check_plan_objective(const PlanSetup& s, const std::string& field) {
  if (s.options.objective == PlanObjective::kPreload && !compliant_response_possible(s.problem))
    throw InputError(field, "preload plans what the compliant hand holds: give object.material (the object's E_Pa and nu) "
                            "so the contacts have a compliance");
}

std::vector<LoadCase> default_plan_loads(const GraspObject& object) {
  const double m = object.mass_kg.value_or(0.0);
  std::vector<LoadCase> loads = gravity_loads(m, kStandardGravity_m_s2, 26, Eigen::Vector3d::Zero());
  AccelerationFamily shake;
  shake.mass_kg = m;
  shake.linear_m_s2 = 3.0;
  shake.n_directions = 26;
  for (auto& l : acceleration_loads(shake)) {
    l.label = "shake:" + l.label;
    loads.push_back(l);
  }
  return loads;
}

namespace {

ExclusionZone read_zone(const JsonReader& r) {
  r.expect_object({"label", "axis", "half_angle_rad"});
  ExclusionZone z;
  if (r.has("label")) z.label = r.child("label").string();
  z.axis_B = r.child("axis").unit3();
  z.half_angle_rad = r.child("half_angle_rad").positive();
  if (z.half_angle_rad >= 3.14159265358979323846) r.child("half_angle_rad").fail("must be below pi rad");
  return z;
}

}  // namespace

PlanSetup read_plan_input(const nlohmann::json& doc) {
  const JsonReader root(doc, "");
  root.expect_object({"object", "fingertip", "k", "mu", "model", "criterion", "hand", "safety", "loads", "constraints",
                      "method", "nodes", "starts", "seed"});
  PlanSetup s;
  SynthesisProblem& p = s.problem;
  p.object = read_object_spec(root.child("object").node(), "object");
  const FingertipPreset* def = find_fingertip_preset(kDefaultFingertip);
  p.tip = def->tip;
  s.fingertip_name = def->name;
  if (root.has("fingertip")) read_fingertip_spec(root.child("fingertip").node(), "fingertip", p.tip, s.fingertip_name);
  p.k = root.has("k") ? root.child("k").integer(1, 8) : 3;
  if (root.has("mu")) p.mu = root.child("mu").nonnegative();
  else if (p.object.mu) p.mu = *p.object.mu;
  else root.fail("mu: missing (and the object gives none): give the friction coefficient");
  if (root.has("model")) {
    const std::string m = root.child("model").string();
    if (m == "soft") p.model = ContactModel::kSoft;
    else if (m != "point") root.child("model").fail("expected point or soft, got '" + m + "'");
  }
  if (root.has("criterion")) apply_plan_criterion(root.child("criterion").string(), "criterion", s);
  p.hand = hand_compliance_preset(kDefaultHandPreset);
  if (root.has("hand")) p.hand = read_hand_spec(root.child("hand").node(), "hand", static_cast<size_t>(p.k));
  p.friction_safety = kDefaultFrictionSafety;
  if (root.has("safety")) p.friction_safety = read_friction_safety(root.child("safety").node(), "safety");
  if (root.has("loads")) {
    read_load_list(root.child("loads").node(), "loads", std::optional<GraspObject>(p.object), p.loads);
  } else {
    if (!p.object.mass_kg) root.fail("loads: missing, and the default load set needs object.mass_kg");
    p.loads = default_plan_loads(p.object);
  }
  if (root.has("constraints")) {
    const JsonReader c = root.child("constraints");
    c.expect_object({"min_distance_m", "exclusions", "patches", "fixed"});
    if (c.has("min_distance_m")) p.min_distance_m = c.child("min_distance_m").nonnegative();
    if (c.has("exclusions")) {
      const JsonReader ex = c.child("exclusions");
      for (size_t i = 0; i < ex.array_size(); ++i) p.exclusions.push_back(read_zone(ex.element(i)));
    }
    if (c.has("patches")) {
      const JsonReader pa = c.child("patches");
      if (static_cast<int>(pa.array_size()) != p.k) pa.fail("give one entry per contact (k = " + std::to_string(p.k) + "), null for none");
      for (size_t i = 0; i < pa.array_size(); ++i) {
        const JsonReader e = pa.element(i);
        if (e.node().is_null()) { p.patches.emplace_back(); continue; }
        e.expect_object({"axis", "half_angle_rad"});
        FingerPatch f;
        f.axis_B = e.child("axis").unit3();
        f.half_angle_rad = e.child("half_angle_rad").positive();
        p.patches.emplace_back(f);
      }
    }
    if (c.has("fixed")) {
      const JsonReader fx = c.child("fixed");
      for (size_t i = 0; i < fx.array_size(); ++i) {
        const JsonReader e = fx.element(i);
        e.expect_object({"index", "surface", "point_m"});
        FixedContact f;
        f.index = e.child("index").integer(0, p.k - 1);
        if (e.has("point_m")) {
          if (e.has("surface")) e.fail("give surface: [eta, omega] or point_m: [x, y, z], not both");
          f.point_B_m = Eigen::Vector3d(e.child("point_m").vector(3));
        } else {
          if (!object_surface(p.object)->superquadric())
            e.child("surface").fail(std::string("surface coordinates exist only on a superquadric; give point_m on a ") +
                                    object_surface(p.object)->kind());
          f.uv_rad = e.child("surface").vector(2);
        }
        for (const auto& g : p.fixed) if (g.index == f.index) e.child("index").fail("contact " + std::to_string(f.index) + " is fixed twice");
        p.fixed.push_back(f);
      }
    }
  }
  if (root.has("method")) s.options.method = parse_plan_method(root.child("method").string(), "method");
  if (root.has("nodes")) s.options.exhaustive_nodes = root.child("nodes").integer(4, 100000);
  if (root.has("starts")) s.options.starts = root.child("starts").integer(1, 64);
  if (root.has("seed")) s.options.stochastic.seed = static_cast<std::uint64_t>(root.child("seed").integer(0, 2147483647));
  try {
    check_synthesis_problem(p);
  } catch (const std::invalid_argument& e) {
    throw InputError("", e.what());
  }
  check_plan_objective(s, "criterion");
  return s;
}

void apply_plan_overrides(const PlanOverrides& o, PlanSetup& setup) {
  const bool cli = o.names == PlanOverrides::Names::kCli;
  auto name = [cli](const std::string& word) { return cli ? (word == "k" ? "-k" : "--" + word) : word; };
  if (!o.method.empty()) setup.options.method = parse_plan_method(o.method, name("method"));
  if (!o.criterion.empty()) {
    apply_plan_criterion(o.criterion, name("criterion"), setup);
    check_plan_objective(setup, name("criterion"));
  }
  // A given option is used or refused, never ignored (issue 18: --starts 0 ran the default 6).
  const bool exhaustive = setup.options.method == PlanMethod::kExhaustive;
  if (o.nodes) {
    if (*o.nodes < 1) throw InputError(name("nodes"), "must be >= 1, got " + std::to_string(*o.nodes));
    if (!exhaustive) throw InputError(name("nodes"), "applies to " + name("method") + " exhaustive (the local methods choose their own coarse nodes)");
    setup.options.exhaustive_nodes = *o.nodes;
  }
  if (o.starts) {
    if (*o.starts < 1) throw InputError(name("starts"), "must be >= 1, got " + std::to_string(*o.starts));
    if (exhaustive) throw InputError(name("starts"), "applies to " + name("method") + " continuous, fd or stochastic (exhaustive has no starts)");
    setup.options.starts = *o.starts;
  }
  if (o.k && *o.k < 1) throw InputError(name("k"), "must be >= 1, got " + std::to_string(*o.k));
  if (o.seed) {
    if (*o.seed < 0) throw InputError(name("seed"), "must be >= 0, got " + std::to_string(*o.seed));
    setup.options.stochastic.seed = static_cast<std::uint64_t>(*o.seed);
  }
  if (o.k) {
    if (!setup.problem.patches.empty() || !setup.problem.fixed.empty())
      throw InputError(name("k"), "cannot change k of a file that lists patches or fixed contacts");
    setup.problem.k = *o.k;
    if (setup.problem.hand.fingers.size() != 1 && static_cast<int>(setup.problem.hand.fingers.size()) != *o.k)
      throw InputError(name("k"), "the file's hand lists " + std::to_string(setup.problem.hand.fingers.size()) +
                                      " fingers: give as many contacts, or one finger entry for all");
  }
}

}  // namespace softgrasp

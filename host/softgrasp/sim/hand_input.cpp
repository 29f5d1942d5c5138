#include "softgrasp/sim/hand_input.hpp"

#include <cmath>
#include <stdexcept>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/json_reader.hpp"
#include "softgrasp/io/presets.hpp"
#include "softgrasp/sim/hand_presets.hpp"

namespace softgrasp {
namespace {

using nlohmann::json;

Eigen::Isometry3d read_pose(const JsonReader& r) {
  r.expect_object({"position_m", "rpy_rad"});
  const Eigen::Vector3d p = r.has("position_m") ? Eigen::Vector3d(r.child("position_m").vector(3)) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d rpy = r.has("rpy_rad") ? Eigen::Vector3d(r.child("rpy_rad").vector(3)) : Eigen::Vector3d::Zero();
  return make_pose(p, rpy);
}

ElasticMaterial read_material(const JsonReader& r) {
  if (r.node().is_string()) {
    const std::string name = r.string();
    if (const FingertipPreset* p = find_fingertip_preset(name)) return p->tip.material;
    std::string list;
    for (const FingertipPreset& p : fingertip_presets()) list += (list.empty() ? "" : ", ") + p.name;
    r.fail("unknown fingertip material '" + name + "' (known: " + list + "; or give {E_Pa, nu} or {G_Pa, nu})");
  }
  r.expect_object({"E_Pa", "G_Pa", "nu"});
  if (r.has("E_Pa") == r.has("G_Pa")) r.fail("give exactly one of E_Pa and G_Pa, with nu");
  const double nu = r.child("nu").number();
  try {
    return r.has("E_Pa") ? make_elastic(r.child("E_Pa").positive(), nu) : make_elastic_from_shear(r.child("G_Pa").positive(), nu);
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
}

JointType read_type(const JsonReader& r) {
  const std::string t = r.string();
  if (t == "revolute") return JointType::kRevolute;
  if (t == "prismatic") return JointType::kPrismatic;
  r.fail("unknown joint type '" + t + "' (expected revolute or prismatic)");
}

Eigen::Matrix3d read_inertia(const JsonReader& r) {
  const Eigen::VectorXd v = r.vector(6);  // ixx, iyy, izz, ixy, ixz, iyz (tensor entries, as URDF)
  Eigen::Matrix3d I;
  I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  return I;
}

JointModel read_joint(const JsonReader& r) {
  r.expect_object({"name", "type", "origin", "axis", "limits", "damping", "armature", "mass_kg", "com_m", "inertia_kg_m2", "home"});
  JointModel j;
  j.name = r.child("name").string();
  j.type = read_type(r.child("type"));
  j.X_parent_joint = r.has("origin") ? read_pose(r.child("origin")) : Eigen::Isometry3d::Identity();
  j.axis = r.child("axis").unit3();
  const JsonReader lim = r.child("limits");
  const Eigen::VectorXd l = lim.vector(2);
  if (l[0] > l[1]) lim.fail("min " + std::to_string(l[0]) + " > max " + std::to_string(l[1]) + " (give [min, max])");
  j.q_min = l[0];
  j.q_max = l[1];
  j.damping = r.has("damping") ? r.child("damping").nonnegative() : 0.0;
  j.armature = r.has("armature") ? r.child("armature").nonnegative() : 0.0;
  j.mass_kg = r.child("mass_kg").positive();
  j.com_m = r.has("com_m") ? Eigen::Vector3d(r.child("com_m").vector(3)) : Eigen::Vector3d::Zero();
  j.inertia_kg_m2 = read_inertia(r.child("inertia_kg_m2"));
  j.q_home = r.has("home") ? r.child("home").number() : 0.0;
  return j;
}

FingertipModel read_tip(const JsonReader& r) {
  r.expect_object({"center_m", "radius_m", "material"});
  FingertipModel t;
  t.center_m = r.child("center_m").vector(3);
  t.radius_m = r.child("radius_m").positive();
  t.material = r.has("material") ? read_material(r.child("material"))
                                 : find_fingertip_preset(kDefaultFingertip)->tip.material;
  return t;
}

FingerModel read_finger(const JsonReader& r) {
  r.expect_object({"name", "base", "joints", "tip"});
  FingerModel f;
  f.name = r.child("name").string();
  f.X_world_base = r.has("base") ? read_pose(r.child("base")) : Eigen::Isometry3d::Identity();
  const JsonReader joints = r.child("joints");
  const size_t n = joints.array_size();
  if (n == 0) joints.fail("a finger needs at least one joint");
  for (size_t k = 0; k < n; ++k) f.joints.push_back(read_joint(joints.element(k)));
  f.tip = read_tip(r.child("tip"));
  return f;
}

/// Override `over` onto `base`: mappings merge key by key, lists of mappings element by
/// element (extra elements appended), anything else is replaced.
json merge(const json& base, const json& over) {
  if (base.is_object() && over.is_object()) {
    json out = base;
    for (auto it = over.begin(); it != over.end(); ++it)
      out[it.key()] = out.contains(it.key()) ? merge(out[it.key()], it.value()) : it.value();
    return out;
  }
  auto all_objects = [](const json& a) {
    for (const json& e : a)
      if (!e.is_object()) return false;
    return true;
  };
  if (base.is_array() && over.is_array() && all_objects(base) && all_objects(over)) {
    json out = base;
    for (size_t i = 0; i < over.size(); ++i) {
      if (i < out.size())
        out[i] = merge(out[i], over[i]);
      else
        out.push_back(over[i]);
    }
    return out;
  }
  return over;
}

json pose_json(const Eigen::Isometry3d& X) {
  const Eigen::Vector3d p = X.translation(), rpy = rpy_from_rotation(X.linear());
  return json{{"position_m", {p[0], p[1], p[2]}}, {"rpy_rad", {rpy[0], rpy[1], rpy[2]}}};
}

json vec_json(const Eigen::Vector3d& v) { return json::array({v[0], v[1], v[2]}); }

json material_json(const ElasticMaterial& m) {
  if (m.rigid()) return "rigid";
  for (const FingertipPreset& p : fingertip_presets())
    if (p.tip.material.E_Pa == m.E_Pa && p.tip.material.nu == m.nu) return p.name;
  return json{{"E_Pa", m.E_Pa}, {"nu", m.nu}};
}

}  // namespace

HandModel read_hand(const nlohmann::json& doc) {
  const JsonReader top(doc, "");
  if (!doc.is_object()) top.fail("a hand description is a mapping with a `hand:` field");
  const JsonReader r = top.child("hand");
  if (r.node().is_string()) {  // `hand: NAME` = the preset as is
    try {
      return hand_preset(r.string());
    } catch (const InputError& e) {
      throw InputError("hand", e.what() + std::string(e.what()).find(": ") + 2);
    }
  }
  r.expect_object({"name", "preset", "fingers"});
  json effective = r.node();
  if (r.has("preset")) {
    const HandModel base = hand_preset(r.child("preset").string());
    effective = merge(write_hand(base).at("hand"), r.node());
    effective.erase("preset");
  }
  const JsonReader e(effective, "hand");
  HandModel h;
  h.name = e.has("name") ? e.child("name").string() : "custom";
  const JsonReader fingers = e.child("fingers");
  const size_t n = fingers.array_size();
  if (n == 0) fingers.fail("a hand needs at least one finger");
  for (size_t i = 0; i < n; ++i) h.fingers.push_back(read_finger(fingers.element(i)));
  validate(h, "hand.");
  return h;
}

HandModel load_hand(const std::string& path) { return read_hand(load_document(path)); }

nlohmann::json write_hand(const HandModel& hand) {
  json fingers = json::array();
  for (const FingerModel& f : hand.fingers) {
    json joints = json::array();
    for (const JointModel& j : f.joints) {
      const Eigen::Matrix3d& I = j.inertia_kg_m2;
      joints.push_back(json{{"name", j.name},
                            {"type", joint_type_name(j.type)},
                            {"origin", pose_json(j.X_parent_joint)},
                            {"axis", vec_json(j.axis)},
                            {"limits", {j.q_min, j.q_max}},
                            {"damping", j.damping},
                            {"armature", j.armature},
                            {"mass_kg", j.mass_kg},
                            {"com_m", vec_json(j.com_m)},
                            {"inertia_kg_m2", {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)}},
                            {"home", j.q_home}});
    }
    fingers.push_back(json{{"name", f.name},
                           {"base", pose_json(f.X_world_base)},
                           {"joints", joints},
                           {"tip", {{"center_m", vec_json(f.tip.center_m)},
                                    {"radius_m", f.tip.radius_m},
                                    {"material", material_json(f.tip.material)}}}});
  }
  return json{{"hand", {{"name", hand.name}, {"fingers", fingers}}}};
}

}  // namespace softgrasp

#include "corpus/synthesis_corpus.hpp"

#include "softgrasp/io/document.hpp"
#include "softgrasp/io/plan_input.hpp"
#include "softgrasp/io/presets.hpp"

namespace softgrasp {
namespace {

SynthesisProblem preset_problem(const char* preset, int k, int directions, ContactModel model) {
  const ObjectPreset* o = find_object_preset(preset);
  SynthesisProblem p;
  p.object = grasp_object(*o);
  p.tip = find_fingertip_preset("dragon_skin_30")->tip;
  p.mu = o->mu;
  p.k = k;
  p.model = model;
  p.loads = gravity_loads(o->mass_kg, kStandardGravity_m_s2, directions, Eigen::Vector3d::Zero());
  return p;
}

// Exhaustive reference nodes per k: C(n, k) subsets stay within a few seconds on one core.
int reference_nodes(int k) {
  switch (k) {
    case 2: return 600;
    case 3: return 200;
    case 4: return 60;
    default: return 30;
  }
}

SynthesisCase make_case(std::string name, std::string description, SynthesisProblem p) {
  SynthesisCase c;
  c.name = std::move(name);
  c.description = std::move(description);
  c.exhaustive_nodes = reference_nodes(p.k);
  c.problem = std::move(p);
  return c;
}

SynthesisProblem file_problem(const std::string& path) { return read_plan_input(load_document(path)).problem; }

}  // namespace

std::vector<SynthesisCase> synthesis_corpus(const std::string& examples_dir) {
  std::vector<SynthesisCase> v;
  {
    // The proposal's 26-direction ellipsoid: no material (no damage limit, no stiffness test).
    SynthesisProblem p;
    p.object.shape = make_superquadric({0.040, 0.040, 0.038}, 1.0, 1.0);
    p.object.mass_kg = 0.23;
    p.tip.radius_m = 0.0125;
    p.mu = 0.5;
    p.k = 3;
    p.loads = gravity_loads(0.23, kStandardGravity_m_s2, 26, Eigen::Vector3d::Zero());
    v.push_back(make_case("ellipsoid26", "40/40/38 mm ellipsoid, 0.23 kg, mu 0.5, k 3 point, 26 loads", p));
  }
  v.push_back(make_case("apple_k2_soft", "apple, k 2 soft, 26 loads", preset_problem("apple", 2, 26, ContactModel::kSoft)));
  v.push_back(make_case("apple_k3_26", "apple, k 3 point, 26 loads", preset_problem("apple", 3, 26, ContactModel::kPoint)));
  v.push_back(make_case("apple_k3_104", "apple, k 3 point, 104 loads", preset_problem("apple", 3, 104, ContactModel::kPoint)));
  v.push_back(make_case("apple_k3_416", "apple, k 3 point, 416 loads", preset_problem("apple", 3, 416, ContactModel::kPoint)));
  {
    SynthesisProblem p = preset_problem("apple", 3, 26, ContactModel::kPoint);
    // Unconstrained, the closest two contacts are 65.6 mm apart; three contacts on the 40 mm
    // equator can be 69.3 mm apart at most: 67 mm binds and leaves a narrow feasible set.
    p.min_distance_m = 0.067;
    v.push_back(make_case("apple_k3_dmin", "apple, k 3 point, 26 loads, min distance 67 mm (binding)", p));
  }
  {
    SynthesisProblem p = preset_problem("apple", 4, 26, ContactModel::kPoint);
    // Unconstrained, the contacts sit at latitudes +-35..50 degrees; caps of 0.9 rad about the
    // stem and calyx keep every normal within 38.4 degrees of the equator: they bind.
    p.min_distance_m = 0.025;
    p.exclusions.push_back({"stem", Eigen::Vector3d(0, 0, 1), 0.9});
    p.exclusions.push_back({"calyx", Eigen::Vector3d(0, 0, -1), 0.9});
    v.push_back(make_case("apple_k4_excl", "apple, k 4 point, 26 loads, stem/calyx caps of 0.9 rad (binding), min distance 25 mm", p));
  }
  v.push_back(make_case("apple_k5", "apple, k 5 point, 26 loads", preset_problem("apple", 5, 26, ContactModel::kPoint)));
  v.push_back(make_case("tomato_k4", "tomato (40/40/33 mm, mu 0.18), k 4 point, 26 loads", preset_problem("tomato", 4, 26, ContactModel::kPoint)));
  v.push_back(make_case("pepper_sq_soft", "sweet pepper superquadric, k 3 soft, 26 loads", preset_problem("sweet_pepper", 3, 26, ContactModel::kSoft)));
  v.push_back(make_case("pepper_mesh", "examples/plan_pepper_mesh.yaml (5120 triangles), k 3, 26 loads", file_problem(examples_dir + "/plan_pepper_mesh.yaml")));
  v.push_back(make_case("pepper_composite", "examples/plan_pepper_composite.yaml (body + peduncle), k 3, 27 loads",
                        file_problem(examples_dir + "/plan_pepper_composite.yaml")));
  return v;
}

}  // namespace softgrasp

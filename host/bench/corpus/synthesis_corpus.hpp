#pragma once
// The synthesis benchmark corpus (issue 16): grasp synthesis problems that span what the search
// methods of `softgrasp plan` meet - k = 2..5 contacts; 26, 104 and 416 loads (the weight in
// gravity_loads' Fibonacci directions); point and soft contacts; a binding minimum distance and
// binding exclusion zones; superquadric presets (apple, tomato, sweet pepper), the proposal's
// 26-direction ellipsoid, the pepper as a triangle mesh and as a composite (body + peduncle).
// Shared by the benchmarks that compare methods (bench_synthesis_methods) so a new benchmark
// measures on the same cases.

#include <string>
#include <vector>

#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

struct SynthesisCase {
  std::string name;               ///< short key (one table row)
  std::string description;        ///< what it exercises
  SynthesisProblem problem;
  int exhaustive_nodes = 400;     ///< the exhaustive reference's n, chosen per k to keep its run to seconds
};

/// The corpus. examples_dir holds plan_pepper_mesh.yaml and plan_pepper_composite.yaml (and
/// the mesh they name). Throws what read_plan_input throws when they are missing or bad.
std::vector<SynthesisCase> synthesis_corpus(const std::string& examples_dir);

}  // namespace softgrasp

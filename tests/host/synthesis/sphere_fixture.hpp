#pragma once
// Shared fixture of the local search methods' suites (test_fd_descent, test_stochastic_search):
// a sphere without material (no damage limit, no stiffness test), k point contacts, one
// downward load W, and a feasible start that is not the optimum.
#include <cmath>
#include <vector>

#include "softgrasp/grasp/force_solver.hpp"
#include "softgrasp/geometry/surface_chart.hpp"
#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace sphere_fixture {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kR = 0.04, kW = 2.0, kMu = 0.5;  // sphere radius [m], weight [N], friction

inline softgrasp::SynthesisProblem sphere_problem(int k) {
  softgrasp::SynthesisProblem p;
  p.object.shape = softgrasp::make_superquadric({kR, kR, kR}, 1.0, 1.0);
  p.mu = kMu;
  p.k = k;
  p.loads.push_back({"down", (softgrasp::Vector6d() << 0, 0, -kW, 0, 0, 0).finished()});
  return p;
}

inline std::vector<softgrasp::SurfacePoint> points_at(const softgrasp::Superquadric& sq, const std::vector<Eigen::Vector3d>& dirs) {
  std::vector<softgrasp::SurfacePoint> v;
  for (const auto& d : dirs) v.push_back(softgrasp::chart_point(sq, softgrasp::make_chart(d), 0, 0).sp);
  return v;
}

/// Three contacts at azimuths 0, 110 and 250 degrees (not the optimum's 120 apart), at the
/// given heights of their directions (z components).
inline std::vector<softgrasp::SurfacePoint> perturbed_start(const softgrasp::Superquadric& sq, const double (&z)[3]) {
  const double az[3] = {0, 110 * kPi / 180, 250 * kPi / 180};
  std::vector<Eigen::Vector3d> dirs;
  for (int i = 0; i < 3; ++i) dirs.emplace_back(std::cos(az[i]), std::sin(az[i]), z[i]);
  return points_at(sq, dirs);
}

/// Below-equator heights: feasible, unsymmetric.
inline std::vector<softgrasp::SurfacePoint> perturbed_start(const softgrasp::Superquadric& sq) {
  return perturbed_start(sq, {-0.1, -0.35, 0.05});
}

/// The three-contact problem, a workspace and the default perturbed start, bound in one line:
/// `ThreeOnASphere f; auto& [p, ws, start] = f;` (a test may add constraints to p).
struct ThreeOnASphere {
  softgrasp::SynthesisProblem p = sphere_problem(3);
  softgrasp::ForceSolverWorkspace ws{3};
  std::vector<softgrasp::SurfacePoint> start = perturbed_start(p.object.shape);
};

}  // namespace sphere_fixture

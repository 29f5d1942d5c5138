#pragma once
// Surface discretisation for the exhaustive grasp search (proposal section 3.4.1: "an object,
// whose perimeter/surface is discretised by n nods mash, and is grasped by k fingers").
//
// Near-uniform by surface area, not by parameter: a dense candidate set (M >> n points: the
// Fibonacci directions of loads.hpp, radially projected onto the surface,
//   p(d) = d * F(d)^(-e1/2)     (F is homogeneous of degree 2/e1, so F(p(d)) = 1)
// ) followed by farthest-point selection (Gonzalez 1985): each new node is the candidate
// farthest (Euclidean) from the nodes chosen so far. Radial projection alone crowds points
// where the surface is near the centre (an elongated ellipsoid's waist, a box's face centres);
// farthest-point selection removes that bias down to the candidate spacing (~n/M of the node
// spacing squared), and guarantees: every node's nearest neighbour is >= r_n (the selection
// radius at the last step) and every candidate is within r_n of a node, so nearest-neighbour
// distances lie in [r_n, ~2 r_n]. The node order is the selection order, so the first m nodes
// are themselves a near-uniform m-node sampling (used to seed the search's incumbent).
//
// Symmetric variant. Every superquadric is invariant under the 8 sign changes
//   g = (s_x, s_y, s_z), s in {+1, -1}   (code g: bit 0 flips x, bit 1 y, bit 2 z)
// (the reflections x -> -x, y -> -y, z -> -z and their products: the rotations by pi about
// the axes and the point reflection). Candidates are generated in the fundamental domain
// x, y, z >= 0 (folded Fibonacci directions, plus dense arcs on the three coordinate planes
// and the three axis points, so that nodes can sit exactly on a mirror), and the selection
// adds whole orbits {g p}. A candidate's score is min(distance to the chosen nodes, distance
// to its own other images = 2 min over its nonzero coordinates), so a point close to a mirror
// loses to the point on the mirror. The node set is then exactly invariant (images are built
// by flipping signs of the representative's position, normal and tangents), and image[i][g]
// records the node index of g(p_i). Node count: the first count >= n (orbits have 1..8 nodes).

#include <Eigen/Core>
#include <array>
#include <vector>

#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/geometry/surface.hpp"
#include "softgrasp/grasp/force_problem.hpp"

namespace softgrasp {

inline constexpr int kReflectionCount = 8;

/// Sign vector of reflection code g in 0..7 (bit 0: x, bit 1: y, bit 2: z).
Eigen::Vector3d reflection_signs(int g);

/// A wrench under reflection g: F -> S F, T -> det(S) S T (torque is a pseudovector).
Vector6d reflect_wrench(int g, const Vector6d& w);

struct SurfaceNodes {
  std::vector<SurfacePoint> points;
  bool symmetric = false;
  /// Symmetric only: image[i][g] = index of the node at S_g p_i (image[i][0] = i).
  std::vector<std::array<int, kReflectionCount>> image;
  /// Symmetric only: start index of each orbit (orbits are contiguous, representative first,
  /// the representative in x, y, z >= 0); plus one past the end.
  std::vector<int> orbit_start;
};

struct SamplingOptions {
  int candidates_per_node = 64;  ///< dense candidate count M = max(min_candidates, this * n)
  int min_candidates = 40000;
};

/// n near-uniform nodes (n >= 1). symmetric: see the header comment (count may exceed n by
/// up to 7). Throws std::invalid_argument for n < 1.
SurfaceNodes sample_surface(const Superquadric& sq, int n, bool symmetric, const SamplingOptions& options = {});

/// The same for any surface: a superquadric as above; any other kind (mesh, composite) by
/// farthest-point selection among its candidates (Surface::candidates), never symmetric (a scan
/// is not exactly symmetric). At most the candidate count of nodes.
SurfaceNodes sample_surface(const Surface& surface, int n, bool symmetric, const SamplingOptions& options = {});

/// Nearest-neighbour distance of every node [m] (O(n^2); for tests and reports).
std::vector<double> nearest_neighbour_distances_m(const SurfaceNodes& nodes);

}  // namespace softgrasp

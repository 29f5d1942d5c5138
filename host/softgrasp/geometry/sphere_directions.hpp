// Near-uniform directions on the unit sphere: the directions of the load families (gravity in
// any orientation, shaking: grasp/loads.hpp) and the surface samples of geometry/surface.cpp.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace softgrasp {

/// n near-uniform unit directions: the Fibonacci (golden-angle) lattice on the sphere
/// (Gonzalez 2010, "Measurement of areas on a sphere using Fibonacci and latitude-longitude
/// lattices"). n = 1 gives -z (straight down); n = 2 gives -z and +z; n >= 1 required.
std::vector<Eigen::Vector3d> sphere_directions(int n);

}  // namespace softgrasp

#pragma once
// Meshes the project makes itself (no downloads): meshed superquadrics for the convergence
// tests, and two realistic produce surfaces for tests and the example
// (examples/objects/pepper_lobed.ply, apple_dimpled.ply, written by `softgrasp-shapes`).
//
// Every shape is a radial function over the sphere, r(d) d for unit directions d, sampled on a
// subdivided icosahedron (Loop-style 1:4 splits projected to the sphere, 20 4^s triangles):
// star-shaped about the origin by construction, closed, outward-oriented, near-uniform.
//
//   lobed pepper (Capsicum annuum, blocky type; proposal 2.4 cites its multi-level superquadric
//     decomposition): a squarish body r0 = superquadric (a = b = 0.040, c = 0.045, e1 = 0.8,
//     e2 = 0.6, the `sweet_pepper` preset) times (1 + 0.07 cos(4 omega) w(eta)), four lobes whose
//     depth fades towards the poles (w = cos^2 eta), and a shoulder depression around the stem,
//     1 - 0.12 exp(-(theta / 0.45)^2) with theta the angle from +z.
//   dimpled apple: an oblate sphere (0.040, 0.040, 0.036) with a stem cavity and a calyx basin,
//     1 - 0.18 exp(-(theta / 0.40)^2) - 0.08 exp(-((pi - theta) / 0.35)^2).

#include <functional>

#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/mesh/triangle_mesh.hpp"

namespace softgrasp {

/// The unit sphere as a subdivided icosahedron (s = 0: 20 triangles; each step x4).
TriangleMesh icosphere(int subdivisions);

/// Radial mesh r(d) d over icosphere(subdivisions); r [m] must be positive.
TriangleMesh radial_mesh(const std::function<double(const Eigen::Vector3d&)>& r_m, int subdivisions);

/// The superquadric's surface through the icosphere's directions (radial projection).
TriangleMesh superquadric_mesh(const Superquadric& sq, int subdivisions);

/// The two produce surfaces of the header comment (object frame: z up, the stem at +z).
TriangleMesh lobed_pepper_mesh(int subdivisions = 4);
TriangleMesh dimpled_apple_mesh(int subdivisions = 4);

}  // namespace softgrasp

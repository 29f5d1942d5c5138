#include "softgrasp/mesh/triangle_mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace softgrasp {
namespace {

std::string vec_str(const Eigen::Vector3d& v) {
  char b[96];
  std::snprintf(b, sizeof b, "(%.4g, %.4g, %.4g)", v.x(), v.y(), v.z());
  return b;
}

}  // namespace

TriangleMesh weld_vertices(const TriangleMesh& mesh) {
  std::map<std::array<double, 3>, int> index;
  std::vector<int> remap(mesh.vertices_m.size(), -1);
  TriangleMesh out;
  std::vector<char> used(mesh.vertices_m.size(), 0);
  for (const auto& t : mesh.triangles)
    for (int v : t)
      if (v >= 0 && static_cast<size_t>(v) < used.size()) used[static_cast<size_t>(v)] = 1;
  for (size_t i = 0; i < mesh.vertices_m.size(); ++i) {
    if (!used[i]) continue;
    const Eigen::Vector3d& p = mesh.vertices_m[i];
    const std::array<double, 3> key{p.x(), p.y(), p.z()};
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, static_cast<int>(out.vertices_m.size())).first;
      out.vertices_m.push_back(p);
    }
    remap[i] = it->second;
  }
  for (const auto& t : mesh.triangles) {
    std::array<int, 3> r{};
    for (int c = 0; c < 3; ++c) {
      const int v = t[static_cast<size_t>(c)];
      r[static_cast<size_t>(c)] = (v >= 0 && static_cast<size_t>(v) < remap.size()) ? remap[static_cast<size_t>(v)] : -1;
    }
    out.triangles.push_back(r);
  }
  return out;
}

Eigen::Vector3d triangle_normal(const TriangleMesh& m, int t) {
  const auto& f = m.triangles[static_cast<size_t>(t)];
  const Eigen::Vector3d& a = m.vertices_m[static_cast<size_t>(f[0])];
  const Eigen::Vector3d& b = m.vertices_m[static_cast<size_t>(f[1])];
  const Eigen::Vector3d& c = m.vertices_m[static_cast<size_t>(f[2])];
  return (b - a).cross(c - a).normalized();
}

double triangle_area_m2(const TriangleMesh& m, int t) {
  const auto& f = m.triangles[static_cast<size_t>(t)];
  const Eigen::Vector3d& a = m.vertices_m[static_cast<size_t>(f[0])];
  const Eigen::Vector3d& b = m.vertices_m[static_cast<size_t>(f[1])];
  const Eigen::Vector3d& c = m.vertices_m[static_cast<size_t>(f[2])];
  return 0.5 * (b - a).cross(c - a).norm();
}

double mesh_volume_m3(const TriangleMesh& m) {
  double v = 0;
  for (const auto& f : m.triangles)
    v += m.vertices_m[static_cast<size_t>(f[0])].dot(m.vertices_m[static_cast<size_t>(f[1])].cross(m.vertices_m[static_cast<size_t>(f[2])]));
  return v / 6.0;
}

Eigen::Vector3d mesh_centroid_m(const TriangleMesh& m) {
  // Tetrahedra (0, a, b, c): volume det/6, centroid (a + b + c)/4.
  double v = 0;
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const auto& f : m.triangles) {
    const Eigen::Vector3d& a = m.vertices_m[static_cast<size_t>(f[0])];
    const Eigen::Vector3d& b = m.vertices_m[static_cast<size_t>(f[1])];
    const Eigen::Vector3d& c = m.vertices_m[static_cast<size_t>(f[2])];
    const double d = a.dot(b.cross(c)) / 6.0;
    v += d;
    s += d * (a + b + c) / 4.0;
  }
  return s / v;
}

Eigen::Matrix3d mesh_second_moment_m5(const TriangleMesh& m) {
  // Tetrahedron with vertices 0, a, b, c (signed volume V = det/6):
  //   integral x x^T dV = (V / 20) (a a^T + b b^T + c c^T + s s^T),  s = a + b + c.
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& f : m.triangles) {
    const Eigen::Vector3d& a = m.vertices_m[static_cast<size_t>(f[0])];
    const Eigen::Vector3d& b = m.vertices_m[static_cast<size_t>(f[1])];
    const Eigen::Vector3d& c = m.vertices_m[static_cast<size_t>(f[2])];
    const double V = a.dot(b.cross(c)) / 6.0;
    const Eigen::Vector3d s = a + b + c;
    C += V / 20.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  return C;
}

std::vector<std::vector<int>> vertex_neighbours(const TriangleMesh& m) {
  std::vector<std::vector<int>> nb(m.vertices_m.size());
  for (const auto& f : m.triangles)
    for (int c = 0; c < 3; ++c) {
      const int a = f[static_cast<size_t>(c)], b = f[static_cast<size_t>((c + 1) % 3)];
      nb[static_cast<size_t>(a)].push_back(b);
      nb[static_cast<size_t>(b)].push_back(a);
    }
  for (auto& v : nb) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  return nb;
}

double mean_edge_length_m(const TriangleMesh& m) {
  double s = 0;
  long n = 0;
  for (const auto& f : m.triangles)
    for (int c = 0; c < 3; ++c) {
      s += (m.vertices_m[static_cast<size_t>(f[static_cast<size_t>(c)])] - m.vertices_m[static_cast<size_t>(f[static_cast<size_t>((c + 1) % 3)])]).norm();
      ++n;
    }
  return n ? s / static_cast<double>(n) : 0.0;
}

void check_closed_mesh(const TriangleMesh& m) {
  if (m.triangles.empty())
    throw std::invalid_argument("empty: the file has no triangles (a point cloud? `softgrasp fit shape` fits a superquadric to one)");
  const int nv = static_cast<int>(m.vertices_m.size());
  for (const auto& p : m.vertices_m)
    if (!p.allFinite()) throw std::invalid_argument("a vertex has a non-finite coordinate");
  Eigen::Vector3d lo = m.vertices_m.front(), hi = lo;
  for (const auto& p : m.vertices_m) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  const double size = (hi - lo).norm();
  if (!(size >= kMeshMinSize_m && size <= kMeshMaxSize_m)) {
    char b[300];
    std::snprintf(b, sizeof b,
                  "wrong units? the mesh is %.4g m across (bounding box diagonal), outside the %.3g..%.3g m of produce: "
                  "check `units:` (m or mm)",
                  size, kMeshMinSize_m, kMeshMaxSize_m);
    throw std::invalid_argument(b);
  }
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& f = m.triangles[t];
    for (int v : f)
      if (v < 0 || v >= nv) throw std::invalid_argument("triangle " + std::to_string(t) + " names a vertex that does not exist");
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || !(triangle_area_m2(m, static_cast<int>(t)) > 1e-12 * size * size))
      throw std::invalid_argument("triangle " + std::to_string(t) + " is degenerate (repeated vertex or zero area): clean the mesh");
  }
  // Directed edges: each must appear once, and its reverse once (closed, consistently oriented).
  std::map<std::pair<int, int>, std::vector<int>> directed;
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const int a = m.triangles[t][static_cast<size_t>(c)], b = m.triangles[t][static_cast<size_t>((c + 1) % 3)];
      directed[{a, b}].push_back(static_cast<int>(t));
    }
  std::vector<int> conflicts(m.triangles.size(), 0);  // edges a triangle shares in the same direction
  int first_conflict = -1;
  for (const auto& [e, ts] : directed) {
    const auto rev = directed.find({e.second, e.first});
    const size_t uses = ts.size() + (rev == directed.end() ? 0 : rev->second.size());
    if (uses == 1)
      throw std::invalid_argument("open: the edge " + vec_str(m.vertices_m[static_cast<size_t>(e.first)]) + "-" +
                                  vec_str(m.vertices_m[static_cast<size_t>(e.second)]) + " m of triangle " +
                                  std::to_string(ts[0]) +
                                  " belongs to no other triangle (a hole in the surface): close the scan, e.g. fill holes");
    if (uses > 2)
      throw std::invalid_argument("non-manifold: the edge of triangle " + std::to_string(ts[0]) + " is shared by " +
                                  std::to_string(uses) + " triangles");
    if (ts.size() == 2) {
      ++conflicts[static_cast<size_t>(ts[0])];
      ++conflicts[static_cast<size_t>(ts[1])];
      if (first_conflict < 0) first_conflict = ts[0];
    }
  }
  if (first_conflict >= 0) {
    // The flipped triangle disagrees with most of its neighbours (all three when it is alone).
    const int t = static_cast<int>(std::max_element(conflicts.begin(), conflicts.end()) - conflicts.begin());
    throw std::invalid_argument("inconsistent normals: triangle " + std::to_string(t) + " is flipped relative to " +
                                std::to_string(conflicts[static_cast<size_t>(t)]) +
                                " of its neighbours (they traverse shared edges in the same direction): make the winding consistent");
  }
  // One connected piece (union-find over shared vertices).
  std::vector<int> parent(static_cast<size_t>(nv));
  for (int i = 0; i < nv; ++i) parent[static_cast<size_t>(i)] = i;
  auto find = [&](int x) {
    while (parent[static_cast<size_t>(x)] != x) x = parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
    return x;
  };
  for (const auto& f : m.triangles) {
    parent[static_cast<size_t>(find(f[0]))] = find(f[1]);
    parent[static_cast<size_t>(find(f[1]))] = find(f[2]);
  }
  int pieces = 0;
  std::vector<char> used(static_cast<size_t>(nv), 0);
  for (const auto& f : m.triangles) for (int v : f) used[static_cast<size_t>(v)] = 1;
  for (int i = 0; i < nv; ++i) if (used[static_cast<size_t>(i)] && find(i) == i) ++pieces;
  if (pieces > 1)
    throw std::invalid_argument("the mesh has " + std::to_string(pieces) + " separate pieces: keep the object's one closed surface");
  const double vol = mesh_volume_m3(m);
  if (!(vol > 0))
    throw std::invalid_argument("inside-out: every triangle faces inward (the enclosed volume is negative): reverse the winding");
  const Eigen::Vector3d c = mesh_centroid_m(m);
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const Eigen::Vector3d n = triangle_normal(m, static_cast<int>(t));
    const Eigen::Vector3d& a = m.vertices_m[static_cast<size_t>(m.triangles[t][0])];
    if (!(n.dot(a - c) > 0))
      throw std::invalid_argument("not star-shaped: triangle " + std::to_string(t) + " at " + vec_str(a) +
                                  " m faces away from the centroid " + vec_str(c) +
                                  " m (synthesis moves contacts along rays from it): smooth deep folds, or fit a superquadric");
  }
}

}  // namespace softgrasp

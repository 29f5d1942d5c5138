#include "softgrasp/mesh/mesh_surface.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace softgrasp {
namespace {

constexpr int kLeafSize = 4;

// Closest point of triangle (a, b, c) to p (Ericson 2005, 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double den = 1.0 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

double box_d2(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& q) {
  const Eigen::Vector3d d = (lo - q).cwiseMax(Eigen::Vector3d::Zero()).cwiseMax(q - hi);
  return d.squaredNorm();
}

bool ray_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmax) {
  double t0 = 0, t1 = tmax;
  for (int k = 0; k < 3; ++k) {
    if (std::fabs(d[k]) < 1e-300) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

MeshSurface::MeshSurface(TriangleMesh mesh, MeshSource source, const CurvatureOptions& curvature)
    : mesh_(std::move(mesh)), source_(std::move(source)) {
  check_closed_mesh(mesh_);
  // The object frame: the file's axes, origin at the solid's centroid (loads act there).
  centre_ = mesh_centroid_m(mesh_);
  for (auto& v : mesh_.vertices_m) v -= centre_;
  source_centroid_ = centre_;
  centre_.setZero();
  curv_ = estimate_vertex_curvatures(mesh_, curvature);
  shape_op_.resize(curv_.size());
  for (size_t i = 0; i < curv_.size(); ++i)
    shape_op_[i] = curv_[i].kappa1_per_m * curv_[i].d1_B * curv_[i].d1_B.transpose() +
                   curv_[i].kappa2_per_m * curv_[i].d2_B * curv_[i].d2_B.transpose();
  for (int t = 0; t < static_cast<int>(mesh_.triangles.size()); ++t) {
    face_n_.push_back(triangle_normal(mesh_, t));
    face_area_.push_back(triangle_area_m2(mesh_, t));
  }
  volume_m3_ = mesh_volume_m3(mesh_);
  second_moment_ = mesh_second_moment_m5(mesh_);
  for (const auto& v : mesh_.vertices_m) extent_m_ = std::max(extent_m_, v.norm());
  order_.resize(mesh_.triangles.size());
  for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
  nodes_.reserve(2 * order_.size() / kLeafSize + 2);
  build(0, static_cast<int>(order_.size()));
}

int MeshSurface::build(int begin, int end) {
  Node n;
  n.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  n.hi = -n.lo;
  for (int i = begin; i < end; ++i)
    for (int v : mesh_.triangles[static_cast<size_t>(order_[static_cast<size_t>(i)])]) {
      n.lo = n.lo.cwiseMin(mesh_.vertices_m[static_cast<size_t>(v)]);
      n.hi = n.hi.cwiseMax(mesh_.vertices_m[static_cast<size_t>(v)]);
    }
  n.begin = begin;
  n.end = end;
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back(n);
  if (end - begin <= kLeafSize) return id;
  Eigen::Index axis = 0;
  (n.hi - n.lo).maxCoeff(&axis);
  auto centroid = [&](int t) {
    const auto& f = mesh_.triangles[static_cast<size_t>(t)];
    return mesh_.vertices_m[static_cast<size_t>(f[0])][axis] + mesh_.vertices_m[static_cast<size_t>(f[1])][axis] +
           mesh_.vertices_m[static_cast<size_t>(f[2])][axis];
  };
  const int mid = (begin + end) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return centroid(a) < centroid(b); });
  const int l = build(begin, mid);
  const int r = build(mid, end);
  nodes_[static_cast<size_t>(id)].left = l;
  nodes_[static_cast<size_t>(id)].right = r;
  return id;
}

void MeshSurface::nearest(int node, const Eigen::Vector3d& q, double& best_d2, int& best_t, Eigen::Vector3d& best_p) const {
  const Node& n = nodes_[static_cast<size_t>(node)];
  if (box_d2(n.lo, n.hi, q) >= best_d2) return;
  if (n.left < 0) {
    for (int i = n.begin; i < n.end; ++i) {
      const int t = order_[static_cast<size_t>(i)];
      const auto& f = mesh_.triangles[static_cast<size_t>(t)];
      const Eigen::Vector3d p = closest_on_triangle(q, mesh_.vertices_m[static_cast<size_t>(f[0])],
                                                    mesh_.vertices_m[static_cast<size_t>(f[1])], mesh_.vertices_m[static_cast<size_t>(f[2])]);
      const double d2 = (p - q).squaredNorm();
      if (d2 < best_d2) { best_d2 = d2; best_t = t; best_p = p; }
    }
    return;
  }
  const Node& L = nodes_[static_cast<size_t>(n.left)];
  const Node& R = nodes_[static_cast<size_t>(n.right)];
  if (box_d2(L.lo, L.hi, q) <= box_d2(R.lo, R.hi, q)) {
    nearest(n.left, q, best_d2, best_t, best_p);
    nearest(n.right, q, best_d2, best_t, best_p);
  } else {
    nearest(n.right, q, best_d2, best_t, best_p);
    nearest(n.left, q, best_d2, best_t, best_p);
  }
}

bool MeshSurface::ray(int node, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& best_t, int& tri,
                      Eigen::Vector3d& lambda) const {
  const Node& n = nodes_[static_cast<size_t>(node)];
  if (!ray_box(n.lo, n.hi, o, d, best_t)) return false;
  bool hit = false;
  if (n.left < 0) {
    for (int i = n.begin; i < n.end; ++i) {
      const int t = order_[static_cast<size_t>(i)];
      const auto& f = mesh_.triangles[static_cast<size_t>(t)];
      const Eigen::Vector3d& a = mesh_.vertices_m[static_cast<size_t>(f[0])];
      const Eigen::Vector3d e1 = mesh_.vertices_m[static_cast<size_t>(f[1])] - a, e2 = mesh_.vertices_m[static_cast<size_t>(f[2])] - a;
      // Moller-Trumbore.
      const Eigen::Vector3d pv = d.cross(e2);
      const double det = e1.dot(pv);
      if (std::fabs(det) < 1e-300) continue;
      const Eigen::Vector3d tv = o - a;
      const double u = tv.dot(pv) / det;
      const Eigen::Vector3d qv = tv.cross(e1);
      const double v = d.dot(qv) / det;
      const double tol = 1e-10;
      if (u < -tol || v < -tol || u + v > 1 + tol) continue;
      const double tt = e2.dot(qv) / det;
      if (tt > 0 && tt < best_t) {
        best_t = tt;
        tri = t;
        lambda = Eigen::Vector3d(1 - u - v, u, v).cwiseMax(0.0);
        lambda /= lambda.sum();
        hit = true;
      }
    }
    return hit;
  }
  hit = ray(n.left, o, d, best_t, tri, lambda);
  hit = ray(n.right, o, d, best_t, tri, lambda) || hit;
  return hit;
}

bool MeshSurface::ray_from_centre(const Eigen::Vector3d& d, int& triangle, Eigen::Vector3d& lambda, double& t) const {
  t = std::numeric_limits<double>::infinity();
  triangle = -1;
  return ray(0, centre_, d, t, triangle, lambda) && triangle >= 0;
}

Eigen::Vector3d MeshSurface::barycentric(int t, const Eigen::Vector3d& p) const {
  const auto& f = mesh_.triangles[static_cast<size_t>(t)];
  const Eigen::Vector3d& a = mesh_.vertices_m[static_cast<size_t>(f[0])];
  const Eigen::Vector3d v0 = mesh_.vertices_m[static_cast<size_t>(f[1])] - a, v1 = mesh_.vertices_m[static_cast<size_t>(f[2])] - a,
                        v2 = p - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  Eigen::Vector3d l(1 - v - w, v, w);
  l = l.cwiseMax(0.0);
  return l / l.sum();
}

SurfacePoint MeshSurface::point_on_triangle(int t, const Eigen::Vector3d& lambda) const {
  const auto& f = mesh_.triangles[static_cast<size_t>(t)];
  SurfacePoint sp;
  sp.p_B_m.setZero();
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (int c = 0; c < 3; ++c) {
    const size_t v = static_cast<size_t>(f[static_cast<size_t>(c)]);
    sp.p_B_m += lambda[c] * mesh_.vertices_m[v];
    m += lambda[c] * curv_[v].n_B;
    S += lambda[c] * shape_op_[v];
  }
  if (!(m.norm() > 1e-12)) m = face_n_[static_cast<size_t>(t)];
  sp.n_B = m.normalized();
  Eigen::Vector3d u1, u2;
  chart_basis(sp.n_B, u1, u2);
  Eigen::Matrix2d S2;
  S2 << u1.dot(S * u1), 0.5 * (u1.dot(S * u2) + u2.dot(S * u1)), 0, u2.dot(S * u2);
  S2(1, 0) = S2(0, 1);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S2);
  sp.kappa1_per_m = es.eigenvalues()[1];
  sp.kappa2_per_m = es.eigenvalues()[0];
  sp.d1_B = (es.eigenvectors()(0, 1) * u1 + es.eigenvectors()(1, 1) * u2).normalized();
  sp.d2_B = sp.n_B.cross(sp.d1_B);
  // Chart-free fallback as in surface_point_at: the principal frame, 1 m/rad.
  sp.dp_duv.col(0) = sp.d1_B;
  sp.dp_duv.col(1) = sp.d2_B;
  sp.dn_duv.col(0) = sp.kappa1_per_m * sp.d1_B;
  sp.dn_duv.col(1) = sp.kappa2_per_m * sp.d2_B;
  return sp;
}

SurfacePoint MeshSurface::point_at(const Eigen::Vector3d& p_B_m) const {
  double d2 = std::numeric_limits<double>::infinity();
  int t = -1;
  Eigen::Vector3d p;
  nearest(0, p_B_m, d2, t, p);
  if (t < 0) {
    SurfacePoint bad;
    bad.p_B_m = bad.n_B = bad.d1_B = bad.d2_B = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    return bad;
  }
  SurfacePoint sp = point_on_triangle(t, barycentric(t, p));
  sp.p_B_m = p;
  return sp;
}

ClosestPoint MeshSurface::closest(const Eigen::Vector3d& q_B_m) const {
  ClosestPoint cp;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  cp.uv_rad = Eigen::Vector2d(nan, nan);
  if (!q_B_m.allFinite()) {
    cp.p_B_m = cp.n_B = Eigen::Vector3d::Constant(nan);
    cp.signed_distance_m = nan;
    return cp;
  }
  double d2 = std::numeric_limits<double>::infinity();
  int t = -1;
  Eigen::Vector3d p;
  nearest(0, q_B_m, d2, t, p);
  const SurfacePoint sp = point_on_triangle(t, barycentric(t, p));
  cp.p_B_m = p;
  cp.n_B = sp.n_B;
  const double d = std::sqrt(d2);
  // Sign: the side of the interpolated normal (the face normal when q is on the plane).
  const double side = (q_B_m - p).dot(sp.n_B);
  cp.signed_distance_m = side >= 0 ? d : -d;
  cp.converged = true;
  return cp;
}

SurfaceChart MeshSurface::chart_at(const Eigen::Vector3d& p_B_m) const {
  SurfaceChart c;
  c.centre_B = centre_;
  c.s0_B = (p_B_m - centre_).normalized();
  chart_basis(c.s0_B, c.e1_B, c.e2_B);
  return c;
}

ChartPoint MeshSurface::chart_point(const SurfaceChart& chart, double a, double b) const {
  const Eigen::Vector3d q = chart.s0_B + a * chart.e1_B + b * chart.e2_B;
  const double qn = q.norm();
  const Eigen::Vector3d s = q / qn;
  ChartPoint cp;
  int t = -1;
  Eigen::Vector3d lambda;
  double dist = 0;
  if (!ray_from_centre(s, t, lambda, dist)) {
    // Cannot happen on a checked (star-shaped, closed) mesh; keep the output finite anyway.
    cp.sp = point_at(centre_ + s * extent_m_);
    cp.dp_dab.setZero();
    cp.dn_dab.setZero();
    return cp;
  }
  cp.sp = point_on_triangle(t, lambda);
  cp.sp.p_B_m = centre_ + dist * s;
  const Eigen::Vector3d& nf = face_n_[static_cast<size_t>(t)];
  const double ns = nf.dot(s);
  const auto& f = mesh_.triangles[static_cast<size_t>(t)];
  const Eigen::Vector3d& v0 = mesh_.vertices_m[static_cast<size_t>(f[0])];
  const Eigen::Vector3d& v1 = mesh_.vertices_m[static_cast<size_t>(f[1])];
  const Eigen::Vector3d& v2 = mesh_.vertices_m[static_cast<size_t>(f[2])];
  const double area2 = 2 * face_area_[static_cast<size_t>(t)];
  const Eigen::Vector3d g[3] = {nf.cross(v2 - v1) / area2, nf.cross(v0 - v2) / area2, nf.cross(v1 - v0) / area2};
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int c = 0; c < 3; ++c) m += lambda[c] * curv_[static_cast<size_t>(f[static_cast<size_t>(c)])].n_B;
  const double mn = m.norm();
  const Eigen::Matrix3d Pn = Eigen::Matrix3d::Identity() - cp.sp.n_B * cp.sp.n_B.transpose();
  const Eigen::Matrix3d Ps = Eigen::Matrix3d::Identity() - s * s.transpose();
  const Eigen::Vector3d E[2] = {chart.e1_B, chart.e2_B};
  for (int j = 0; j < 2; ++j) {
    const Eigen::Vector3d ds = Ps * E[j] / qn;
    const Eigen::Vector3d dp = dist * (ds - s * (nf.dot(ds) / ns));
    Eigen::Vector3d dm = Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) dm += g[c].dot(dp) * curv_[static_cast<size_t>(f[static_cast<size_t>(c)])].n_B;
    cp.dp_dab.col(j) = dp;
    cp.dn_dab.col(j) = Pn * dm / mn;
  }
  return cp;
}

std::vector<Eigen::Vector3d> MeshSurface::candidates(int m) const {
  std::vector<Eigen::Vector3d> c = mesh_.vertices_m;
  const long T = static_cast<long>(mesh_.triangles.size());
  const long need = static_cast<long>(m) - static_cast<long>(c.size());
  if (need <= 0 || T == 0) return c;
  const int L = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(need) / static_cast<double>(T))));
  for (const auto& f : mesh_.triangles) {
    const Eigen::Vector3d& a = mesh_.vertices_m[static_cast<size_t>(f[0])];
    const Eigen::Vector3d& b = mesh_.vertices_m[static_cast<size_t>(f[1])];
    const Eigen::Vector3d& d = mesh_.vertices_m[static_cast<size_t>(f[2])];
    // Centroids of the L^2 sub-triangles: "up" (i + 1/3, j + 1/3) and "down" (i + 2/3, j + 2/3).
    for (int i = 0; i < L; ++i)
      for (int j = 0; i + j < L; ++j) {
        for (int down = 0; down < 2; ++down) {
          if (down && i + j + 2 > L) continue;
          const double u = (i + (down ? 2.0 : 1.0) / 3.0) / L, v = (j + (down ? 2.0 : 1.0) / 3.0) / L;
          c.push_back(a + u * (b - a) + v * (d - a));
        }
      }
  }
  return c;
}

Eigen::Matrix3d MeshSurface::inertia_kg_m2(double mass_kg) const {
  const Eigen::Matrix3d C = (mass_kg / volume_m3_) * second_moment_;
  return C.trace() * Eigen::Matrix3d::Identity() - C;
}

SurfaceTriangles MeshSurface::triangles() const {
  SurfaceTriangles t;
  t.vertices_m = mesh_.vertices_m;
  t.triangles = mesh_.triangles;
  return t;
}

nlohmann::json MeshSurface::schema_json() const {
  return {{"mesh", {{"file", source_.file}, {"units", source_.units}}}};
}

}  // namespace softgrasp

#include "softgrasp/mesh/superquadric_fit.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace softgrasp {
namespace {

constexpr int kParams = 11;
using Params = Eigen::Matrix<double, kParams, 1>;

// p = [t (3), w (3) rotation vector about R0, log a, log b, log c, e1, e2]
struct Model {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  Superquadric sq;
};

Model model_of(const Params& p, const Eigen::Matrix3d& R0) {
  Model m;
  m.t = p.head<3>();
  const Eigen::Vector3d w = p.segment<3>(3);
  const double th = w.norm();
  m.R = R0 * (th > 0 ? Eigen::AngleAxisd(th, w / th).toRotationMatrix() : Eigen::Matrix3d::Identity());
  m.sq.semi_axes_m = p.segment<3>(6).array().exp();
  m.sq.e1 = p[9];
  m.sq.e2 = p[10];
  return m;
}

void residuals(const Params& p, const Eigen::Matrix3d& R0, const std::vector<Eigen::Vector3d>& pts, Eigen::VectorXd& r) {
  const Model m = model_of(p, R0);
  r.resize(static_cast<Eigen::Index>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) r[static_cast<Eigen::Index>(i)] = radial_distance_m(m.sq, m.R.transpose() * (pts[i] - m.t));
}

void project(Params& p) {
  for (int k = 9; k < 11; ++k) p[k] = std::min(kSuperquadricMaxExponent, std::max(kSuperquadricMinExponent, p[k]));
}

struct LmOut {
  Params p;
  double sse = 0;
  int iterations = 0;
  bool converged = false;
};

LmOut levenberg_marquardt(Params p, const Eigen::Matrix3d& R0, const std::vector<Eigen::Vector3d>& pts, double size_m,
                          int max_iterations) {
  Eigen::VectorXd r, r1;
  residuals(p, R0, pts, r);
  double sse = r.squaredNorm();
  double lambda = 1e-3;
  LmOut out;
  Eigen::MatrixXd J(r.size(), kParams);
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it + 1;
    for (int j = 0; j < kParams; ++j) {
      Params q = p;
      const double h = (j < 3 ? 1e-6 * size_m : 1e-6) * (j >= 9 && p[j] + 1e-6 > kSuperquadricMaxExponent ? -1.0 : 1.0);
      q[j] += h;
      residuals(q, R0, pts, r1);
      J.col(j) = (r1 - r) / h;
    }
    const Eigen::Matrix<double, kParams, kParams> A = J.transpose() * J;
    const Params g = J.transpose() * r;
    bool accepted = false;
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      Eigen::Matrix<double, kParams, kParams> M = A;
      for (int k = 0; k < kParams; ++k) M(k, k) += lambda * std::max(A(k, k), 1e-12);
      Params q = p - M.ldlt().solve(g);
      project(q);
      residuals(q, R0, pts, r1);
      const double s1 = r1.squaredNorm();
      if (std::isfinite(s1) && s1 < sse) {
        const double rel = (sse - s1) / std::max(sse, 1e-300);
        const double step = (q - p).norm();
        p = q;
        r = r1;
        sse = s1;
        lambda = std::max(lambda / 3, 1e-9);
        accepted = true;
        if (rel < 1e-10 || step < 1e-10) { out.converged = true; it = max_iterations; }
      } else {
        lambda *= 4;
      }
    }
    if (!accepted) { out.converged = true; break; }  // no descent left: a (local) minimum
  }
  out.p = p;
  out.sse = sse;
  return out;
}

}  // namespace

void orient_superquadric_frame(Eigen::Matrix3d& R, const Eigen::Vector3d& up) {
  const auto lead = [](const Eigen::Vector3d& v) {
    Eigen::Index i = 0;
    v.cwiseAbs().maxCoeff(&i);
    return v[i];
  };
  const double z_sense = up.squaredNorm() > 0 ? R.col(2).dot(up) : lead(R.col(2));
  if (z_sense < 0) {  // half a turn about y
    R.col(2) = -R.col(2);
    R.col(0) = -R.col(0);
  }
  if (lead(R.col(0)) < 0) {  // half a turn about z
    R.col(0) = -R.col(0);
    R.col(1) = -R.col(1);
  }
}

double radial_distance_m(const Superquadric& sq, const Eigen::Vector3d& x_m) {
  const double n = x_m.norm();
  if (!(n > 0)) return -sq.semi_axes_m.minCoeff();
  return n * (1 - std::pow(inside_outside(sq, x_m), -0.5 * sq.e1));
}

ShapeFit fit_superquadric(const std::vector<Eigen::Vector3d>& points_m, const ShapeFitOptions& options) {
  if (points_m.size() < static_cast<size_t>(kParams))
    throw std::invalid_argument("the cloud has " + std::to_string(points_m.size()) + " points; a superquadric fit needs at least 11");
  for (const auto& p : points_m)
    if (!p.allFinite()) throw std::invalid_argument("the cloud has a non-finite point");
  std::vector<Eigen::Vector3d> sub;
  const size_t stride = std::max<size_t>(1, points_m.size() / static_cast<size_t>(std::max(options.max_points, kParams)));
  for (size_t i = 0; i < points_m.size(); i += stride) sub.push_back(points_m[i]);

  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points_m) mean += p;
  mean /= static_cast<double>(points_m.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : points_m) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(points_m.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Matrix3d U = es.eigenvectors();
  const Eigen::Vector3d var = es.eigenvalues().cwiseMax(1e-18);
  const double size_m = std::sqrt(3 * var.maxCoeff());
  if (!(size_m > 0)) throw std::invalid_argument("the cloud's points coincide");

  ShapeFit best;
  double best_sse = std::numeric_limits<double>::infinity();
  for (int zaxis = 0; zaxis < 3; ++zaxis) {
    const int xa = (zaxis + 1) % 3, ya = (zaxis + 2) % 3;
    Eigen::Matrix3d R0;
    R0.col(0) = U.col(xa);
    R0.col(1) = U.col(ya);
    R0.col(2) = U.col(xa).cross(U.col(ya));
    Params p0;
    p0.head<3>() = mean;
    p0.segment<3>(3).setZero();
    p0[6] = std::log(std::sqrt(3 * var[xa]));
    p0[7] = std::log(std::sqrt(3 * var[ya]));
    p0[8] = std::log(std::sqrt(3 * var[zaxis]));
    p0[9] = p0[10] = 1.0;
    const LmOut lm = levenberg_marquardt(p0, R0, sub, size_m, options.max_iterations);
    if (lm.sse < best_sse) {
      best_sse = lm.sse;
      const Model m = model_of(lm.p, R0);
      best.shape = m.sq;
      best.R_scan_object = m.R;
      best.t_scan_m = m.t;
      best.iterations = lm.iterations;
      best.converged = lm.converged;
    }
  }
  orient_superquadric_frame(best.R_scan_object, options.up_scan);
  if (options.up_scan.squaredNorm() > 0)
    best.up_angle_deg = std::acos(std::clamp(best.R_scan_object.col(2).dot(options.up_scan.normalized()), -1.0, 1.0)) * 180 / M_PI;
  best.points = static_cast<int>(points_m.size());
  double s2 = 0, mx = 0;
  for (const auto& p : points_m) {
    const double d = radial_distance_m(best.shape, best.R_scan_object.transpose() * (p - best.t_scan_m));
    s2 += d * d;
    mx = std::max(mx, std::fabs(d));
  }
  best.rms_residual_m = std::sqrt(s2 / static_cast<double>(points_m.size()));
  best.max_residual_m = mx;
  best.shape = make_superquadric(best.shape.semi_axes_m, best.shape.e1, best.shape.e2);
  return best;
}

}  // namespace softgrasp

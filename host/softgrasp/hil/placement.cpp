#include "softgrasp/hil/placement.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>

#include "softgrasp/common/error.hpp"

namespace softgrasp::hil {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double a) { return std::remainder(a, 2.0 * kPi); }

Eigen::Vector3d plane_normal(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& n) {
  const Eigen::Vector3d d1 = p[1] - p[0];
  if (!(d1.norm() > 1e-9)) throw InputError("contacts", "contacts 0 and 1 coincide: no plane to place them in");
  if (p.size() == 3) {
    const Eigen::Vector3d c = d1.cross(p[2] - p[0]);
    if (!(c.norm() > 1e-9 * d1.norm())) throw InputError("contacts", "the three contacts are collinear: no plane to place them in");
    return c.normalized();
  }
  const Eigen::Vector3d d = d1.normalized();
  Eigen::Vector3d m = n[0] - n[1];
  m -= d * d.dot(m);
  const Eigen::Vector3d c = d.cross(m);
  return c.norm() > 1e-6 ? c.normalized() : d.unitOrthogonal();
}

}  // namespace

double finger_azimuth_rad(int f) { return 2.0 * kPi / 3.0 * f; }

Placement place_contacts(const std::vector<Eigen::Vector3d>& points_O, const std::vector<Eigen::Vector3d>& push_O, double z_m) {
  const size_t k = points_O.size();
  if (k < 2 || k > 3) throw InputError("contacts", "the three-finger hand places 2 or 3 contacts, the plan has " + std::to_string(k));
  if (push_O.size() != k) throw InputError("contacts", "as many push directions as points needed");
  const Eigen::Vector3d n = plane_normal(points_O, push_O);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points_O) c += p / static_cast<double>(k);

  Placement best;
  bool have = false;
  for (const double s : {1.0, -1.0}) {
    const Eigen::Quaterniond R1 = Eigen::Quaterniond::FromTwoVectors(s * n, Eigen::Vector3d::UnitZ());
    std::vector<double> phi(k);
    for (size_t i = 0; i < k; ++i) {
      const Eigen::Vector3d q = R1 * (points_O[i] - c);
      phi[i] = std::atan2(q.y(), q.x());
    }
    std::vector<int> perm(k);
    std::iota(perm.begin(), perm.end(), 0);
    do {
      std::complex<double> sum = 0;
      for (size_t i = 0; i < k; ++i) sum += std::polar(1.0, finger_azimuth_rad(perm[i]) - phi[i]);
      const double psi = std::abs(sum) > 1e-12 ? std::arg(sum) : 0.0;
      double cost = 0;
      std::vector<double> err(k);
      for (size_t i = 0; i < k; ++i) {
        err[i] = wrap(phi[i] + psi - finger_azimuth_rad(perm[i]));
        cost += 1.0 - std::cos(err[i]);
      }
      if (!have || cost < best.cost - 1e-12) {
        have = true;
        best.cost = cost;
        best.R_HO = (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) * R1).normalized();
        best.finger_of_contact = perm;
        best.azimuth_error_rad = err;
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
  }
  best.p_HO_m = Eigen::Vector3d(0, 0, z_m) - best.R_HO * c;
  const Eigen::Vector3d nz = best.R_HO * n;
  best.plane_tilt_rad = std::acos(std::min(1.0, std::fabs(nz.z())));
  return best;
}

Placement place_plan(const grasp_plan_t& plan, double z_m) {
  std::vector<Eigen::Vector3d> p, n;
  for (int i = 0; i < plan.num_contacts; ++i) {
    const plan_contact_t& c = plan.contacts[static_cast<size_t>(i)];
    p.emplace_back(c.point_m[0], c.point_m[1], c.point_m[2]);
    n.emplace_back(c.push_dir[0], c.push_dir[1], c.push_dir[2]);
  }
  return place_contacts(p, n, z_m);
}

grasp_plan_t plan_in_finger_order(const grasp_plan_t& plan, const Placement& pl) {
  grasp_plan_t out = plan;
  for (int i = 0; i < plan.num_contacts; ++i)
    out.contacts[static_cast<size_t>(pl.finger_of_contact[static_cast<size_t>(i)])] = plan.contacts[static_cast<size_t>(i)];
  return out;
}

}  // namespace softgrasp::hil

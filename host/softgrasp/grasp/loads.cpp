#include "softgrasp/grasp/loads.hpp"

#include <Eigen/Geometry>

#include <cmath>

namespace softgrasp {

Vector6d wrench_of_force(const Eigen::Vector3d& F_N, const Eigen::Vector3d& c_B_m) {
  Vector6d w;
  w.head<3>() = F_N;
  w.tail<3>() = c_B_m.cross(F_N);
  return w;
}

std::vector<LoadCase> gravity_loads(double mass_kg, double g_m_s2, int n_directions,
                                    const Eigen::Vector3d& com_B_m) {
  std::vector<LoadCase> loads;
  const auto dirs = sphere_directions(n_directions);
  loads.reserve(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i)
    loads.push_back({"gravity[" + std::to_string(i) + "]", wrench_of_force(mass_kg * g_m_s2 * dirs[i], com_B_m)});
  return loads;
}

std::vector<LoadCase> acceleration_loads(const AccelerationFamily& f) {
  std::vector<LoadCase> loads;
  const auto dirs = sphere_directions(f.n_directions);
  Vector6d base = Vector6d::Zero();
  if (f.with_gravity) base = wrench_of_force(f.mass_kg * f.g_m_s2 * f.gravity_dir_B.normalized(), f.com_B_m);
  // Linear part: F = -m a at the centre of mass.
  std::vector<Vector6d> lin, ang;
  if (f.linear_m_s2 > 0) {
    for (const auto& d : dirs) lin.push_back(wrench_of_force(-f.mass_kg * f.linear_m_s2 * d, f.com_B_m));
  } else {
    lin.push_back(Vector6d::Zero());
  }
  // Angular part: a pure couple -I alpha (a couple is the same about every point).
  if (f.angular_rad_s2 > 0) {
    for (const auto& d : dirs) {
      Vector6d w = Vector6d::Zero();
      w.tail<3>() = -f.inertia_kg_m2 * (f.angular_rad_s2 * d);
      ang.push_back(w);
    }
  } else {
    ang.push_back(Vector6d::Zero());
  }
  for (size_t i = 0; i < lin.size(); ++i)
    for (size_t j = 0; j < ang.size(); ++j)
      loads.push_back({"accel[" + std::to_string(i * ang.size() + j) + "]", base + lin[i] + ang[j]});
  return loads;
}

}  // namespace softgrasp

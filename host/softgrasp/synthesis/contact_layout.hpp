#pragma once
// The contact-location part shared by the synthesis programs (continuous_synthesis.hpp, eq. 3.4,
// and preload_synthesis.hpp): the chart coordinates (a_i, b_i) of every free contact as
// variables, the contact geometry at an iterate, and the gripper designer's constraints as rows.
//
//   p_i = p(a_i, b_i), n_i the outward normal, nu_i = -n_i the push direction (surface_chart.hpp:
//   no poles, no seams; |a|, |b| <= 0.9, a chart re-centred between solves when a coordinate
//   ends beyond 0.85). Exact first derivatives dp, and dn = S dp (Weingarten), from the chart.
//   Location-dependent scalars s(p) that a program needs (the damage limit fn_max, the Hertz
//   and Walton coefficients of the contact laws) come from one callback per point; their
//   derivatives d s / d(a, b) are central differences of it (they depend on the local curvature,
//   so exact ones would need third derivatives of the surface).
//   Designer rows (all >= 0):
//     ||p_i - p_l||^2 / d_min^2 - 1                (pairs i > l, when d_min > 0; relative, so
//                                                   Ipopt's tolerance on it is one on distance)
//     cos(half angle) - n_i . axis                 (every exclusion zone, every contact)
//     n_i . axis_i - cos(half angle_i)             (contact i's patch, when it has one)
// Fixed contacts stay at their start points (zero derivatives) and have no columns.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include "softgrasp/synthesis/synthesis_problem.hpp"

namespace softgrasp {

/// Geometry of one contact at the current iterate.
struct LayoutContact {
  SurfacePoint sp;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), nu = Eigen::Vector3d::Zero();  ///< point, push direction
  Eigen::Matrix<double, 3, 2> dp = Eigen::Matrix<double, 3, 2>::Zero();       ///< d p / d(a, b) [m]
  Eigen::Matrix<double, 3, 2> dnu = Eigen::Matrix<double, 3, 2>::Zero();      ///< d nu / d(a, b)
  Eigen::VectorXd s;                                ///< the program's location-dependent scalars
  Eigen::Matrix<double, Eigen::Dynamic, 2> ds;      ///< their d / d(a, b) (zero when not differentiated)
};

/// Sparse Jacobian triplets emitted in one fixed order: a structure pass (rows, cols) and value
/// passes (vals) must put the same entries.
struct Triplets {
  std::vector<int>* rows = nullptr;
  std::vector<int>* cols = nullptr;
  std::vector<double>* vals = nullptr;
  void put(int r, int c, double v) const {
    if (rows) { rows->push_back(r); cols->push_back(c); }
    if (vals) vals->push_back(v);
  }
};

class ContactLayout {
 public:
  /// The location-dependent scalars of a contact at a surface point (same size at every point).
  using Scalars = std::function<Eigen::VectorXd(const SurfacePoint&)>;

  /// Charts centred on the start points; the free contacts' columns start at first_col.
  /// With differentiate, the scalars of free contacts get central-difference derivatives.
  ContactLayout(const SynthesisProblem& problem, const std::vector<SurfacePoint>& start, int first_col, Scalars scalars,
                bool differentiate);

  int k() const { return static_cast<int>(contacts_.size()); }
  int n_cols() const { return n_cols_; }              ///< 2 per free contact
  int col(int i) const { return col_[static_cast<size_t>(i)]; }  ///< first of (a_i, b_i); -1 when fixed
  const LayoutContact& operator[](int i) const { return contacts_[static_cast<size_t>(i)]; }

  /// Geometry (and scalars) at x, the program's whole variable vector (nothing is recomputed
  /// when x's chart coordinates are those of the last update).
  void update(const double* x);
  /// Contact i alone at x (a finite-difference probe along i's coordinates; the other
  /// contacts, and the cache of update(), are left as they are: save operator[](i) first and
  /// restore_contact it after). differentiate == false: the scalars' derivatives are left zero.
  void update_contact(int i, const double* x, bool differentiate = true);
  void restore_contact(int i, const LayoutContact& saved);
  /// d^2 s_q / d(a, b)^2 of contact i at x, the iterate of the last update (central second
  /// differences; zero for a fixed contact).
  Eigen::Matrix2d scalar_hessian(int i, int q, const double* x) const;
  std::vector<SurfacePoint> points() const;
  /// Chart bounds of the layout's columns.
  void set_bounds(double* xl, double* xu) const;
  /// True when a chart coordinate at x is beyond the re-centring threshold.
  bool chart_active(const double* x) const;

  int n_rows() const;                                  ///< designer rows
  void rows(double* g) const;                          ///< their values at the last update()
  /// Their Jacobian, rows numbered from row0; have == false: structure only (values 0).
  void jacobian(int row0, bool have, const Triplets& t) const;

 private:
  bool has_patch(int i) const { return !pr_.patches.empty() && pr_.patches[static_cast<size_t>(i)].has_value(); }

  const SynthesisProblem& pr_;
  std::shared_ptr<const Surface> surf_;
  Scalars scalars_;
  bool differentiate_;
  std::vector<SurfaceChart> charts_;
  std::vector<SurfacePoint> start_;
  std::vector<int> col_;
  int n_cols_ = 0;
  std::vector<LayoutContact> contacts_;
  int first_col_ = 0;
  bool cached_ = false;
  std::vector<double> last_;     ///< chart coordinates of the last update()
};

}  // namespace softgrasp

#pragma once
// `softgrasp fit path`: a recorded normal + tangential load path against the contact model
// (proposal 3.5.1 objective 3, 3.5.2: "a normal and tangential displacements will be applied in
// certain order, and the normal and tangential forces will be measured. The results will be
// compared with the theoretical model").
//
// The model, driven by the measured displacements (delta_n, delta_t) row by row:
//   normal:     P = Hertz at delta_n (contact/hertz.hpp; A.5)
//   tangential: incremental Mindlin no-slip law dQ = k_t(delta_n) d delta_t, k_t = 8 G* a
//               (contact/tangential.hpp), which integrates to Walton's A.7 on a proportional path
//               delta_t = c delta_n and to Mindlin's linear law at constant P; and Coulomb's
//               bound |Q| <= mu P (A.2), where the contact slides (Q stays on the bound).
// Partial-slip softening below the bound is not in the model (Mindlin-Deresiewicz would need
// the load history of every annulus), so it shows up in the residuals near slip.
//
// Segments: a `segment` column (integer labels) when the file has one; otherwise runs of rows with
// the same direction of motion, each displacement increment classified as +, - or 0 with a
// dead band of 2 % of its largest increment (normal+, tangential-, oblique+-, hold, ...);
// runs shorter than 3 rows join the previous segment. Per segment: RMS, mean (bias) and largest
// residual of both forces; normalised by the path's largest measured force of each kind
// (the tangential one at least 5 % of the normal one), the largest normalised RMS decides `pass`.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "softgrasp/fit/indentation.hpp"

namespace softgrasp {

struct PathModel {
  double E_star_Pa = 0;
  double G_star_Pa = 0;
  double mu = 0;
};

struct PathSegment {
  std::string label;
  size_t first_row = 0, last_row = 0;  ///< inclusive, 0-based data rows
  double rms_normal_N = 0, mean_normal_N = 0, max_normal_N = 0;
  double rms_tangential_N = 0, mean_tangential_N = 0, max_tangential_N = 0;
  double rel_rms_normal = 0, rel_rms_tangential = 0;
};

struct PathCheck {
  Eigen::VectorXd model_normal_N, model_tangential_N;
  std::vector<char> sliding;             ///< per row: the model is on the Coulomb bound
  std::vector<PathSegment> segments;
  double rel_rms_normal = 0, rel_rms_tangential = 0;   ///< whole path
  double worst_rel_rms = 0;
  bool pass = false;
  double tolerance = 0;
};

/// The model's forces along a displacement path (no data needed).
void predict_path(const PathModel& m, const HertzGap& gap, const Eigen::VectorXd& dn_m, const Eigen::VectorXd& dt_m,
                  Eigen::VectorXd& normal_N, Eigen::VectorXd& tangential_N, std::vector<char>& sliding);

/// segment_labels: empty, or one integer label per row.
PathCheck check_path(const PathModel& m, const IndentationGeometry& geometry, const Eigen::VectorXd& dn_m,
                     const Eigen::VectorXd& dt_m, const Eigen::VectorXd& normal_N, const Eigen::VectorXd& tangential_N,
                     const Eigen::VectorXd& segment_labels, double tolerance);

}  // namespace softgrasp

#pragma once
// Grasp synthesis (proposal sections 1.2, 3.1, 3.4, eq. 3.4): where on the object's surface
// should k contacts go so that the worst load of the set is resisted with the least effort?
//
//   OPTG = min over configurations k ( max over loads j ( min over forces J(F_j) ) )   (eq. 3.4,
//   with the proposal's middle "min_j" read as the worst case, as its text says: "the criterion
//   assessment of this configuration for all plausible external loads")
//
// This header holds what every synthesis method shares: the problem (object, fingertip,
// friction, loads, k, and a gripper designer's constraints) and the one function that turns a
// set of surface points into the GraspModel that the analysis core evaluates, so exhaustive
// search, the coarse start search and the continuous (Ipopt) method score grasps identically.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "softgrasp/grasp/grasp_eval.hpp"
#include "softgrasp/grasp/grasp_object.hpp"
#include "softgrasp/grasp/hand_compliance.hpp"

namespace softgrasp {

/// A region of the surface no contact may touch: the outward normals within half_angle of
/// axis (a cone of directions about an axis, e.g. around a pepper's peduncle or an apple's stem).
struct ExclusionZone {
  std::string label;
  Eigen::Vector3d axis_B{0, 0, 1};   ///< unit axis, object frame
  double half_angle_rad = 0.3;       ///< (0, pi)
};

/// A surface patch for one finger: its contact's outward normal within half_angle of axis.
struct FingerPatch {
  Eigen::Vector3d axis_B{1, 0, 0};
  double half_angle_rad = 3.14159265358979323846;
};

/// A contact that is not optimised: given surface coordinates (eta, omega) [rad] (superquadric
/// objects), or a point whose closest surface point it is (any surface).
struct FixedContact {
  int index = 0;                     ///< which of the k contacts
  Eigen::Vector2d uv_rad{0, 0};
  std::optional<Eigen::Vector3d> point_B_m;  ///< when set, used instead of uv_rad [m]
  FixedContact() = default;
  FixedContact(int i, const Eigen::Vector2d& uv) : index(i), uv_rad(uv) {}
};

struct SynthesisProblem {
  GraspObject object;                ///< shape, material, mass, damage limit
  Fingertip tip;
  double mu = 0.5;                   ///< friction coefficient of every contact
  ContactModel model = ContactModel::kPoint;
  int k = 3;                         ///< number of contacts
  std::vector<LoadCase> loads;
  Criterion criterion = Criterion::kLinf;
  double min_distance_m = 0;         ///< smallest allowed distance between two contacts [m]
  std::vector<ExclusionZone> exclusions;
  std::vector<std::optional<FingerPatch>> patches;  ///< empty, or one (optional) per contact
  std::vector<FixedContact> fixed;
  /// The hand that holds the plan's setpoints (compliant_response.hpp): what the preload
  /// objective plans for and every plan's hold prediction assumes. Default: the hold test's
  /// Cartesian servos (io/hand_input.hpp kDefaultHandPreset).
  HandCompliance hand = hand_compliance_preset("sim_cartesian");
  double friction_safety = 1.25;     ///< sf >= 1: a plan keeps every friction use <= 1/sf
};

/// Throws std::invalid_argument naming the offending member (k < 1, no loads, fixed index out
/// of range or repeated, patches of the wrong size, bad angles, a hand that does not match k,
/// friction safety below 1).
void check_synthesis_problem(const SynthesisProblem& p);

/// The grasp model of contacts at the given surface points (in contact order).
GraspModel make_grasp_model(const SynthesisProblem& p, const std::vector<SurfacePoint>& points);

/// True when a surface point with outward normal n_B may hold contact `index` (exclusion zones
/// and that contact's patch).
bool contact_allowed(const SynthesisProblem& p, int index, const Eigen::Vector3d& n_B);

/// contact_allowed on the point's normal, and the surface's own admissibility (a composite's
/// excluded parts and inner seams, Surface::admissible).
bool contact_allowed(const SynthesisProblem& p, const Surface& surface, int index, const SurfacePoint& sp);

/// The surface point of a fixed contact (throws std::invalid_argument for surface coordinates
/// on an object that is not a superquadric).
SurfacePoint fixed_contact_point(const SynthesisProblem& p, const Surface& surface, const FixedContact& f);

/// Relative tolerance of the designer's constraints on a layout an optimiser leaves: Ipopt's
/// constraint tolerance on the rows of contact_layout.hpp (distance rows are relative, normal
/// rows are cosines), so an optimum on a constraint's boundary is accepted, not thrown away.
inline constexpr double kLayoutTolerance = 1e-6;

/// Why a layout breaks a designer constraint (the minimum distance, the surface's
/// admissibility, an exclusion zone, a finger patch; each within kLayoutTolerance), in words
/// naming the contacts; empty when it meets them all.
std::string layout_violation(const SynthesisProblem& p, const std::vector<SurfacePoint>& points);

/// layout_violation(p, points) is empty.
bool layout_admissible(const SynthesisProblem& p, const std::vector<SurfacePoint>& points);

/// Smallest pairwise distance of the points [m] (inf for fewer than two).
double min_pairwise_distance_m(const std::vector<SurfacePoint>& points);

}  // namespace softgrasp

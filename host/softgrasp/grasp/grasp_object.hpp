#pragma once
// The object being grasped and the construction of one contact on it: where the contact's
// Hertz model (object curvature + fingertip sphere + both materials) and its damage limit as a
// normal-force bound come from. Shared by `eval` (contacts given) and synthesis (contacts
// moving over the surface), so both compute a contact the same way.

#include <memory>
#include <optional>
#include <string>

#include "softgrasp/contact/material.hpp"
#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/geometry/surface.hpp"
#include "softgrasp/grasp/grasp_eval.hpp"

namespace softgrasp {

/// The object: shape, and what is known of its material, mass, friction and damage limit.
struct GraspObject {
  std::string name = "custom";
  Superquadric shape;                       ///< the shape, unless `surface` is set
  /// A shape other than one superquadric (mesh/mesh_surface.hpp, geometry/composite_surface.hpp);
  /// when set it is the object's surface and `shape` is not used. Read it via object_surface().
  std::shared_ptr<const Surface> surface;
  std::optional<ElasticMaterial> material;  ///< unknown: no Hertz quantities, no pressure limit
  std::optional<double> mass_kg;
  std::optional<double> mu;                 ///< default friction of its contacts
  DamageLimit damage;
};

/// The object's surface: `surface` when set, else its superquadric `shape`.
std::shared_ptr<const Surface> object_surface(const GraspObject& object);

/// Contact on the surface point `sp` of `object` (push direction = -sp.n_B), fingertip `tip`.
/// Builds the Hertz model when the materials allow it (at least one elastic body) and sets the
/// damage force limit min(max_normal_force_N, force at which the Hertz peak pressure reaches
/// max_pressure_Pa). Throws std::invalid_argument for a soft contact without Hertz data, or a
/// pressure limit without material.
GraspContact make_surface_contact(const GraspObject& object, const Fingertip& tip, const SurfacePoint& sp,
                                  double mu, ContactModel model);

/// Contact at an explicit point and push direction; curvature taken at the closest surface
/// point of `object` when given (else no Hertz data: point contact only).
GraspContact make_point_contact(const GraspObject* object, const Fingertip& tip, const Eigen::Vector3d& p_B_m,
                                const Eigen::Vector3d& push_dir_B, double mu, ContactModel model);

}  // namespace softgrasp

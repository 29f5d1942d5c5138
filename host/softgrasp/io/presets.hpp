#pragma once
// Built-in objects and fingertips, each number with its source (docs/sources.md lists the published figures they come from).
// Organic matter varies with cultivar, ripeness and temperature: a preset states one value
// and the published range it was picked from, so users know what to measure (`softgrasp fit`).

#include <string>
#include <vector>

#include "softgrasp/contact/material.hpp"
#include "softgrasp/geometry/superquadric.hpp"
#include "softgrasp/grasp/grasp_object.hpp"

namespace softgrasp {

/// A value's provenance, shown by `softgrasp presets`.
struct Sourced {
  std::string field;   ///< schema field name ("material.E_Pa")
  std::string value;   ///< as printed, SI units
  std::string source;  ///< publication, range it was picked from
};

struct ObjectPreset {
  std::string name;         ///< key used in files: `preset: apple`
  std::string description;
  Superquadric shape;
  ElasticMaterial material;
  double mass_kg = 0;
  double mu = 0.5;          ///< friction coefficient against the fingertip
  DamageLimit damage;
  std::vector<Sourced> sources;
};

struct FingertipPreset {
  std::string name;
  std::string description;
  Fingertip tip;
  std::vector<Sourced> sources;
};

const std::vector<ObjectPreset>& object_presets();
const std::vector<FingertipPreset>& fingertip_presets();

/// nullptr when unknown.
const ObjectPreset* find_object_preset(const std::string& name);
const FingertipPreset* find_fingertip_preset(const std::string& name);

/// The preset as the object the analysis and synthesis use (every value known).
GraspObject grasp_object(const ObjectPreset& preset);

/// The fingertip used when a file names none.
inline constexpr const char* kDefaultFingertip = "dragon_skin_30";

}  // namespace softgrasp

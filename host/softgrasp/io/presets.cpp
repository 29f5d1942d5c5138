#include "softgrasp/io/presets.hpp"

namespace softgrasp {
namespace {

std::vector<ObjectPreset> make_object_presets() {
  std::vector<ObjectPreset> v;
  {
    ObjectPreset p;
    p.name = "apple";
    p.description = "Apple, Fuji-sized (~80 mm), near-spherical";
    p.shape = make_superquadric({0.040, 0.040, 0.038}, 1.0, 1.0);
    p.material = make_elastic(2.0e6, 0.385);
    p.mass_kg = 0.230;
    p.mu = 0.36;
    p.damage.max_pressure_Pa = 0.29e6;
    p.damage.max_normal_force_N = 24.3;
    p.sources = {
        {"semi_axes_m", "0.040 0.040 0.038", "Fuji ~80 mm; the apple row of docs/sources.md"},
        {"mass_kg", "0.230", "200-270 g range (Fuji); Agriculture 16:178 (2026)"},
        {"material.E_Pa", "2.0e6", "0.8-3.05 MPa, Selcuk J. Agric. Food Sci. 2(3) 1992 (Golden Delicious, Starking, Amasya)"},
        {"material.nu", "0.385", "0.38-0.39, Selcuk J. Agric. Food Sci. 2(3) 1992"},
        {"mu", "0.36", "static, lowest published surface (steel 0.36; glass 0.49, plywood 0.51), CIGR J. (Golab)"},
        {"damage.max_pressure_Pa", "0.29e6", "flesh failure stress, Food & Machinery 31(5)"},
        {"damage.max_normal_force_N", "24.3", "quasi-static damage force (Red Fuji), Agriculture 16:178 (2026)"},
    };
    v.push_back(p);
  }
  {
    ObjectPreset p;
    p.name = "sweet_pepper";
    p.description = "Sweet pepper, blocky type (~80 mm broad, ~90 mm long), superellipsoid";
    p.shape = make_superquadric({0.040, 0.040, 0.045}, 0.8, 0.6);
    p.material = make_elastic(11.5e6, 0.295);
    p.mass_kg = 0.180;
    p.mu = 0.36;
    p.damage.max_pressure_Pa = 0.25e6;
    p.sources = {
        {"semi_axes_m", "0.040 0.040 0.045", "76-89 mm broad, up to 102 mm long, Purdue NewCrop"},
        {"exponents", "0.8 0.6", "superellipsoid fits with exponents 0.3-0.9, Marangoz et al. CASE 2022; Lehnert et al. ICRA 2016"},
        {"mass_kg", "0.180", "120-250 g; the blocky sweet pepper row of docs/sources.md"},
        {"material.E_Pa", "11.5e6", "no published E for blocky types; Capsicum annuum type, Front. Plant Sci. 16:1542262 (2025)"},
        {"material.nu", "0.295", "jbengksam (AR Legend red pepper)"},
        {"mu", "0.36", "against plastic; the blocky sweet pepper row of docs/sources.md"},
        {"damage.max_pressure_Pa", "0.25e6", "radial compressive strength (line pepper); the blocky sweet pepper row of docs/sources.md"},
    };
    v.push_back(p);
  }
  {
    ObjectPreset p;
    p.name = "tomato";
    p.description = "Tomato, round (~80 mm), slightly oblate";
    p.shape = make_superquadric({0.040, 0.040, 0.033}, 1.0, 1.0);
    p.material = make_elastic(0.4e6, 0.3);
    // No published mass was found: water density times the ellipsoid's volume
    // (4/3 pi 40*40*33 mm^3 = 221 cm^3), tomato being ~0.95-1.0 g/cm^3 (not sourced here).
    p.mass_kg = 0.221;
    p.mu = 0.18;
    p.damage.max_pressure_Pa = 100e3;
    p.damage.max_normal_force_N = 9.2;
    p.sources = {
        {"semi_axes_m", "0.040 0.040 0.033", "65-95 mm; the tomato row of docs/sources.md"},
        {"mass_kg", "0.221", "volume x 1000 kg/m^3 (assumed: no published mass found)"},
        {"material.E_Pa", "0.4e6", "Mu et al. IROS 2019 via DiSECt"},
        {"material.nu", "0.3", "Mu et al. IROS 2019 via DiSECt"},
        {"mu", "0.18", "Mu et al. IROS 2019 via DiSECt"},
        {"damage.max_pressure_Pa", "1.0e5", "puncture ~100 kPa, Agriculture 13:2201 (2023)"},
        {"damage.max_normal_force_N", "9.2", "puncture force, Agriculture 13:2201 (2023)"},
    };
    v.push_back(p);
  }
  {
    ObjectPreset p;
    p.name = "proposal_ellipsoid";
    p.description = "The proposal's simulated ellipsoid (appendix A.5, Table A.1)";
    p.shape = make_superquadric({0.050, 0.070, 0.100}, 1.0, 1.0);
    p.material = make_elastic_from_shear(0.6e6, 0.4);
    p.mass_kg = 1.0;
    p.mu = 0.5;
    p.sources = {
        {"semi_axes_m", "0.050 0.070 0.100", "research proposal, appendix A.5"},
        {"mass_kg", "1.0", "research proposal, Table A.1"},
        {"material.G_Pa", "0.6e6", "research proposal, Table A.1 (E = 2G(1+nu) = 1.68e6 Pa)"},
        {"material.nu", "0.4", "research proposal, Table A.1"},
        {"mu", "0.5", "not given (Table A.1's 0.01 is a torsional viscosity): assumed"},
        {"damage", "none", "not given in the proposal"},
    };
    v.push_back(p);
  }
  return v;
}

std::vector<FingertipPreset> make_fingertip_presets() {
  std::vector<FingertipPreset> v;
  v.push_back({"dragon_skin_30", "Hemispherical silicone tip, Smooth-On Dragon Skin 30, 12.5 mm radius",
               Fingertip{0.0125, make_elastic(0.9e6, 0.49)},
               {{"radius_m", "0.0125", "half-sphere on a Nano25 F/T sensor (25 mm), proposal 3.5.2"},
                {"material.E_Pa", "0.9e6", "Yeoh fit initial modulus of the Smooth-On datasheet's curve"},
                {"material.nu", "0.49", "silicone 0.45-0.49 (assumed)"}}});
  v.push_back({"ecoflex_00_30", "Hemispherical silicone tip, Smooth-On Ecoflex 00-30, 12.5 mm radius",
               Fingertip{0.0125, make_elastic(50e3, 0.49)},
               {{"radius_m", "0.0125", "half-sphere on a Nano25 F/T sensor (25 mm), proposal 3.5.2"},
                {"material.E_Pa", "50e3", "Yeoh fit initial modulus of the Smooth-On datasheet's curve"},
                {"material.nu", "0.49", "silicone 0.45-0.49 (assumed)"}}});
  v.push_back({"rigid", "Rigid hemispherical tip (3D-printed hard resin), 12.5 mm radius",
               Fingertip{0.0125, rigid_material()},
               {{"radius_m", "0.0125", "half-sphere on a Nano25 F/T sensor (25 mm), proposal 3.5.2"},
                {"material", "rigid", "idealisation: all compliance in the object"}}});
  return v;
}

}  // namespace

const std::vector<ObjectPreset>& object_presets() {
  static const std::vector<ObjectPreset> presets = make_object_presets();
  return presets;
}

const std::vector<FingertipPreset>& fingertip_presets() {
  static const std::vector<FingertipPreset> presets = make_fingertip_presets();
  return presets;
}

GraspObject grasp_object(const ObjectPreset& p) {
  GraspObject o;
  o.name = p.name;
  o.shape = p.shape;
  o.material = p.material;
  o.mass_kg = p.mass_kg;
  o.mu = p.mu;
  o.damage = p.damage;
  return o;
}

const ObjectPreset* find_object_preset(const std::string& name) {
  for (const auto& p : object_presets()) if (p.name == name) return &p;
  return nullptr;
}

const FingertipPreset* find_fingertip_preset(const std::string& name) {
  for (const auto& p : fingertip_presets()) if (p.name == name) return &p;
  return nullptr;
}

}  // namespace softgrasp

// Tests for fit/indentation: the geometry factor against the circular closed form and Greenwood's
// equivalent radius, and the conversions from effective moduli back to the fruit's own, checked
// by a round trip through the core's effective_modulus_Pa / effective_shear_modulus_Pa.
#include "sg_test.hpp"

#include "softgrasp/common/error.hpp"
#include "softgrasp/fit/indentation.hpp"

using namespace softgrasp;

static void geometry_factor(void** /*state*/) {
  IndentationGeometry g;
  g.object_radius1_m = g.object_radius2_m = 0.04;
  SG_ASSERT_REL(hertz_geometry_factor(indentation_gap(g)), 4.0 / 3.0 * std::sqrt(0.04), 1e-9);
  g.indenter_radius_m = 0.01;  // 1/R = 1/0.04 + 1/0.01
  SG_ASSERT_REL(hertz_geometry_factor(indentation_gap(g)), 4.0 / 3.0 * std::sqrt(0.008), 1e-9);
  IndentationGeometry flat;
  flat.indenter_radius_m = 0.005;  // a hemisphere on a flat sample
  SG_ASSERT_REL(hertz_geometry_factor(indentation_gap(flat)), 4.0 / 3.0 * std::sqrt(0.005), 1e-9);
  // Elliptical: within 1 % of Greenwood's sqrt(R1 R2) at R2/R1 = 1.5.
  IndentationGeometry e;
  e.object_radius1_m = 0.04;
  e.object_radius2_m = 0.06;
  SG_ASSERT_REL(hertz_geometry_factor(indentation_gap(e)), 4.0 / 3.0 * std::sqrt(std::sqrt(0.04 * 0.06)), 0.01);
  // Contact radius at a penetration: a = sqrt(R delta) in the circular case.
  double a = 0, b = 0;
  contact_semi_axes_m(indentation_gap(g), 1e-4, a, b);
  SG_ASSERT_REL(a, std::sqrt(0.008 * 1e-4), 1e-9);
  SG_ASSERT_REL(b, a, 1e-9);
  try {
    indentation_gap(IndentationGeometry{});
    fail_msg("two flat bodies accepted");
  } catch (const InputError& ex) {
    assert_string_equal(ex.field().c_str(), "--object-radius-m");
  }
}

static void moduli_round_trip(void** /*state*/) {
  const ElasticMaterial apple = make_elastic(3e6, 0.35), tip = make_elastic(0.9e6, 0.49);
  SG_ASSERT_REL(object_E_from_E_star_Pa(effective_modulus_Pa(apple, rigid_material()), 0.35, rigid_material()), 3e6, 1e-12);
  SG_ASSERT_REL(object_E_from_E_star_Pa(effective_modulus_Pa(apple, tip), 0.35, tip), 3e6, 1e-12);
  SG_ASSERT_REL(object_G_from_G_star_Pa(effective_shear_modulus_Pa(apple, tip), 0.35, tip), apple.G_Pa(), 1e-12);
  SG_ASSERT_REL(object_G_from_G_star_Pa(apple.G_Pa() / (2 - 0.35), 0.35, rigid_material()), apple.G_Pa(), 1e-12);
  // A measured E* above the indenter's own is impossible.
  try {
    object_E_from_E_star_Pa(2e6, 0.35, tip);
    fail_msg("E* stiffer than the indenter accepted");
  } catch (const InputError& ex) {
    assert_string_equal(ex.field().c_str(), "--indenter-E-Pa");
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(geometry_factor),
      cmocka_unit_test(moduli_round_trip),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}

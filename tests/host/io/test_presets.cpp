// Tests for io/presets: every preset is present, sourced, and inside the published ranges of
// docs/sources.md.
#include "sg_test.hpp"

#include <string>

#include "softgrasp/io/presets.hpp"

using namespace softgrasp;

static bool has_source(const ObjectPreset& p, const std::string& field) {
  for (const auto& s : p.sources) if (s.field == field && !s.source.empty()) return true;
  return false;
}

static void the_four_objects_exist(void** /*state*/) {
  for (const char* n : {"apple", "sweet_pepper", "tomato", "proposal_ellipsoid"})
    SG_ASSERT_TRUE_MSG(find_object_preset(n) != nullptr, "missing preset %s", n);
  assert_null(find_object_preset("banana"));
  assert_non_null(find_fingertip_preset(kDefaultFingertip));
}

static void every_number_has_a_source(void** /*state*/) {
  for (const auto& p : object_presets()) {
    for (const char* f : {"semi_axes_m", "mass_kg", "mu"})
      SG_ASSERT_TRUE_MSG(has_source(p, f), "%s: no source for %s", p.name.c_str(), f);
    SG_ASSERT_TRUE_MSG(has_source(p, "material.E_Pa") || has_source(p, "material.G_Pa"), "%s: no modulus source", p.name.c_str());
  }
  for (const auto& t : fingertip_presets()) assert_false(t.sources.empty());
}

static void values_inside_published_ranges(void** /*state*/) {
  const ObjectPreset* a = find_object_preset("apple");
  assert_true(a->material.E_Pa >= 0.8e6 && a->material.E_Pa <= 3.05e6);
  assert_true(a->material.nu >= 0.38 && a->material.nu <= 0.39);
  assert_true(a->mass_kg >= 0.200 && a->mass_kg <= 0.270);
  SG_ASSERT_NEAR(a->damage.max_normal_force_N, 24.3, 0);
  const ObjectPreset* e = find_object_preset("proposal_ellipsoid");
  // Table A.1: G = 0.6 MPa, nu = 0.4, 1 kg, semi-axes 50/70/100 mm.
  SG_ASSERT_REL(e->material.G_Pa(), 0.6e6, 1e-12);
  SG_ASSERT_NEAR(e->mass_kg, 1.0, 0);
  SG_ASSERT_NEAR(e->shape.semi_axes_m[2], 0.100, 0);
  const ObjectPreset* p = find_object_preset("sweet_pepper");
  assert_true(p->shape.e1 >= 0.3 && p->shape.e1 <= 0.9 && p->shape.e2 >= 0.3 && p->shape.e2 <= 0.9);
  const ObjectPreset* t = find_object_preset("tomato");
  // Its mass is water density times its volume (documented assumption).
  SG_ASSERT_REL(t->mass_kg, 1000.0 * volume_m3(t->shape), 0.01);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_four_objects_exist),
      cmocka_unit_test(every_number_has_a_source),
      cmocka_unit_test(values_inside_published_ranges),
  };
  return cmocka_run_group_tests_name("io/presets", tests, nullptr, nullptr);
}

// The spec fields added with the presets: field.start_time_s / ramp_time_s / tilt_deg and
// geometry.lammps_data.mass_source (validation with the field path and range, translation).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/model/magnetic_load.h"
#include "spec/presets.h"
#include "spec_test_util.h"

namespace metachron::spec {
namespace {

using namespace testing;

TEST(PresetFields, FieldProgramTranslates) {
  JobSpec s = make_preset("single-cilium-90");
  apply_override(s, "field.start_time_s=0.3");
  apply_override(s, "field.ramp_time_s=0.5");
  apply_override(s, "field.tilt_deg=5");
  const Scene scene = to_scene(s);
  EXPECT_DOUBLE_EQ(scene.field.start_ms, 300);
  EXPECT_DOUBLE_EQ(scene.field.ramp_ms, 500);
  EXPECT_DOUBLE_EQ(scene.field.tilt_rad, 5 * std::numbers::pi / 180);
  // Off during the relaxation; half strength half-way up the ramp, at the initial angle (0).
  EXPECT_EQ(norm(field_vector(scene.field, 299.0)), 0.0);
  EXPECT_NEAR(norm(field_vector(scene.field, 550.0)), 0.02, 1e-12);
  EXPECT_NEAR(field_angle(scene.field, 300.0), 0.0, 1e-15);
  // The tilt gives the field a y component once it has turned away from +x.
  EXPECT_LT(field_vector(scene.field, 3300.0).y, 0.0);
}

TEST(PresetFields, BadValuesNameTheFieldAndRange) {
  JobSpec s = make_preset("single-cilium-90");
  apply_override(s, "field.start_time_s=-1");
  apply_override(s, "field.ramp_time_s=2e4");
  apply_override(s, "field.tilt_deg=91");
  const auto e = validate(s);
  EXPECT_TRUE(has_error(e, "field.start_time_s", "-1 must be >= 0"));
  EXPECT_TRUE(has_error(e, "field.ramp_time_s", "20000 must be <= 10000"));
  EXPECT_TRUE(has_error(e, "field.tilt_deg", "[-90, 90]"));
}

TEST(PresetFields, MassSourceNeedsFileCoefficients) {
  REQUIRE_REFERENCE();
  JobSpec s = make_preset("rolling", {::metachron::testing::reference_dir()});
  EXPECT_TRUE(validate(s).empty()) << describe(validate(s));
  apply_override(s, "geometry.lammps_data.use_file_coefficients=false");
  EXPECT_TRUE(has_error(validate(s), "geometry.lammps_data.mass_source",
                        "DENSITY_QUANTISED needs use_file_coefficients = true"));
  // Unquantised lumped masses: the exact lumped total of the 8x1 mesh at density 2000.
  s = make_preset("rolling", {::metachron::testing::reference_dir()});
  apply_override(s, "geometry.lammps_data.mass_source=DENSITY_LUMPED");
  const Scene scene = to_scene(s);
  double total = 0;
  for (double m : scene.file->node_masses()) total += m;
  EXPECT_NEAR(total, 152.227, 5e-4);  // docs/model.md §6: exact total 152.227
}

}  // namespace
}  // namespace metachron::spec

// The imported presets' loads against the decks' own per-node force files: magnetic nodal
// forces at the files' field direction (+x) are the deck's scale factor s times the file
// (the deck multiplies the files by s: single 2, metachronal 1.2, crawling 0.45;
// docs/model.md §7.3), and gravity is gravity.txt (reversed for the upside-down metachronal
// carpet).
// Also: the re-derived masses of DENSITY_QUANTISED reproduce the files' masses and the
// rolling deck's (docs/model.md §6).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "core/model/compile.h"
#include "spec/file_masses.h"
#include "spec/presets.h"
#include "spec_test_util.h"

namespace metachron::spec {
namespace {

using namespace testing;

struct ForceCase {
  const char* preset;
  const char* force_prefix;  // <prefix>force{x,y,z}.txt
  const char* gravity;
  double s;                  // the deck's scale factor on the files
  double gravity_sign;       // +1: the model's gravity force is gravity.txt
};

const ForceCase kCases[] = {
    {"single-cilium-0", "single_cilium/angle0_", "single_cilium/gravity.txt", 2.0, 1},
    {"single-cilium-90", "single_cilium/angle90_", "single_cilium/gravity.txt", 2.0, 1},
    {"wave-antiplectic", "metachronal_antiplectic/", "metachronal_antiplectic/gravity.txt", 1.2, -1},
    {"crawl-anti-0d", "crawling/anti_0d_", "crawling/gravity.txt", 0.45, 1},
    {"crawl-anti-6d", "crawling/anti_6d_", "crawling/gravity.txt", 0.45, 1},
    {"crawl-sym-6d", "crawling/sym_6d_", "crawling/gravity.txt", 0.45, 1},
};

std::vector<double> file_values(const std::string& rel, const HexMesh& mesh) {
  return atom_file_values(read_atom_file(reference(rel)), mesh, rel);
}

TEST(PresetsReference, MagneticAndGravityLoadsEqualTheDeckFiles) {
  REQUIRE_REFERENCE();
  for (const auto& c : kCases) {
    SCOPED_TRACE(c.preset);
    const JobSpec spec = make_preset(c.preset, {::metachron::testing::reference_dir()});
    const Model m = compile(to_scene(spec));
    // The files are forces for a field along +x; the model's force is weight * B.
    const double b = spec.field().magnitude_t();
    const std::string p = c.force_prefix;
    const auto fx = file_values(p + "forcex.txt", m.mesh), fy = file_values(p + "forcey.txt", m.mesh),
               fz = file_values(p + "forcez.txt", m.mesh), g = file_values(c.gravity, m.mesh);
    const auto& q = m.magnetic.weight();
    double worst_m = 0, worst_g = 0, largest = 0;
    for (int i = 0; i < m.node_count; ++i) {
      worst_m = std::max({worst_m, std::abs(q[i] * b - c.s * fx[i]), std::abs(c.s * fy[i]),
                          std::abs(c.s * fz[i])});
      largest = std::max(largest, std::abs(c.s * fx[i]));
      worst_g = std::max(worst_g, std::abs(m.gravity_force[3 * i + 2] - c.gravity_sign * g[i]));
      EXPECT_EQ(m.gravity_force[3 * i], 0.0);
    }
    std::printf("%-17s magnetic max |model - s file| %.2e mN (largest %.4f), gravity %.2e mN\n",
                c.preset, worst_m, largest, worst_g);
    EXPECT_GT(largest, 1e-3);  // the comparison is not vacuous
    EXPECT_LT(worst_m, 1e-9) << "magnetic, largest nodal force " << largest << " mN";
    EXPECT_LT(worst_g, 1e-10) << "gravity";
  }
}

// DENSITY_QUANTISED repeats the reference generator's masses: the files' masses for their own
// densities, and the rolling deck's masses (docs/model.md §6) for the metachronal mesh at 2000.
TEST(PresetsReference, QuantisedMassesReproduceTheDecks) {
  REQUIRE_REFERENCE();
  struct Case {
    const char* preset;
    double rho;
  };
  for (const Case& c : {Case{"single-cilium-0", 2390}, Case{"wave-antiplectic", 4000},
                        Case{"crawl-anti-6d", 3000}}) {
    SCOPED_TRACE(c.preset);
    JobSpec s = make_preset(c.preset, {::metachron::testing::reference_dir()});
    const Model file = compile(to_scene(s));
    s.mutable_geometry()->mutable_lammps_data()->set_mass_source(v1::LammpsData::DENSITY_QUANTISED);
    s.mutable_materials()->mutable_cilia()->set_density_kg_m3(c.rho);
    const Model derived = compile(to_scene(s));
    double worst = 0;
    for (int i = 0; i < file.node_count; ++i)
      worst = std::max(worst, std::abs(file.mass[i] - derived.mass[i]));
    EXPECT_LT(worst, 5e-9);  // the files print masses with 8 decimals
  }
  // Rolling: 9 mass types (docs/model.md §6), total 130.006.
  const Model roll = compile(to_scene(make_preset("rolling", {::metachron::testing::reference_dir()})));
  std::map<double, int> types;
  double total = 0;
  for (double m : roll.mass) {
    ++types[m];
    total += m;
  }
  const std::vector<std::pair<double, int>> table = {
      {0.00619599, 320}, {0.01864049, 748}, {0.03134189, 608}, {0.04373535, 662}, {0.05675146, 376},
      {0.06982964, 64},  {0.08490739, 117}, {0.09723535, 148}, {0.11068648, 144}};
  ASSERT_EQ(types.size(), table.size());
  size_t k = 0;
  for (const auto& [mass, count] : types) {
    EXPECT_NEAR(mass, table[k].first, 5e-9) << "type " << k + 1;
    EXPECT_EQ(count, table[k].second) << "type " << k + 1;
    ++k;
  }
  EXPECT_NEAR(total, 130.006, 5e-4);
  // Its gravity follows its masses.
  EXPECT_NEAR(roll.gravity_force[2], roll.mass[0] * -0.0098, 1e-15);
}

}  // namespace
}  // namespace metachron::spec

// The paper's qualitative results on reduced sizes (docs/validation.md has the full-size runs,
// bench/paper_checks.cpp). Reductions, each chosen so that a check takes well under a minute on
// one core and stays quasi-static: a 1.2-s field period instead of 12 s (the cilia's first
// bending mode is ~60 Hz and the drag time 1 ms, so a snap settles in ~10-20 ms), no thermal
// noise (deterministic), coarser native meshes, fewer cilia, and no cilium-cilium contact in
// the carpet (its Hooke stiffness sets the explicit step there: 4x the cost).
#include <gtest/gtest.h>

#include <numbers>

#include "validation/paper_runs.h"

namespace metachron::paper {
namespace {

constexpr double kDeg = 180 / std::numbers::pi;

// Fast, deterministic settings shared by the reduced checks.
std::vector<std::string> reduced(double duration_s) {
  return {"field.rotation_rate_deg_per_s=300", "solver.temperature_j=0",
          "solver.duration_s=" + std::to_string(duration_s), "output.frame_interval_s=0.005"};
}

// A single cilium, 8-gon cross-section, 10 layers; two field cycles, the second one analysed
// (the first starts from the straight cilium). The 5 deg tilt of the rotation plane decides
// the side to which the cilium snaps when the field passes antiparallel to its magnetization;
// without it round-off decides (thermal noise does in the deck), and the x-z projection is the
// same for either side.
PathShape single_cilium_shape(const std::string& preset_name) {
  auto sets = reduced(2.4);
  sets.push_back("geometry.single_cilium.mesh_size_m=0.0004");
  sets.push_back("field.tilt_deg=5");
  const Run r = run_spec(preset(preset_name, sets));
  const PathShape s = path_shape(tip_path_xz(r, 0, r.period_ms));
  std::printf("%s: %d crossings (%d significant), lobes", preset_name.c_str(), s.crossings,
              s.significant_crossings);
  for (size_t k = 0; k < s.lobe_areas.size(); ++k) std::printf(" %.3f mm2 (w %d)", s.lobe_areas[k], s.lobe_winding[k]);
  std::printf(", %.1f s\n", r.wall_seconds);
  return s;
}

// Paper Fig. 2: magnetization along the axis -> a "D": one loop, the effective stroke's arc
// above and the snap's chord below, no self-crossing.
TEST(PaperPhysics, SingleCilium90TipPathIsAD) {
  const PathShape s = single_cilium_shape("single-cilium-90");
  EXPECT_EQ(s.significant_crossings, 0);
  ASSERT_EQ(s.lobe_areas.size(), 1u);
  EXPECT_GT(s.lobe_areas[0], 5.0);  // mm^2: a full stroke, not a thin crescent
}

// Paper Fig. 2: magnetization across the axis -> an "8": two lobes, one each side, joined at
// the top where the cilium passes upright twice per cycle.
TEST(PaperPhysics, SingleCilium0TipPathIsAnEight) {
  const PathShape s = single_cilium_shape("single-cilium-0");
  ASSERT_EQ(s.lobe_areas.size(), 2u);
  const double total = s.lobe_areas[0] + s.lobe_areas[1];
  EXPECT_GT(s.lobe_areas[1], 0.2 * total);  // two comparable lobes
  EXPECT_GE(s.significant_crossings, 1);    // the neck between them
}

// Paper Fig. 3: the wave travels +x for the symplectic and -x for the antiplectic pattern,
// read from which cilium is upright next; the tips' phase step is the magnetization's 42.5 deg.
WaveDirection carpet_wave(const std::string& preset_name) {
  auto sets = reduced(1.5);
  for (const char* s : {"geometry.carpet.mesh_size_m=0.0008", "geometry.carpet.cilia_count=5",
                        "contact.self.enabled=false"})
    sets.push_back(s);
  const Run r = run_spec(preset(preset_name, sets));
  // One full cycle after the first quarter (the start from rest).
  const WaveDirection w = wave(r, 0.25 * r.period_ms, 1.25 * r.period_ms);
  std::printf("%s: next upright +1: %d, -1: %d, phase step %.1f deg, %.1f s\n", preset_name.c_str(),
              w.next_plus, w.next_minus, w.phase_step * kDeg, r.wall_seconds);
  return w;
}

TEST(PaperPhysics, SymplecticWaveTravelsPlusX) {
  const WaveDirection w = carpet_wave("wave-symplectic");
  EXPECT_EQ(w.direction(), +1);
  EXPECT_NEAR(w.phase_step * kDeg, 42.5, 15);
}

TEST(PaperPhysics, AntiplecticWaveTravelsMinusX) {
  const WaveDirection w = carpet_wave("wave-antiplectic");
  EXPECT_EQ(w.direction(), -1);
  EXPECT_NEAR(w.phase_step * kDeg, -42.5, 15);
}

}  // namespace
}  // namespace metachron::paper

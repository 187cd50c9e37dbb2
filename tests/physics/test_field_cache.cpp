// The explicit solvers' cache of the sources' field (field.source_reach_m, core/field/field_load.h
// FieldCache) on a run: a reduced crawler on the floor with a block magnet dragged under it, the
// multi-rate step with and without the cache from one state. The
// cache's error is the gradient's over the reach (7e-5 of the largest magnetic force at 5 µm,
// tests/core FieldCache.*); on the run it must stay far below what the step and the noise do.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/model/compile.h"
#include "core/solver/multirate_verlet.h"
#include "spec/presets.h"
#include "spec/spec_io.h"
#include "spec/translate.h"

namespace metachron {
namespace {

v1::JobSpec dragged_magnet(const char* temperature_j, const char* reach) {
  v1::JobSpec s = spec::make_preset("crawl-anti-0d", {""});
  for (const char* a : {"geometry.carpet.cilia_count=3", "geometry.carpet.mesh_size_m=0.0008", "field.magnitude_t=0",
                        "field.rotation_rate_deg_per_s=0", "solver.time_step_s=0", "solver.multi_rate=true",
                        "field.start_time_s=0", "contact.self.enabled=false"})
    spec::apply_override(s, a);
  spec::apply_override(s, std::string("solver.temperature_j=") + temperature_j);
  spec::apply_override(s, std::string("field.source_reach_m=") + reach);
  auto* b = s.mutable_field()->add_sources()->mutable_block_magnet();
  b->mutable_size_m()->set_x(0.01), b->mutable_size_m()->set_y(0.01), b->mutable_size_m()->set_z(0.005);
  b->mutable_center_m()->set_x(0.004), b->mutable_center_m()->set_y(0.002), b->mutable_center_m()->set_z(-0.008);
  b->mutable_remanence_t()->set_z(1.3);
  // dragged 1 mm along x in 20 ms (50 mm/s): the cache's frame moves with it
  auto* seg = s.mutable_field()->mutable_sources(0)->mutable_program()->add_segments();
  seg->set_duration_s(0.02);
  seg->mutable_move_to_m()->set_x(0.005), seg->mutable_move_to_m()->set_y(0.002), seg->mutable_move_to_m()->set_z(-0.008);
  return s;
}

double rms_gap(const State& a, const State& b) {
  double sum = 0;
  for (size_t q = 0; q < a.x.size(); ++q) sum += (a.x[q] - b.x[q]) * (a.x[q] - b.x[q]);
  return std::sqrt(3 * sum / static_cast<double>(a.x.size()));
}

// Without noise, so that the runs differ by the cache alone (with the decks' noise two runs that
// differ by any rounding part by ~0.02 mm RMS in 10 ms here, whatever the reach: that is the
// ensemble test's matter, docs/fields.md).
TEST(FieldCache, ARunWithTheCacheFollowsTheRunWithout) {
  double gaps[2];
  int k = 0;
  for (const char* reach : {"5e-6", "5e-7"}) {
    const Model m = compile(spec::to_scene(dragged_magnet("0", reach)));
    ASSERT_GT(m.source_reach, 0);
    MultiRateVerlet cached(m, true), fresh(m, false);
    State a = initial_state(m), b = initial_state(m);
    const double end = 10;  // ms
    cached.advance_to(a, end);
    fresh.advance_to(b, end);
    const double moved = rms_gap(b, initial_state(m));
    const double gap = gaps[k++] = rms_gap(a, b);
    std::printf("[ field cache ] reach %s m: after %g ms nodes moved %.4f mm RMS; with the cache %.3g mm RMS "
                "from the run without (%.2g of the motion)\n",
                reach, end, moved, gap, gap / moved);
    EXPECT_GT(moved, 0.1) << "the magnet must pull the robot";
    EXPECT_LT(gap, 1e-3 * moved);  // measured 1.4e-4 at 5 um, 5.1e-5 at 0.5 um
  }
  EXPECT_LT(gaps[1], gaps[0]) << "a shorter reach comes closer";
}

}  // namespace
}  // namespace metachron

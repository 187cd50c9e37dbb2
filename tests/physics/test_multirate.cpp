// The multi-rate explicit step (solver.multi_rate, core/solver/multirate_verlet.h) against the
// single-rate one on a reduced crawler (3 cilia, coarse native mesh): the same landing and
// contact without noise, the same kinetic temperature of the floor nodes with the decks' noise,
// the same bits for any thread count. docs/solvers.md has the full-size ensemble comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "validation/paper_runs.h"
#include "validation/seed_scatter.h"
#include "core/solver/integrator.h"
#include "core/solver/multirate_verlet.h"

namespace metachron {
namespace {
using namespace metachron::paper;

std::vector<std::string> crawler_sets(bool multi_rate, const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"field.rotation_rate_deg_per_s=300", "solver.duration_s=0.05",
                                   "output.frame_interval_s=0.002", "field.start_time_s=0.03",
                                   "geometry.carpet.mesh_size_m=0.0008", "geometry.carpet.cilia_count=3",
                                   "solver.time_step_s=0",
                                   std::string("solver.multi_rate=") + (multi_rate ? "true" : "false")};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return sets;
}

Run crawler(bool multi_rate, const std::vector<std::string>& extra = {}) {
  return run_spec(preset("crawl-anti-6d", crawler_sets(multi_rate, extra)));
}

TEST(MultiRate, LandsAndSticksLikeTheSingleRateStep) {
  const paper::Run single = crawler(false, {"solver.temperature_j=0"});
  const paper::Run multi = crawler(true, {"solver.temperature_j=0"});
  ASSERT_GT(multi.model.substeps, 1) << "the floor must be stiffer than the lattice on this deck";
  EXPECT_EQ(single.model.substeps, 1);
  EXPECT_NEAR(multi.model.fine_time_step * multi.model.substeps, multi.model.time_step, 1e-15);
  // The floor keeps its step, shortened by at most k steps per frame.
  EXPECT_LE(multi.model.fine_time_step, single.model.time_step);
  EXPECT_GT(multi.model.fine_time_step, single.model.time_step * (1 - 2e-3));
  ASSERT_EQ(single.frames.size(), multi.frames.size());
  double rms = 0, worst = 0;
  int count = 0, contact_single = 0, contact_multi = 0;
  for (size_t f = 0; f < single.frames.size(); ++f)
    for (size_t c = 0; c < single.frames[f].cilia.size(); ++c) {
      const double d = norm(single.frames[f].cilia[c].tip - multi.frames[f].cilia[c].tip);
      rms += d * d;
      worst = std::max(worst, d);
      ++count;
      contact_single += single.frames[f].cilia[c].contact_nodes;
      contact_multi += multi.frames[f].cilia[c].contact_nodes;
    }
  rms = std::sqrt(rms / count);
  std::printf("[ multi-rate ] %d sub-steps of %.3f us in %.3f us steps: %lld against %lld steps, tips %.2e mm rms "
              "(worst %.2e), contact node-frames %d against %d, band %.1f nodes, missed touch-downs %lld\n",
              multi.model.substeps, multi.model.fine_time_step * 1e3, multi.model.time_step * 1e3,
              (long long)multi.summary.steps, (long long)single.summary.steps, rms, worst, contact_multi, contact_single,
              multi.summary.mean_fine_nodes, (long long)multi.summary.missed_touchdowns);
  EXPECT_GT(contact_single, 0) << "the robot must land within the run";
  EXPECT_LT(rms, 2e-3);    // mm: 0.05 % of the 4-mm cilium
  EXPECT_LT(worst, 1e-2);  // mm
  EXPECT_NEAR(contact_multi, contact_single, 0.02 * contact_single + 2);
  EXPECT_EQ(multi.summary.missed_touchdowns, 0);
  EXPECT_LT(multi.summary.steps * 2, single.summary.steps);
}

// With the decks' noise the floor contact is a random process (the noise is what detaches the
// tips), so the two schemes are compared as ensembles: per noise seed, the mean number of
// nodes touching the floor and their mean kinetic energy per degree of freedom (in kT), sampled
// every lattice step over 20 ms after 25 ms of landing.
struct FloorStatistics {
  double touching = 0, temperature = 0;
};
FloorStatistics floor_statistics(bool multi_rate, int seed) {
  const Model m = compile(spec::to_scene(
      preset("crawl-anti-6d", crawler_sets(multi_rate, {"solver.seed=" + std::to_string(seed)}))));
  State s = initial_state(m);
  auto integ = make_integrator(m);
  integ->setup(s);
  integ->advance_to(s, 25);
  double energy = 0;
  std::int64_t touching = 0, steps = 0;
  while (s.time < 45) {
    integ->step(s);
    ++steps;
    for (int i = 0; i < m.node_count; ++i) {
      if (!s.wall.touching[i] || m.inv_mass[i] == 0) continue;
      ++touching;
      for (int d = 0; d < 3; ++d) energy += m.mass[i] * s.v[3 * i + d] * s.v[3 * i + d];
    }
  }
  return {double(touching) / double(steps), energy / (3.0 * double(touching)) / m.solver.temperature};
}

TEST(MultiRate, FloorContactStatisticsMatchTheSingleRateStep) {
  std::vector<double> touching[2], temperature[2];
  for (int multi : {0, 1})
    for (int seed : {1, 2, 3, 4}) {
      const FloorStatistics f = floor_statistics(multi != 0, seed);
      touching[multi].push_back(f.touching);
      temperature[multi].push_back(f.temperature);
    }
  const SameMean t = same_mean(scatter(touching[1]), scatter(touching[0]));
  const SameMean e = same_mean(scatter(temperature[1]), scatter(temperature[0]));
  std::printf("[ multi-rate ] 4 seeds: nodes touching %.2f against %.2f single-rate (Welch two-sided p %.2f), "
              "their <m v^2>/kT per dof %.4f against %.4f (p %.2f)\n",
              scatter(touching[1]).mean, scatter(touching[0]).mean, t.p, scatter(temperature[1]).mean,
              scatter(temperature[0]).mean, e.p);
  EXPECT_GT(scatter(touching[0]).mean, 5) << "the tips must be on the floor";
  EXPECT_GE(t.p, 0.05);
  EXPECT_GE(e.p, 0.05);
  EXPECT_NEAR(scatter(touching[1]).mean, scatter(touching[0]).mean, 0.25 * scatter(touching[0]).mean);
  EXPECT_NEAR(scatter(temperature[1]).mean, scatter(temperature[0]).mean, 0.25 * scatter(temperature[0]).mean);
}

TEST(MultiRate, ResultsDoNotDependOnThreadCount) {
  std::vector<double> x[2];
  for (int t : {1, 2}) {
    const Model m = compile(spec::to_scene(preset(
        "crawl-anti-6d", crawler_sets(true, {"solver.duration_s=0.025", "solver.threads=" + std::to_string(t)}))));
    ASSERT_GT(m.substeps, 1);
    const RunResult r = run(m, {});
    int touching = 0;
    for (auto c : r.final_state.wall.touching) touching += c;
    EXPECT_GT(touching, 0) << "the run must end with tips on the floor";
    x[t - 1] = r.final_state.x;
  }
  ASSERT_EQ(x[0].size(), x[1].size());
  for (size_t q = 0; q < x[0].size(); ++q) ASSERT_EQ(x[0][q], x[1][q]) << q;
}

TEST(MultiRate, OneRateWithoutAFloor) {
  const Model m =
      compile(spec::to_scene(preset("crawl-anti-6d", crawler_sets(true, {"contact.wall.enabled=false"}))));
  EXPECT_EQ(m.substeps, 1);
  EXPECT_EQ(make_integrator(m)->name(), "explicit-verlet");
}

}  // namespace
}  // namespace metachron

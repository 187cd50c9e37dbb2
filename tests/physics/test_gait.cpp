// validation/gait.h: the gait statistics of paper_checks gait on frames made by hand, and read back
// from result files written by ResultWriter.
#include <gtest/gtest.h>

#include <filesystem>

#include "validation/gait.h"
#include "core/observe/output.h"

namespace metachron::paper {
namespace {

TEST(Gait, NeighbouringCiliaOnTheFloorAreOneGroup) {
  EXPECT_EQ(contact_groups({0, 0, 0}), 0);
  EXPECT_EQ(contact_groups({3, 1, 0, 0, 2}), 2);
  EXPECT_EQ(contact_groups({1, 0, 1, 0, 1}), 3);
  EXPECT_EQ(contact_groups({1, 1, 1}), 1);
}

// Two cilia, period 1 s from t = 0, frames every 0.1 s over two cycles; the centroid moves 1 mm
// in each first half and stays in each second half.
std::vector<GaitFrame> made_up() {
  std::vector<GaitFrame> frames;
  for (int k = 0; k <= 20; ++k) {
    GaitFrame f;
    f.time_s = 0.1 * k;
    const double phase = f.time_s - std::floor(f.time_s + 1e-9);
    f.contact_nodes = {phase < 0.5 ? 2 : 0, phase < 0.5 ? 0 : 3};
    f.fx_n = {1e-3, -1e-3 * (k % 2)};
    f.tip_x_m = {0.001 * phase, 0.004 + 0.002 * phase};
    const int cycles = static_cast<int>(std::floor(f.time_s + 1e-9));
    f.centroid_x_m = 1e-3 * (cycles + std::min(phase, 0.5) * 2);
    frames.push_back(f);
  }
  return frames;
}

TEST(Gait, WindowStatistics) {
  const Gait g = analyse_gait(made_up(), 0.0, 1.0, 0.0, 2.0);
  EXPECT_EQ(g.frames, 21);
  EXPECT_EQ(g.groups.at(1), 21);  // one cilium at a time: one group
  EXPECT_DOUBLE_EQ(g.mean_groups, 1.0);
  ASSERT_EQ(g.mean_fx_n.size(), 2u);
  EXPECT_NEAR(g.mean_fx_n[0], 1e-3, 1e-15);
  EXPECT_NEAR(g.mean_fx_n[1], -1e-3 * 10 / 21, 1e-15);
  EXPECT_NEAR(g.tip_x_range_m[0], 0.0009, 1e-12);
  EXPECT_NEAR(g.tip_x_range_m[1], 0.0018, 1e-12);
  // Relative to the centroid, which moves 2 mm over the two cycles while the tips do not follow.
  EXPECT_NEAR(g.tip_x_body_range_m[0], 0.0020, 1e-12);
  EXPECT_NEAR(g.tip_x_body_range_m[1], 0.0028, 1e-12);
  EXPECT_EQ(g.cycles, 2);
  EXPECT_NEAR(g.first_half_m, 2e-3, 1e-12);
  EXPECT_NEAR(g.second_half_m, 0.0, 1e-12);
}

TEST(Gait, CrawlOfEachWholeCycle) {
  const std::vector<double> crawl = crawl_per_cycle(made_up(), 0.0, 1.0);
  ASSERT_EQ(crawl.size(), 2u);  // 2.0 s of frames: two whole cycles
  EXPECT_NEAR(crawl[0], 1e-3, 1e-12);
  EXPECT_NEAR(crawl[1], 1e-3, 1e-12);
  // From 0.3 s only one whole cycle fits before the last frame, and it straddles the stall.
  const std::vector<double> late = crawl_per_cycle(made_up(), 0.3, 1.0);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_NEAR(late[0], 1e-3, 1e-12);
  EXPECT_TRUE(crawl_per_cycle({}, 0.0, 1.0).empty());
}

TEST(Gait, ReadsARunFolder) {
  const auto dir = std::filesystem::temp_directory_path() / "metachron_gait_test";
  std::filesystem::remove_all(dir);
  {
    ResultWriter w(dir.string());
    for (const auto& g : made_up()) {
      Frame f;
      f.index = static_cast<std::int64_t>(std::llround(g.time_s * 10));
      f.time = g.time_s * 1e3;
      f.centroid = {g.centroid_x_m * 1e3, 0, 0};
      for (size_t c = 0; c < 2; ++c) {
        CiliumFrame cf;
        cf.tip = {g.tip_x_m[c] * 1e3, 0, 0};
        cf.contact_force = {g.fx_n[c] * 1e3, 0, 0};
        cf.contact_nodes = g.contact_nodes[c];
        f.cilia.push_back(cf);
      }
      w.write_frame(f);
    }
    w.flush();
  }
  const auto frames = read_gait_frames(dir.string());
  ASSERT_EQ(frames.size(), 21u);
  const Gait a = analyse_gait(frames, 0.0, 1.0, 0.0, 2.0), b = analyse_gait(made_up(), 0.0, 1.0, 0.0, 2.0);
  EXPECT_EQ(a.groups, b.groups);
  EXPECT_NEAR(a.first_half_m, b.first_half_m, 1e-12);
  EXPECT_NEAR(a.tip_x_range_m[1], b.tip_x_range_m[1], 1e-12);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace metachron::paper

// The implicit solver with the adhesive DMT floor and friction against the explicit one, on a
// reduced crawler (3 cilia, coarse mesh, 1.2-s field period): the robot lands, sticks and is
// driven by the field; tips and centroid follow the explicit solver's. docs/solvers.md has the
// full-size comparison (bench/bench_solvers).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "bench/paper_runs.h"

namespace metachron {
namespace {
using namespace metachron::paper;

Run crawler(const char* method) {
  return run_spec(preset("crawl-anti-6d", {"field.rotation_rate_deg_per_s=300", "solver.temperature=0",
                                           "solver.duration_s=0.15", "output.frame_interval_s=0.005",
                                           "field.start_time_s=0.03", "geometry.carpet.mesh_size_m=0.0008",
                                           "geometry.carpet.cilia_count=3", "contact.self.enabled=false",
                                           std::string("solver.method=") + method}));
}

TEST(ImplicitContact, FollowsTheExplicitSolverOnTheAdhesiveFloor) {
  const paper::Run e = crawler("EXPLICIT");
  const paper::Run i = crawler("IMPLICIT");
  ASSERT_EQ(e.frames.size(), i.frames.size());
  double worst = 0, sum2 = 0;
  int count = 0;
  for (size_t f = 0; f < e.frames.size(); ++f)
    for (size_t c = 0; c < e.frames[f].cilia.size(); ++c) {
      const double d = norm(e.frames[f].cilia[c].tip - i.frames[f].cilia[c].tip);
      worst = std::max(worst, d);
      sum2 += d * d;
      ++count;
    }
  const double rms = std::sqrt(sum2 / count);
  const Frame& le = e.frames.back();
  const Frame& li = i.frames.back();
  std::printf("[ implicit+floor ] tips: rms %.4f mm, worst %.4f mm; centroid dx explicit %.5f implicit %.5f mm; "
              "contact nodes %d / %d; %lld vs %lld steps, %.1f s vs %.1f s\n",
              rms, worst, le.centroid.x - e.frames.front().centroid.x, li.centroid.x - i.frames.front().centroid.x,
              le.cilia[0].contact_nodes, li.cilia[0].contact_nodes, (long long)e.summary.steps,
              (long long)i.summary.steps, e.wall_seconds, i.wall_seconds);
  // It landed and stays attached with the same nodes.
  EXPECT_GT(li.cilia[0].contact_nodes, 0);
  EXPECT_EQ(li.cilia[0].contact_nodes, le.cilia[0].contact_nodes);
  // Tips within 0.25 % of the 4-mm cilium (RMS), 0.75 % at worst (measured 0.0022 and 0.0065 mm);
  // the field moved them; the centroid moved the same (measured -0.0115 and -0.0097 mm).
  EXPECT_LT(rms, 0.01);
  EXPECT_LT(worst, 0.03);
  double moved = 0;
  for (size_t c = 0; c < le.cilia.size(); ++c) moved = std::max(moved, norm(le.cilia[c].tip - e.frames.front().cilia[c].tip));
  EXPECT_GT(moved, 0.1);
  EXPECT_NEAR(li.centroid.x - i.frames.front().centroid.x, le.centroid.x - e.frames.front().centroid.x, 0.005);
  EXPECT_LT(i.summary.steps * 20, e.summary.steps);
}

}  // namespace
}  // namespace metachron

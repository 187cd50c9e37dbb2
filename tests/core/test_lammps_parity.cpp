// Parity with LAMMPS runs of the published decks (../shared/reference/trajectories):
// per-term force breakdowns to 1e-9 of the largest force, deterministic trajectories to 1e-6 mm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "core/model/compile.h"
#include "core/solver/forces.h"
#include "core/solver/integrator.h"
#include "reference.h"

namespace metachron {
namespace {
using testing::DeckOptions;
using testing::deck_scene;
using testing::read_dump;
using testing::read_table;
using testing::ref;

const char* kCrawl = "trajectories/crawling_anti_6d/";
const char* kSingle = "trajectories/single_cilium_angle0/";
// The decks' field rate: vdisplace slope 0.00008333 revolutions per ms (= 29.9988 deg/s).
constexpr double kDeckRateDegPerS = 0.00008333 * 360.0 * 1000.0;

DeckOptions crawl_relax_deck() {
  DeckOptions o;
  o.lam = ref("crawling/robot_20x1.lam");
  o.magnetic_zmax = 4.0;
  o.angles_deg = {0};
  o.field_t = 0;  // relaxation: gravity only
  o.offset = {0, 0, 2.3};
  o.lock_sides_y = true;
  return o;
}

DeckOptions single_deck() {
  DeckOptions o;
  o.lam = ref("single_cilium/cilium.lam");
  o.angles_deg = {0};
  o.magnetization = 40000;  // x 40 mT = 1.6 kPa = the deck's 2 x 0.8
  o.field_t = 0.040;
  o.rate_deg_s = kDeckRateDegPerS;
  o.clamp_zmax = 1.0;
  return o;
}

// Compares springs and volume-term forces at the frame's positions with LAMMPS' rerun.
void check_breakdown(const Model& m, const std::string& frame, const std::string& forces) {
  REQUIRE_REFERENCE(forces);
  const auto fr = read_dump(frame);
  ASSERT_EQ(fr.size(), 1u);
  const auto rows = read_table(forces);
  ASSERT_EQ(static_cast<int>(rows.size()), m.node_count);
  ForceWorkspace ws(m);
  std::vector<double> fs(3 * m.node_count, 0.0), fv(3 * m.node_count, 0.0);
  m.springs.add_forces(fr[0].x.data(), fs.data(), 1);
  ASSERT_EQ(m.volume.add_forces(fr[0].x.data(), fv.data(), ws.element_scratch.data(), 1), -1);
  double max_b = 0, max_i = 0;
  for (const auto& r : rows)
    for (int d = 0; d < 3; ++d) {
      max_b = std::max(max_b, std::abs(r[1 + d]));
      max_i = std::max(max_i, std::abs(r[4 + d]));
    }
  double err_b = 0, err_i = 0, pair = 0;
  for (const auto& r : rows) {
    const int a = static_cast<int>(r[0]) - 1;
    for (int d = 0; d < 3; ++d) {
      err_b = std::max(err_b, std::abs(fs[3 * a + d] - r[1 + d]));
      err_i = std::max(err_i, std::abs(fv[3 * a + d] - r[4 + d]));
      if (r.size() >= 10) pair = std::max(pair, std::abs(r[7 + d]));
    }
  }
  EXPECT_LE(err_b, 1e-9 * max_b) << frame << " springs, largest " << max_b;
  EXPECT_LE(err_i, 1e-9 * max_i) << frame << " volume term, largest " << max_i;
  EXPECT_EQ(pair, 0.0) << "contact between bonded neighbours must be excluded";
}

TEST(LammpsParity, CrawlingForceBreakdown) {
  REQUIRE_REFERENCE(ref(kCrawl));
  const Model m = compile(deck_scene(crawl_relax_deck()));
  const std::string c = ref(kCrawl);
  check_breakdown(m, c + "det/relax_0.txt", c + "det_force_breakdown/forces_relax_0.txt");
  check_breakdown(m, c + "det/relax_60000.txt", c + "det_force_breakdown/forces_relax_60000.txt");
  check_breakdown(m, c + "det/actuation_20000.txt", c + "det_force_breakdown/forces_actuation_20000.txt");
}

TEST(LammpsParity, SingleCiliumForceBreakdown) {
  REQUIRE_REFERENCE(ref(kSingle));
  const Model m = compile(deck_scene(single_deck()));
  const std::string s = ref(kSingle);
  const auto frames = read_dump(s + "det/traj.txt");
  ASSERT_FALSE(frames.empty());
  // The breakdown files refer to det/ frames 0 and 1,000,000: write them as single-frame dumps.
  for (long step : {0L, 1000000L}) {
    const auto it = std::find_if(frames.begin(), frames.end(), [&](const auto& f) { return f.step == step; });
    ASSERT_NE(it, frames.end());
    const auto rows = read_table(s + "det_force_breakdown/forces_step" + std::to_string(step) + ".txt");
    ForceWorkspace ws(m);
    std::vector<double> fs(3 * m.node_count, 0.0), fv(3 * m.node_count, 0.0);
    m.springs.add_forces(it->x.data(), fs.data(), 1);
    m.volume.add_forces(it->x.data(), fv.data(), ws.element_scratch.data(), 1);
    double max_b = 0, max_i = 0, err_b = 0, err_i = 0;
    for (const auto& r : rows) {
      const int a = static_cast<int>(r[0]) - 1;
      for (int d = 0; d < 3; ++d) {
        max_b = std::max(max_b, std::abs(r[1 + d]));
        max_i = std::max(max_i, std::abs(r[4 + d]));
        err_b = std::max(err_b, std::abs(fs[3 * a + d] - r[1 + d]));
        err_i = std::max(err_i, std::abs(fv[3 * a + d] - r[4 + d]));
      }
    }
    EXPECT_LE(err_b, 1e-9 * max_b) << "step " << step;
    EXPECT_LE(err_i, 1e-9 * max_i) << "step " << step;
  }
}

TEST(LammpsParity, CrawlingSidesAreTheDecksGroup) {
  REQUIRE_REFERENCE(ref(kCrawl) + "sides_ids.txt");
  // sides_ids.txt is a one-column LAMMPS dump (9 header lines, then `id`).
  std::ifstream in(ref(kCrawl) + "sides_ids.txt");
  std::string line;
  for (int k = 0; k < 9; ++k) std::getline(in, line);
  std::set<int> want, got;
  for (int id; in >> id;) want.insert(id);
  const Model m = compile(deck_scene(crawl_relax_deck()));
  for (int i : m.locked) got.insert(m.mesh.external_id(i));
  EXPECT_EQ(want.size(), 1014u);
  EXPECT_EQ(got, want);
}

// Runs the model with the deck's time step and compares positions at every dumped frame.
void check_trajectory(const DeckOptions& o, double dt, double drag, const std::vector<testing::DumpFrame>& frames,
                      long last_step, double tol) {
  Scene s = deck_scene(o);
  s.solver.time_step = dt;
  s.solver.drag_time = drag;
  const Model m = compile(s);
  State st = initial_state(m);
  ExplicitVerlet vv(m);
  vv.setup(st);
  int checked = 0;
  double worst = 0;
  for (const auto& fr : frames) {
    if (fr.step > last_step) break;
    while (st.step < fr.step) vv.step(st);
    double err = 0;
    for (size_t q = 0; q < st.x.size(); ++q) err = std::max(err, std::abs(st.x[q] - fr.x[q]));
    worst = std::max(worst, err);
    EXPECT_LE(err, tol) << "step " << fr.step;
    ++checked;
  }
  EXPECT_GT(checked, 3);
  std::printf("[ parity ] %d frames up to step %ld, worst |dx| = %.3g mm\n", checked, st.step, worst);
}

TEST(LammpsParity, CrawlingRelaxationBeforeContact) {
  REQUIRE_REFERENCE(ref(kCrawl));
  std::vector<testing::DumpFrame> frames;
  for (int step : {0, 1, 10, 100, 1000, 10000}) {
    auto f = read_dump(ref(kCrawl) + "det/relax_" + std::to_string(step) + ".txt");
    ASSERT_EQ(f.size(), 1u);
    frames.push_back(f[0]);
  }
  check_trajectory(crawl_relax_deck(), 3e-4, 0, frames, 10000, 1e-6);
}

TEST(LammpsParity, SingleCiliumDeterministic) {
  REQUIRE_REFERENCE(ref(kSingle));
  check_trajectory(single_deck(), 5e-4, 0, read_dump(ref(kSingle) + "det/traj.txt"), 1000000, 1e-6);
}

TEST(LammpsParity, SingleCiliumDrag) {
  REQUIRE_REFERENCE(ref(kSingle));
  check_trajectory(single_deck(), 5e-4, 1.0, read_dump(ref(kSingle) + "drag/traj.txt"), 1000000, 1e-6);
}

}  // namespace
}  // namespace metachron

// Checkpoints (core/checkpoint.h): a run stopped and resumed from its checkpoints, any number of
// times, ends bit for bit as the uninterrupted run — frames, final state and summary — with the
// single-rate, multi-rate and implicit solvers; a damaged checkpoint is refused.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "validation/paper_runs.h"
#include "core/checkpoint.h"

namespace metachron {
namespace {
using namespace metachron::paper;

Model crawler(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"field.rotation_rate_deg_per_s=300", "output.frame_interval_s=0.002",
                                   "field.start_time_s=0.02", "geometry.carpet.mesh_size_m=0.0008",
                                   "geometry.carpet.cilia_count=3", "solver.time_step_s=0"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return compile(spec::to_scene(preset("crawl-anti-6d", sets)));
}

struct Outcome {
  std::vector<Frame> frames;
  RunResult result;
};

// Runs to the end, stopping right after each frame in `stops` and resuming from the last
// checkpoint taken (through its bytes, as a file would hold it).
Outcome run_with_stops(const Model& m, double every_ms, std::vector<std::int64_t> stops) {
  Outcome o;
  std::string last;  // the latest checkpoint, serialized
  std::optional<Checkpoint> resume;
  for (;;) {
    RunHooks h;
    h.checkpoint_interval = every_ms;
    h.on_checkpoint = [&](Checkpoint& c) { last = checkpoint_bytes(c); };
    std::int64_t stop_after = stops.empty() ? -1 : stops.front();
    bool stop = false;
    h.on_frame = [&](const Frame& f) {
      // Frames after the checkpoint a resume starts from are emitted again: keep the last copy.
      while (!o.frames.empty() && o.frames.back().index >= f.index) o.frames.pop_back();
      o.frames.push_back(f);
      if (f.index == stop_after) stop = true;
    };
    h.cancelled = [&] { return stop; };
    o.result = run(m, h, resume ? &*resume : nullptr);
    if (o.result.status == RunStatus::kCompleted) return o;
    stops.erase(stops.begin());
    EXPECT_FALSE(last.empty()) << "stopped before the first checkpoint";
    resume = checkpoint_from_bytes(last);
  }
}

std::string summary_json_without_wall(Summary s) {
  s.wall_seconds = 0;
  return summary_json(s);
}

void expect_same(const Outcome& a, const Outcome& b) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (size_t k = 0; k < a.frames.size(); ++k) {
    const Frame &fa = a.frames[k], &fb = b.frames[k];
    ASSERT_EQ(fa.index, fb.index);
    ASSERT_EQ(fa.step, fb.step) << k;
    ASSERT_EQ(fa.time, fb.time) << k;
    ASSERT_EQ(fa.centroid.x, fb.centroid.x) << k;
    ASSERT_EQ(fa.centroid.z, fb.centroid.z) << k;
    ASSERT_EQ(fa.body_rotation, fb.body_rotation) << k;
    for (size_t c = 0; c < fa.cilia.size(); ++c) {
      ASSERT_EQ(fa.cilia[c].tip.x, fb.cilia[c].tip.x) << k;
      ASSERT_EQ(fa.cilia[c].tip.z, fb.cilia[c].tip.z) << k;
      ASSERT_EQ(fa.cilia[c].contact_force.x, fb.cilia[c].contact_force.x) << k;
      ASSERT_EQ(fa.cilia[c].mean_contact_force.x, fb.cilia[c].mean_contact_force.x) << k;
      ASSERT_EQ(fa.cilia[c].mean_contact_force.z, fb.cilia[c].mean_contact_force.z) << k;
      ASSERT_EQ(fa.cilia[c].contact_nodes, fb.cilia[c].contact_nodes) << k;
    }
  }
  ASSERT_EQ(a.result.final_state.x, b.result.final_state.x);
  ASSERT_EQ(a.result.final_state.v, b.result.final_state.v);
  EXPECT_EQ(summary_json_without_wall(a.result.summary), summary_json_without_wall(b.result.summary));
}

TEST(Checkpoint, ExplicitResumedRunIsBitIdentical) {
  const Model m = crawler({"solver.duration_s=0.03"});  // lands at ~20 ms, with the decks' noise
  const Outcome plain = run_with_stops(m, 4, {});
  const Outcome stopped = run_with_stops(m, 4, {3, 9, 10});
  expect_same(plain, stopped);
  int touching = 0;
  for (auto t : plain.result.final_state.wall.touching) touching += t;
  EXPECT_GT(touching, 0);
}

TEST(Checkpoint, MultiRateResumedRunIsBitIdentical) {
  const Model m = crawler({"solver.duration_s=0.03", "solver.multi_rate=true"});
  ASSERT_GT(m.substeps, 1);
  expect_same(run_with_stops(m, 4, {}), run_with_stops(m, 4, {5, 12}));
}

TEST(Checkpoint, ImplicitResumedRunIsBitIdentical) {
  const Model m = crawler({"solver.duration_s=0.08", "solver.method=IMPLICIT", "solver.temperature_j=0",
                           "output.frame_interval_s=0.005"});
  expect_same(run_with_stops(m, 20, {}), run_with_stops(m, 20, {5, 9}));
}

// A finished run extended to a longer duration from its last checkpoint (`run --resume DIR --set
// solver.duration_s=S`, paper_checks --cycles) is the longer run: same frames, state, summary.
Outcome extended(const Model& shorter, const Model& longer, double every_ms) {
  Outcome o = run_with_stops(shorter, every_ms, {});
  std::string last;
  RunHooks h;
  h.checkpoint_interval = every_ms;
  h.on_checkpoint = [&](Checkpoint& c) { last = checkpoint_bytes(c); };
  run(shorter, h);
  EXPECT_FALSE(last.empty());
  const Checkpoint c = checkpoint_from_bytes(last);
  EXPECT_LT(c.state.time, shorter.solver.duration);
  EXPECT_GT(c.state.time, 0.5 * shorter.solver.duration);
  h.on_checkpoint = nullptr;
  std::int64_t first_index = -1;  // the resumed run's first frame: after the checkpoint, not 0
  h.on_frame = [&](const Frame& f) {
    if (first_index < 0) first_index = f.index;
    while (!o.frames.empty() && o.frames.back().index >= f.index) o.frames.pop_back();
    o.frames.push_back(f);
  };
  o.result = run(longer, h, &c);
  EXPECT_EQ(o.result.status, RunStatus::kCompleted);
  EXPECT_GT(first_index, c.frame_index);
  return o;
}

TEST(Checkpoint, ExtendedRunIsTheLongerRun) {
  const std::vector<std::string> multi = {"solver.multi_rate=true"};
  const std::vector<std::string> implicit = {"solver.method=IMPLICIT", "solver.temperature_j=0",
                                             "output.frame_interval_s=0.005"};
  for (const auto& [sets, shorter_s, longer_s, every_ms] :
       {std::tuple{std::vector<std::string>{}, "0.021", "0.03", 4.0}, std::tuple{multi, "0.021", "0.03", 4.0},
        std::tuple{implicit, "0.05", "0.08", 20.0}}) {
    auto with = [&](const char* duration) {
      std::vector<std::string> v = sets;
      v.push_back(std::string("solver.duration_s=") + duration);
      return crawler(v);
    };
    SCOPED_TRACE(sets.empty() ? "single-rate" : sets.front());
    const Model longer = with(longer_s);
    expect_same(run_with_stops(longer, every_ms, {}), extended(with(shorter_s), longer, every_ms));
  }
}

TEST(Checkpoint, DamagedOrTruncatedIsRefused) {
  const Model m = crawler({"solver.duration_s=0.006"});
  std::string bytes;
  RunHooks h;
  h.checkpoint_interval = 2;
  h.on_checkpoint = [&](Checkpoint& c) { bytes = checkpoint_bytes(c); };
  run(m, h);
  ASSERT_FALSE(bytes.empty());
  EXPECT_NO_THROW(checkpoint_from_bytes(bytes));
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x10;
  EXPECT_THROW(checkpoint_from_bytes(flipped), CheckpointError);
  EXPECT_THROW(checkpoint_from_bytes(bytes.substr(0, bytes.size() - 7)), CheckpointError);
  EXPECT_THROW(checkpoint_from_bytes("not a checkpoint"), CheckpointError);
  const std::string path = (std::filesystem::temp_directory_path() / "metachron_ckpt_test.bin").string();
  write_checkpoint(path, checkpoint_from_bytes(bytes));
  EXPECT_EQ(read_checkpoint(path).state.x, checkpoint_from_bytes(bytes).state.x);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::filesystem::remove(path);
  EXPECT_THROW(read_checkpoint(path), CheckpointError);
}

}  // namespace
}  // namespace metachron

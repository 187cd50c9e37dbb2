// paper_checks crawl --resume reads finished runs back (validation/run_store.h): only a run of the
// same spec counts, and the figures it reads are the ones the run wrote.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "validation/field_sets.h"
#include "validation/paper_runs.h"
#include "validation/run_store.h"
#include "core/checkpoint.h"
#include "core/observe/output.h"
#include "core/util/units.h"

namespace metachron::paper {
namespace {

namespace fs = std::filesystem;

class RunStore : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("metachron-run-store-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    spec_ = preset("crawl-anti-6d", {"solver.seed=7", "solver.threads=1"});
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A finished run as paper_checks leaves it: spec.json, the result files, summary.json.
  void write_run(const Summary& s, bool with_spec = true) {
    ResultWriter w(dir_.string());
    if (with_spec) spec::save_spec_file(spec_, (dir_ / "spec.json").string());
    w.flush();
    w.write_summary(s);
  }
  static Summary crawl_summary() {
    Summary s;
    s.displacement_per_cycle = 1.2345678;
    s.has_contact = true;
    s.mean_contact_nodes = 15.25;
    s.has_body = true;
    s.wall_seconds = 2023.5;
    return s;
  }

  fs::path dir_;
  spec::JobSpec spec_;
};

TEST_F(RunStore, NothingFinishedIsNothingToReuse) {
  EXPECT_EQ(find_stored_run(dir_, spec_).state, StoredRun::kAbsent);
  ResultWriter w(dir_.string());  // started, killed before its summary
  spec::save_spec_file(spec_, (dir_ / "spec.json").string());
  EXPECT_EQ(find_stored_run(dir_, spec_).state, StoredRun::kAbsent);
}

TEST_F(RunStore, TheSameSpecIsReadBackWithTheRunsFigures) {
  write_run(crawl_summary());
  const StoredRun r = find_stored_run(dir_, spec_);
  ASSERT_EQ(r.state, StoredRun::kSameSpec);
  EXPECT_NEAR(r.summary.displacement_per_cycle, 1.2345678, 1e-9);
  EXPECT_DOUBLE_EQ(r.summary.mean_contact_nodes, 15.25);
  EXPECT_DOUBLE_EQ(r.summary.wall_seconds, 2023.5);
  EXPECT_FALSE(r.summary.rolled);

  // Another thread count is the same experiment (bit-identical results), so it is reused.
  spec::JobSpec two = spec_;
  two.mutable_solver()->set_threads(2);
  EXPECT_EQ(find_stored_run(dir_, two).state, StoredRun::kSameSpec);
}

TEST_F(RunStore, AnotherSpecIsNotReused) {
  write_run(crawl_summary());
  spec::JobSpec seed = spec_;
  seed.mutable_solver()->set_seed(8);
  EXPECT_EQ(find_stored_run(dir_, seed).state, StoredRun::kOtherSpec);
  spec::JobSpec field = spec_;
  field.mutable_field()->set_rotation_rate_deg_per_s(spec_.field().rotation_rate_deg_per_s() * (1 + 1e-12));
  EXPECT_EQ(find_stored_run(dir_, field).state, StoredRun::kOtherSpec);
}

// More cycles of the same run: extended from its checkpoint (paper_checks), not refused; a
// duration and another field changed at once is another spec.
TEST_F(RunStore, TheSameRunOverAnotherDurationIsExtended) {
  write_run(crawl_summary());
  spec::JobSpec longer = spec_;
  longer.mutable_solver()->set_duration_s(spec_.solver().duration_s() * 4);
  EXPECT_EQ(find_stored_run(dir_, longer).state, StoredRun::kShorterRun);
  longer.mutable_solver()->set_seed(8);
  EXPECT_EQ(find_stored_run(dir_, longer).state, StoredRun::kOtherSpec);
}

TEST_F(RunStore, AFinishedRunWithoutItsSpecIsUnknown) {
  write_run(crawl_summary(), /*with_spec=*/false);
  EXPECT_EQ(find_stored_run(dir_, spec_).state, StoredRun::kUnknownSpec);
}

TEST_F(RunStore, NullFiguresComeBackAsNaNAndRollingAsWritten) {
  Summary s = crawl_summary();
  s.displacement_per_cycle = NAN;  // under one field cycle: null in summary.json
  s.rolled = true;
  s.has_contact = false;
  write_run(s);
  const StoredRun r = find_stored_run(dir_, spec_);
  ASSERT_EQ(r.state, StoredRun::kSameSpec);
  EXPECT_TRUE(std::isnan(r.summary.displacement_per_cycle));
  EXPECT_TRUE(std::isnan(r.summary.mean_contact_nodes));
  EXPECT_TRUE(r.summary.rolled);
}

TEST_F(RunStore, ABrokenSummaryIsAnErrorNamingTheFile) {
  write_run(crawl_summary());
  std::ofstream(dir_ / "summary.json", std::ios::trunc) << "{\n  \"solver\": \"explicit-ver";
  try {
    find_stored_run(dir_, spec_);
    FAIL() << "a truncated summary.json was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
  std::ofstream(dir_ / "summary.json", std::ios::trunc) << "{\"solver\": \"explicit-verlet\"}";
  EXPECT_THROW(find_stored_run(dir_, spec_), std::runtime_error);  // JSON, but no crawl figure
}

// --resume goes on from a checkpoint only of this spec; any other is refused and left as it was
// (a restarted run would overwrite hours of somebody's run).
class ResumeCheckpoint : public RunStore {
 protected:
  fs::path file() const { return dir_ / "checkpoint.bin"; }
  void write_checkpoint_of(const spec::JobSpec& s, double at_s) {
    fs::create_directories(dir_);
    Checkpoint c;
    c.fingerprint = spec::fingerprint(s);
    c.state.time = at_s * units::kTimePerS;
    write_checkpoint(file().string(), c);
  }
  void expect_refused_and_kept(const spec::JobSpec& s, const std::string& why) {
    const auto size = fs::file_size(file());
    try {
      resumable_checkpoint(file(), s);
      ADD_FAILURE() << "resumed from a checkpoint it should refuse (" << why << ")";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("checkpoint.bin"), std::string::npos) << e.what();
    }
    ASSERT_TRUE(fs::exists(file()));
    EXPECT_EQ(fs::file_size(file()), size);
  }
};

TEST_F(ResumeCheckpoint, NoCheckpointIsARunFromTheStart) {
  EXPECT_FALSE(resumable_checkpoint(file(), spec_).has_value());
}

TEST_F(ResumeCheckpoint, ThisSpecsCheckpointGoesOn) {
  write_checkpoint_of(spec_, 0.5);
  const auto r = resumable_checkpoint(file(), spec_);
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->extend);
  EXPECT_NEAR(r->checkpoint.state.time * units::kSPerTime, 0.5, 1e-12);
  spec::JobSpec two = spec_;  // another thread count is the same run
  two.mutable_solver()->set_threads(2);
  EXPECT_TRUE(resumable_checkpoint(file(), two).has_value());
}

TEST_F(ResumeCheckpoint, AShorterRunOfThisSpecIsExtended) {
  write_checkpoint_of(spec_, 0.5);
  spec::JobSpec longer = spec_;
  longer.mutable_solver()->set_duration_s(spec_.solver().duration_s() * 2);
  const auto r = resumable_checkpoint(file(), longer);
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->extend);
}

TEST_F(ResumeCheckpoint, AnotherSpecsCheckpointIsRefusedAndKept) {
  spec::JobSpec seed = spec_;
  seed.mutable_solver()->set_seed(8);
  write_checkpoint_of(seed, 0.5);
  expect_refused_and_kept(spec_, "another spec");
  // The decks' mesh named by another path is another spec too: paper_checks makes
  // --reference-dir absolute so that one directory's two spellings are one spec.
  write_checkpoint_of(preset("crawl-anti-6d", {"solver.seed=7", "solver.threads=1"}, "/elsewhere/reference"), 0.5);
  expect_refused_and_kept(preset("crawl-anti-6d", {"solver.seed=7", "solver.threads=1"}, "/work/reference"),
                          "another spec");
}

TEST_F(ResumeCheckpoint, ALongerRunsCheckpointIsRefusedAndKept) {
  write_checkpoint_of(spec_, spec_.solver().duration_s() + 1);
  expect_refused_and_kept(spec_, "longer run");
}

TEST_F(ResumeCheckpoint, AnUnreadableCheckpointIsRefusedAndKept) {
  fs::create_directories(dir_);
  std::ofstream(file(), std::ios::binary) << "not a checkpoint";
  expect_refused_and_kept(spec_, "cannot go on from it");
}

}  // namespace
}  // namespace metachron::paper

namespace metachron::test {
namespace {
// The benchmarks' period overrides keep nine digits: the 1.20005-s period's frame interval is
// 0.0100004167 s, not std::to_string's 0.010000; the decks' period is stated once.
TEST(BenchFieldSets, PeriodOverridesKeepTheirDigits) {
  const auto sets = paper::field_period_sets(1.20005, 0.05, paper::end_of_cycles(1.20005, 0.05, 2), 120);
  ASSERT_EQ(sets.size(), 4u);
  EXPECT_EQ(sets[0], "field.rotation_rate_deg_per_s=299.987501");
  EXPECT_EQ(sets[1], "field.start_time_s=0.05");
  EXPECT_EQ(sets[2], "solver.duration_s=2.4501");
  EXPECT_EQ(sets[3], "output.frame_interval_s=0.0100004167");
  EXPECT_NEAR(spec::kDecksFieldPeriodS, 12.00048, 1e-5);
}
}  // namespace
}  // namespace metachron::test

// Durability: kill -9 in the middle of a job, restart on the same data directory: every job is
// listed, stored frames are intact, the interrupted job finishes with the result of an
// uninterrupted run. SIGTERM drains: the daemon exits cleanly and the job resumes likewise.
#include <gtest/gtest.h>

#include <filesystem>

#include <fstream>

#include "tests/service/harness.h"

namespace metachron::test {
namespace {

using namespace std::chrono_literals;

std::vector<v1::Job> list_all(v1::Simulator::Stub& stub) {
  grpc::ClientContext ctx;
  v1::ListJobsRequest req;
  req.set_page_size(100);
  v1::ListJobsResponse resp;
  EXPECT_TRUE(stub.ListJobs(&ctx, req, &resp).ok());
  return {resp.jobs().begin(), resp.jobs().end()};
}

std::string id_of(const v1::Job& j) { return j.name().substr(5); }

TEST(ServiceCrash, Kill9MidJobThenRestartFinishesWithTheSameResult) {
  TempDir tmp;
  const std::string data = tmp / "data";
  const v1::JobSpec short_spec = tiny_spec(0.01, 0.001, 3), long_spec = tiny_spec(0.15, 0.001, 4);
  v1::Job done_before, interrupted;
  std::vector<v1::Frame> done_frames, partial;
  {
    Daemon daemon(data);
    auto stub = daemon.stub();
    done_before = submit(*stub, short_spec);
    ASSERT_EQ(wait_ended(*stub, done_before.name()).state(), v1::SUCCEEDED);
    done_frames = stream_all(*stub, done_before.name());
    interrupted = submit(*stub, long_spec);
    wait_frames(*stub, interrupted.name(), 20);
    daemon.kill9();
    // A torn record, as if the crash had hit the middle of a frame write.
    std::ofstream(data + "/frames/" + id_of(interrupted) + ".frames", std::ios::app | std::ios::binary)
        << std::string("\x40\x00\x00\x00\x12\x34", 6);
  }
  Daemon daemon(data);
  auto stub = daemon.stub();
  const auto jobs = list_all(*stub);
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].name(), interrupted.name());  // newest first
  EXPECT_EQ(jobs[1].name(), done_before.name());
  EXPECT_EQ(jobs[1].state(), v1::SUCCEEDED);
  expect_same_frames(stream_all(*stub, done_before.name()), done_frames);

  const v1::Job finished = wait_ended(*stub, interrupted.name());
  ASSERT_EQ(finished.state(), v1::SUCCEEDED) << finished.error().message();
  EXPECT_EQ(finished.attempts(), 2u);
  const LocalRun local = run_local(long_spec);
  expect_same_frames(stream_all(*stub, interrupted.name()), local.frames);
  expect_same_summary(finished.summary(), local.summary);
  EXPECT_NE(daemon.log().find("torn frame record"), std::string::npos);
  // It went on from its last checkpoint (taken every 1/20 of the duration), not from t = 0.
  EXPECT_NE(daemon.log().find("resuming from its checkpoint"), std::string::npos) << daemon.log();
  EXPECT_FALSE(std::filesystem::exists(data + "/frames/" + id_of(interrupted) + ".checkpoint"))
      << "a finished job's checkpoint is removed";
}

TEST(ServiceCrash, SigtermDrainsAndTheJobResumesAtTheNextStart) {
  TempDir tmp;
  const std::string data = tmp / "data";
  const v1::JobSpec spec = tiny_spec(0.15, 0.001, 5);
  v1::Job job;
  std::int64_t stored = 0;
  {
    Daemon daemon(data);
    auto stub = daemon.stub();
    job = submit(*stub, spec);
    stored = wait_frames(*stub, job.name(), 20).progress().frames();
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(daemon.terminate(), 0);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 10s);
  }
  Daemon daemon(data);
  auto stub = daemon.stub();
  const v1::Job finished = wait_ended(*stub, job.name());
  ASSERT_EQ(finished.state(), v1::SUCCEEDED) << finished.error().message();
  EXPECT_EQ(finished.attempts(), 2u);
  const auto frames = stream_all(*stub, job.name());
  EXPECT_GE(static_cast<std::int64_t>(frames.size()), stored);
  expect_same_frames(frames, run_local(spec).frames);
}

}  // namespace
}  // namespace metachron::test

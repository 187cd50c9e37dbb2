// CancelJob: a running job ends CANCELLED within one frame interval and keeps its frames; a
// queued one ends at once; an ended one is FAILED_PRECONDITION.
#include <gtest/gtest.h>

#include <thread>

#include "tests/service/harness.h"

namespace metachron::test {
namespace {

using namespace std::chrono_literals;

grpc::Status cancel(v1::Simulator::Stub& stub, const std::string& job, v1::Job* out) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 10s);
  v1::CancelJobRequest req;
  req.set_name(job);
  return stub.CancelJob(&ctx, req, out);
}

TEST(ServiceCancel, RunningJobEndsCancelledWithinOneFrameAndKeepsItsFrames) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  auto stub = daemon.stub();
  // 2 s of simulated time would take about 30 s; frames every 0.005 s (about 70 ms of wall time).
  const v1::Job job = submit(*stub, tiny_spec(2.0, 0.005));
  wait_frames(*stub, job.name(), 5);
  v1::Job at_cancel;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(cancel(*stub, job.name(), &at_cancel).ok());
  const v1::Job done = wait_ended(*stub, job.name(), 10s);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(done.state(), v1::CANCELLED);
  EXPECT_EQ(done.error().reason(), v1::JobError::CANCELLED_BY_USER);
  // The run polls for cancellation every 256 steps and at every frame: at most the frame that
  // was already due can still come (frames are 1700 steps apart).
  EXPECT_LE(done.progress().frames(), at_cancel.progress().frames() + 1);
  EXPECT_LT(waited, 2.0);
  // Its frames stay: stored, streamable, with the summary over them.
  const auto frames = stream_all(*stub, job.name());
  EXPECT_EQ(static_cast<std::int64_t>(frames.size()), done.progress().frames());
  EXPECT_GE(frames.size(), 5u);
  EXPECT_EQ(done.summary().frames(), static_cast<std::int64_t>(frames.size()));
  // Cancelling again: it has ended.
  v1::Job again;
  EXPECT_EQ(cancel(*stub, job.name(), &again).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
}

// A job whose model takes seconds to build (a finely meshed cilium: ~45k nodes) says so in its
// progress, and a cancel during that phase ends it before its first step instead of after the
// run; a job that ran reports its compile time within its wall time.
TEST(ServiceCancel, ACancelWhileTheModelCompilesEndsTheJobBeforeItsFirstStep) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  auto stub = daemon.stub();
  v1::JobSpec spec = tiny_spec(0.05, 0.001);
  spec.mutable_geometry()->mutable_single_cilium()->set_mesh_size_m(0.00004);
  const v1::Job job = submit(*stub, spec);
  v1::Job seen;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  do {
    seen = get_job(*stub, job.name());
    if (seen.state() == v1::RUNNING && seen.progress().phase() == v1::JobProgress::COMPILING) break;
    std::this_thread::sleep_for(5ms);
  } while (std::chrono::steady_clock::now() < deadline);
  ASSERT_EQ(seen.progress().phase(), v1::JobProgress::COMPILING) << "never seen compiling";
  v1::Job at_cancel;
  ASSERT_TRUE(cancel(*stub, job.name(), &at_cancel).ok());
  const v1::Job done = wait_ended(*stub, job.name(), 60s);
  EXPECT_EQ(done.state(), v1::CANCELLED);
  EXPECT_EQ(done.error().reason(), v1::JobError::CANCELLED_BY_USER);
  EXPECT_NE(done.error().message().find("compiled"), std::string::npos) << done.error().message();
  EXPECT_EQ(done.progress().frames(), 0);
  EXPECT_GT(done.progress().compile_time_s(), 0);
  EXPECT_EQ(done.progress().phase(), v1::JobProgress::PHASE_UNSPECIFIED);

  const v1::Job small = submit(*stub, tiny_spec(0.01, 0.001));
  const v1::Job ran = wait_ended(*stub, small.name(), 60s);
  ASSERT_EQ(ran.state(), v1::SUCCEEDED);
  EXPECT_GT(ran.progress().compile_time_s(), 0);
  EXPECT_GE(ran.progress().wall_time_s(), ran.progress().compile_time_s());
}

TEST(ServiceCancel, QueuedJobEndsAtOnceAndLiveStreamsEnd) {
  TempDir tmp;
  Daemon daemon(tmp / "data");  // one worker: the second job waits
  auto stub = daemon.stub();
  const v1::Job running = submit(*stub, tiny_spec(2.0, 0.005));
  const v1::Job queued = submit(*stub, tiny_spec(0.02, 0.001, 8));
  wait_frames(*stub, running.name(), 1);
  std::vector<v1::Frame> streamed;
  grpc::Status stream_status;
  std::thread follower([&] { streamed = stream_all(*stub, queued.name(), 0, &stream_status); });
  std::this_thread::sleep_for(100ms);
  v1::Job out;
  ASSERT_TRUE(cancel(*stub, queued.name(), &out).ok());
  EXPECT_EQ(out.state(), v1::CANCELLED);
  follower.join();  // the stream of the queued job ends (OK, no frames) instead of hanging
  EXPECT_TRUE(stream_status.ok()) << stream_status.error_message();
  EXPECT_TRUE(streamed.empty());
  ASSERT_TRUE(cancel(*stub, running.name(), &out).ok());
  EXPECT_EQ(wait_ended(*stub, running.name(), 10s).state(), v1::CANCELLED);
}

}  // namespace
}  // namespace metachron::test

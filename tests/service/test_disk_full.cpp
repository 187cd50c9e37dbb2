// A disk that fills up (the issue: "index database: database or disk is full", then
// std::terminate, and a crash loop at restart): every storage error ends in a failed job or a
// refused request, never in an abort; the daemon restarts on the full disk, and once there is
// room again every job it accepted ends, nothing lost.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <thread>

#include "tests/service/harness.h"

namespace metachron::test {
namespace {

using namespace std::chrono_literals;

bool alive(const Daemon& d) { return ::waitpid(d.pid(), nullptr, WNOHANG) == 0; }

TEST(ServiceDiskFull, StorageErrorsFailJobsOrRefuseRequestsNeverAbort) {
  TempDir tmp;
  const std::string data = tmp / "data";
  constexpr long kLimit = 256 * 1024;  // per file: frame files and the index's database and log
  std::vector<std::string> accepted;
  int refused = 0;
  {
    Daemon daemon(data, {}, kLimit);
    auto stub = daemon.stub();
    // One job whose frames outgrow the limit (full states of 187 nodes every frame, ~1 MB).
    v1::JobSpec big = tiny_spec(0.2, 0.001);
    big.mutable_output()->set_full_state_every(1);
    const v1::Job b = submit(*stub, big);
    accepted.push_back(b.name());
    const v1::Job failed = wait_ended(*stub, b.name());
    EXPECT_EQ(failed.state(), v1::FAILED);
    EXPECT_EQ(failed.error().reason(), v1::JobError::INTERNAL);
    EXPECT_NE(failed.error().message().find("write failed"), std::string::npos) << failed.error().message();
    ASSERT_TRUE(alive(daemon)) << daemon.log();
    // Many small jobs until the index's files are full: each request is accepted or refused.
    for (int i = 0; i < 150 && alive(daemon); ++i) {
      v1::SubmitJobRequest req;
      *req.mutable_spec() = tiny_spec(0.002, 0.001, 100 + i);
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + 20s);
      v1::Job job;
      const grpc::Status s = stub->SubmitJob(&ctx, req, &job);
      if (s.ok()) {
        accepted.push_back(job.name());
      } else {
        ++refused;
        EXPECT_NE(s.error_code(), grpc::StatusCode::UNAVAILABLE) << "the daemon went away: " << daemon.log();
        EXPECT_FALSE(s.error_message().empty());
      }
    }
    EXPECT_GT(refused, 0) << "the index never filled up: the test does not test";
    ASSERT_TRUE(alive(daemon)) << daemon.log();
    // What it accepted ends (in memory at least), and it still answers.
    for (const auto& name : accepted) {
      const v1::Job j = wait_ended(*stub, name, 60s);
      ASSERT_TRUE(j.state() == v1::SUCCEEDED || j.state() == v1::FAILED)
          << name << " " << v1::JobState_Name(j.state()) << "\n" << daemon.log().substr(daemon.log().size() > 6000 ? daemon.log().size() - 6000 : 0);
    }
    EXPECT_TRUE(alive(daemon)) << daemon.log();
    EXPECT_EQ(daemon.log().find("terminate called"), std::string::npos) << daemon.log();
    EXPECT_EQ(daemon.terminate(), 0) << daemon.log();
  }
  {  // Restart on the still-full disk: it starts, and serves what it has.
    Daemon daemon(data, {}, kLimit);
    auto stub = daemon.stub();
    EXPECT_EQ(get_job(*stub, accepted.front()).state(), v1::FAILED);
    EXPECT_TRUE(alive(daemon)) << daemon.log();
    EXPECT_EQ(daemon.terminate(), 0) << daemon.log();
  }
  {  // Room again: every accepted job ends; the small ones all succeed (resumed if need be).
    Daemon daemon(data);
    auto stub = daemon.stub();
    for (size_t k = 1; k < accepted.size(); ++k) {
      const v1::Job j = wait_ended(*stub, accepted[k], 60s);
      EXPECT_EQ(j.state(), v1::SUCCEEDED) << accepted[k] << ": " << j.error().message();
      EXPECT_EQ(j.progress().frames(), 3) << accepted[k];
    }
  }
}

}  // namespace
}  // namespace metachron::test

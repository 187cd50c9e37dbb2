// Submit -> stream -> the frames and summary equal the same spec run in-process, bit for bit.
#include <gtest/gtest.h>

#include "core/observe/summary.h"
#include "wire/wire.h"
#include "tests/service/harness.h"

namespace metachron::test {
namespace {

// The lift-off counts and the warnings reach a client: JobSummary's own fields and its summary_json.
TEST(ServiceResults, SummaryCarriesLiftOffsAndWarnings) {
  Summary s;
  s.has_contact = true;
  s.cilium_liftoffs = {2, 0};
  s.liftoffs = 2;
  s.warnings = {"IMPLICIT solver on a gait whose tips lift off (\"quoted\")"};
  v1::JobSummary p;
  wire::to_proto(s, &p);
  ASSERT_EQ(p.cilium_liftoffs_size(), 2);
  EXPECT_EQ(p.cilium_liftoffs(0), 2);
  EXPECT_EQ(p.cilium_liftoffs(1), 0);
  ASSERT_EQ(p.warnings_size(), 1);
  EXPECT_EQ(p.warnings(0), s.warnings[0]);
  EXPECT_NE(p.summary_json().find("\"liftoffs\": 2}"), std::string::npos) << p.summary_json();
  EXPECT_NE(p.summary_json().find("\"warnings\": [\"IMPLICIT solver on a gait whose tips lift off (\\\"quoted\\\")\"]"),
            std::string::npos)
      << p.summary_json();
}

TEST(ServiceResults, StreamEqualsInProcessRun) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  auto stub = daemon.stub();
  const v1::JobSpec spec = tiny_spec(0.03, 0.001);
  const v1::Job job = submit(*stub, spec);
  // The reply reflects the moment of submission; a free worker may already have started it.
  EXPECT_TRUE(job.state() == v1::QUEUED || job.state() == v1::RUNNING) << job.state();
  EXPECT_EQ(job.display_name(), spec.name());
  // Streamed from the moment of submission: it follows the live job to its end.
  const std::vector<v1::Frame> streamed = stream_all(*stub, job.name());
  const v1::Job done = wait_ended(*stub, job.name());
  ASSERT_EQ(done.state(), v1::SUCCEEDED) << done.error().message();

  const LocalRun local = run_local(spec);
  ASSERT_EQ(local.frames.size(), 31u);
  expect_same_frames(streamed, local.frames);
  expect_same_summary(done.summary(), local.summary);
  EXPECT_EQ(done.progress().frames(), 31);
  EXPECT_EQ(done.progress().total_frames(), 31);
  EXPECT_DOUBLE_EQ(done.progress().fraction(), 1.0);
  // Full-state frames carry every node, in metres; the others none.
  EXPECT_EQ(streamed[5].positions_m_size(), 3 * 187);
  EXPECT_EQ(streamed[6].positions_m_size(), 0);

  // Replayed later from storage: the same frames again, also from the middle.
  expect_same_frames(stream_all(*stub, job.name()), local.frames);
  const auto tail = stream_all(*stub, job.name(), 29);
  ASSERT_EQ(tail.size(), 2u);
  EXPECT_EQ(tail[0].index(), 29);
}

}  // namespace
}  // namespace metachron::test

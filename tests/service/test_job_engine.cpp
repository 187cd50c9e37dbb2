// The job engine in process over a single daemon's store whose writes of a job's end fail (a
// disk that filled up): the engine's rule for an end the store cannot record, the same for both
// stores (job_engine.h) — the job is served ended from memory (GetJob, its frames), is not
// deleted meanwhile, and is written as soon as the store takes it; a daemon stopped before that
// resumes it at its next start from what the index last recorded, to the same frames.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "server/errors.h"
#include "server/job_engine.h"
#include "server/local_job_store.h"
#include "server/store.h"
#include "tests/service/harness.h"
#include "wire/wire.h"

namespace metachron::test {
namespace {

using namespace std::chrono_literals;
namespace ms = server;

class EndsRefused final : public ms::LocalJobStore {
 public:
  using LocalJobStore::LocalJobStore;
  std::atomic<bool> refuse{true};
  void update_claimed(const ms::Claim& claim, const v1::Job& job) override {
    if (refuse && job.state() != v1::RUNNING) throw ms::PermanentStoreError("database or disk is full (test)", "53100");
    LocalJobStore::update_claimed(claim, job);
  }
};

template <class F>
bool eventually(F&& f, std::chrono::milliseconds within) {
  const auto until = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < until) {
    if (f()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return f();
}

std::vector<std::string> streamed(const ms::JobEngine& engine, const std::string& name) {
  std::vector<std::string> frames;
  engine.stream(
      name, 0, false,
      [&](const v1::Frame& f) {
        frames.push_back(f.SerializeAsString());
        return true;
      },
      [] { return false; });
  return frames;
}

bool ended(const v1::Job& job) {
  return job.state() == v1::SUCCEEDED || job.state() == v1::FAILED || job.state() == v1::CANCELLED;
}

TEST(JobEngine, AnEndTheStoreCannotRecordIsServedFromMemoryAndWrittenOnceItCan) {
  TempDir tmp;
  ms::Store index(tmp / "data");
  EndsRefused store(index);
  ms::JobEngine engine(store, {}, {});
  engine.start();
  const v1::Job job = engine.submit(tiny_spec(0.002, 0.001), "");
  const std::string id = wire::parse_job_name(job.name());
  ASSERT_TRUE(eventually([&] { return ended(engine.get(job.name(), false)); }, 60s));
  const v1::Job done = engine.get(job.name(), false);
  EXPECT_EQ(done.state(), v1::SUCCEEDED) << done.error().message();
  EXPECT_TRUE(done.has_summary());
  EXPECT_EQ(index.get(id)->state(), v1::RUNNING) << "the index cannot have recorded the end";
  const auto frames = streamed(engine, job.name());
  EXPECT_EQ(frames.size(), 3u);  // frames at 0, 1, 2 ms: the stream ends with the job
  try {
    engine.remove(job.name());
    ADD_FAILURE() << "an end the store has not recorded was deleted";
  } catch (const ms::ApiError& e) {
    EXPECT_EQ(e.code(), ms::ErrorCode::kUnavailable) << e.what();
  }
  store.refuse = false;  // room again: the keeper writes the end within a tick
  ASSERT_TRUE(eventually([&] { return index.get(id)->state() == v1::SUCCEEDED; }, 5s));
  EXPECT_TRUE(index.get(id)->has_summary());
  EXPECT_EQ(streamed(engine, job.name()), frames);
  engine.remove(job.name());
  EXPECT_FALSE(index.get(id).has_value());
}

TEST(JobEngine, AnUnrecordedEndResumesAtTheNextStartToTheSameFrames) {
  TempDir tmp;
  ms::Store index(tmp / "data");
  v1::Job job;
  std::vector<std::string> first;
  {
    EndsRefused store(index);
    ms::JobEngine engine(store, {}, {});
    engine.start();
    job = engine.submit(tiny_spec(0.003, 0.001), "");
    ASSERT_TRUE(eventually([&] { return ended(engine.get(job.name(), false)); }, 60s));
    first = streamed(engine, job.name());
    ASSERT_EQ(first.size(), 4u);
  }  // stopped with the end unrecorded: the index says RUNNING
  const std::string id = wire::parse_job_name(job.name());
  ASSERT_EQ(index.get(id)->state(), v1::RUNNING);
  ms::LocalJobStore store(index);
  ms::JobEngine engine(store, {}, {});
  engine.start();
  ASSERT_TRUE(eventually([&] { return ended(engine.get(job.name(), false)); }, 60s));
  const v1::Job again = engine.get(job.name(), false);
  EXPECT_EQ(again.state(), v1::SUCCEEDED) << again.error().message();
  EXPECT_EQ(again.attempts(), 2);
  EXPECT_EQ(index.get(id)->state(), v1::SUCCEEDED);
  EXPECT_EQ(streamed(engine, job.name()), first);
}

}  // namespace
}  // namespace metachron::test

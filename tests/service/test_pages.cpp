// ListJobs' pages are bounded by bytes as well as by count (requests::fill_page, the job
// engine's), and its other inputs by size.
#include <gtest/gtest.h>

#include "server/errors.h"
#include "server/jobs.h"
#include "wire/wire.h"

namespace metachron::test {
namespace {

namespace rq = server::requests;

// Rows as a store gives them: newest first, seq descending, each job carrying `bytes` of text.
std::vector<std::pair<std::int64_t, v1::Job>> rows(int n, std::size_t bytes) {
  std::vector<std::pair<std::int64_t, v1::Job>> out;
  for (int k = 0; k < n; ++k) {
    v1::Job job;
    job.set_name(wire::job_name("job" + std::to_string(k)));
    job.set_data_loss(std::string(bytes, 'x'));
    out.emplace_back(100 - k, job);
  }
  return out;
}

const auto kNoLiveView = [](const std::string&) { return std::optional<v1::Job>(); };

TEST(JobPages, AreCutByBytesAsWellAsByCount) {
  // Jobs of 600 KiB with room for 50 by count: three fit in 2 MiB; the token goes on after the
  // third, so that the next page starts with the fourth.
  const auto page = rq::fill_page(rows(11, 600 << 10), 50, kNoLiveView);
  ASSERT_EQ(page.jobs.size(), 3u);  // 3 x 600 KiB = 1.76 MiB; a fourth would pass 2 MiB
  EXPECT_EQ(page.next_page_token, rq::page_token(98));
  EXPECT_EQ(rq::page_before(page.next_page_token), 98);
  // One job larger than the budget still makes a page of its own.
  const auto big = rq::fill_page(rows(2, 3 << 20), 50, kNoLiveView);
  ASSERT_EQ(big.jobs.size(), 1u);
  EXPECT_EQ(big.next_page_token, rq::page_token(100));
  // Small jobs: the count decides; limit + 1 rows mean a next page, limit rows none.
  const auto counted = rq::fill_page(rows(6, 10), 5, kNoLiveView);
  EXPECT_EQ(counted.jobs.size(), 5u);
  EXPECT_EQ(counted.next_page_token, rq::page_token(96));
  EXPECT_TRUE(rq::fill_page(rows(5, 10), 5, kNoLiveView).next_page_token.empty());
}

TEST(JobPages, ALiveViewReplacesTheStoredRow) {
  const auto page = rq::fill_page(rows(2, 10), 5, [](const std::string& id) -> std::optional<v1::Job> {
    if (id != "job1") return std::nullopt;
    v1::Job live;
    live.set_name(wire::job_name(id));
    live.set_state(v1::RUNNING);
    return live;
  });
  ASSERT_EQ(page.jobs.size(), 2u);
  EXPECT_EQ(page.jobs[0].state(), v1::JOB_STATE_UNSPECIFIED);
  EXPECT_EQ(page.jobs[1].state(), v1::RUNNING);
}

TEST(JobPages, TokensAndStateFiltersHaveLimits) {
  try {
    rq::page_before("before:" + std::string(100, '1'));
    FAIL() << "a 107-character token was read";
  } catch (const server::ApiError& e) {
    EXPECT_NE(std::string(e.what()).find("page_token: 107 characters, at most 64"), std::string::npos) << e.what();
  }
  try {
    rq::check_states(std::vector<int>(17, v1::QUEUED));
    FAIL() << "17 states were taken";
  } catch (const server::ApiError& e) {
    EXPECT_NE(std::string(e.what()).find("states: 17 entries, at most 16"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(rq::check_states(std::vector<int>(16, v1::QUEUED)));
}

}  // namespace
}  // namespace metachron::test

#pragma once
// A single daemon's jobs (job_store.h): the SQLite index (store.h) and a frame file plus a
// checkpoint file per job under the data directory. The daemon is the store's only user (its
// data directory is locked), so claims, the queue of claimable jobs and cancel requests live in
// memory: a claim never expires, and at start every job the index shows QUEUED or RUNNING —
// what a previous run left unfinished — is claimable again, oldest first.
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

#include "server/job_store.h"
#include "server/store.h"

namespace metachron::wire {
class FrameLog;
}

namespace metachron::server {

class LocalJobStore : public JobStore {
 public:
  explicit LocalJobStore(Store& index);
  ~LocalJobStore() override;

  std::string what() const override { return "the daemon's job index"; }
  bool shared() const override { return false; }
  bool ready() const override { return true; }  // its own disk
  // Recovers what a previous run left: frame files without a job removed, unfinished jobs queued.
  void start(std::function<void()> frames_changed) override;
  void begin_shutdown(std::chrono::steady_clock::time_point) override {}
  void join() override {}

  Admission insert_queued(const std::string& id, const v1::Job& job, const std::string& spec, std::int64_t max_queued,
                          std::int64_t& queued) override;
  void update(const std::string& id, const v1::Job& job) override;
  std::optional<v1::Job> get(const std::string& id) const override;
  std::optional<std::string> spec(const std::string& id) const override;
  std::optional<std::string> find_request(const std::string& request_id) const override;
  std::vector<std::pair<std::int64_t, v1::Job>> list(const std::vector<int>& states, std::int64_t before,
                                                     int limit) const override;
  void remove(const std::string& id) override;

  std::optional<Claim> claim(const std::string& owner, std::chrono::milliseconds lease) override;
  void renew(const Claim&, std::chrono::milliseconds) override {}  // never expires
  void update_claimed(const Claim& claim, const v1::Job& job) override;
  void release(const Claim& claim) override;
  bool cancel_queued(const std::string& id, const v1::Job& cancelled) override;
  bool request_cancel(const std::string& id) override;
  bool cancel_requested(const std::string& id) const override;

  std::shared_ptr<JobData> open_data(const Claim& claim, std::chrono::milliseconds patience,
                                     std::atomic<bool>& lost) override;
  std::unique_ptr<FrameSource> frames(const std::string& id) const override;

 private:
  void recover();

  Store& index_;
  std::function<void()> frames_changed_;
  mutable std::mutex mu_;  // everything below
  std::deque<std::string> queue_;  // claimable, oldest first
  std::set<std::string> claimed_;
  std::set<std::string> cancel_requests_;
  std::map<std::string, std::shared_ptr<wire::FrameLog>> logs_;  // the unfinished jobs' frame files
  std::int64_t claims_ = 0;
};

}  // namespace metachron::server

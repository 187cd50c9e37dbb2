#pragma once
// A pool's jobs (job_store.h) in the PostgreSQL store the pool's daemons share (pg_store.h;
// docs/service.md "A pool of daemons"). Nothing about a job lives only on the daemon that runs
// it: its state, its frames and its checkpoint are in the store, so any daemon serves any job,
// and a job whose daemon dies is taken over once its lease runs out.
//
// Beside the engine it runs one listener, which waits for the store's frame notifications (the
// streams wake on them) and whose connection is the daemon's readiness probe. A running job's
// frames wait in memory for the job's next sync and reach the store in one transaction under
// its claim; streams serve only stored frames, so what a client has seen is never rewritten by
// a takeover's rerun.
#include <atomic>
#include <thread>

#include "server/job_store.h"
#include "server/pg_store.h"

namespace metachron::server {

class PoolJobStore final : public JobStore {
 public:
  explicit PoolJobStore(PgStore& store) : store_(store) {}
  ~PoolJobStore() override;

  std::string what() const override { return "the pool's job store"; }
  bool shared() const override { return true; }
  // The listener's connection is up and answers its pings.
  bool ready() const override { return reachable_; }
  void start(std::function<void()> frames_changed) override;
  void begin_shutdown(std::chrono::steady_clock::time_point t) override;
  void join() override;

  Admission insert_queued(const std::string& id, const v1::Job& job, const std::string& spec, std::int64_t max_queued,
                          std::int64_t& queued) override {
    return store_.insert_queued(id, job, spec, max_queued, queued);
  }
  void update(const std::string& id, const v1::Job& job) override { store_.update(id, job); }
  std::optional<v1::Job> get(const std::string& id) const override { return store_.get(id); }
  std::optional<std::string> spec(const std::string& id) const override { return store_.spec(id); }
  std::optional<std::string> find_request(const std::string& request_id) const override {
    return store_.find_request(request_id);
  }
  std::vector<std::pair<std::int64_t, v1::Job>> list(const std::vector<int>& states, std::int64_t before,
                                                     int limit) const override {
    return store_.list(states, before, limit);
  }
  void remove(const std::string& id) override { store_.remove(id); }

  std::optional<Claim> claim(const std::string& owner, std::chrono::milliseconds lease) override {
    return store_.claim(owner, lease);
  }
  void renew(const Claim& claim, std::chrono::milliseconds lease) override { store_.renew(claim, lease); }
  void update_claimed(const Claim& claim, const v1::Job& job) override { store_.update_claimed(claim, job); }
  // Nothing written: the lease runs out and the job is claimable again (the store that kept the
  // job from starting would most likely refuse a write too).
  void release(const Claim&) override {}
  bool cancel_queued(const std::string& id, const v1::Job& cancelled) override {
    return store_.cancel_queued(id, cancelled);
  }
  bool request_cancel(const std::string& id) override { return store_.request_cancel(id); }
  bool cancel_requested(const std::string& id) const override { return store_.cancel_requested(id); }

  std::shared_ptr<JobData> open_data(const Claim& claim, std::chrono::milliseconds patience,
                                     std::atomic<bool>& lost) override;
  std::unique_ptr<FrameSource> frames(const std::string& id) const override;

 private:
  void listener_loop();

  PgStore& store_;
  std::function<void()> frames_changed_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> reachable_{true};
  std::thread listener_;
};

}  // namespace metachron::server

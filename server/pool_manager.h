#pragma once
// The jobs of a daemon in a pool (issue 20; docs/service.md "A pool of daemons"): every daemon
// of the pool shares one PostgreSQL store (pg_store.h), takes submissions for the pool, and runs
// whatever job it claims. Nothing about a job lives only on the daemon that runs it: its state,
// its frames and its checkpoint are in the store, so every read (Get, List, StreamFrames) and
// Cancel works through any daemon, and a job whose daemon dies is taken over by another once its
// lease runs out.
//
// Threads: `workers` workers claim and run jobs; one keeper renews the leases of the running
// jobs, writes their progress to the store and picks up cancel requests made on other daemons
// (every keeper tick); one listener waits for the store's frame notifications and wakes the
// streams. Frames reach the store at every sync interval (and at the end), and streams serve
// only stored frames, so what a client has seen is never rewritten by a takeover's rerun.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/job_manager.h"
#include "server/jobs.h"
#include "server/pg_store.h"

namespace metachron::server {

struct ActiveJob;

struct PoolOptions {
  std::string daemon_name;  // shown in Job.daemon; unique in the pool
  std::chrono::milliseconds lease{10000};
  std::chrono::milliseconds poll{250};  // how often an idle worker looks for queued jobs
};

class PoolManager final : public Jobs {
 public:
  PoolManager(PgStore& store, ManagerOptions options, PoolOptions pool);
  ~PoolManager() override;
  PoolManager(const PoolManager&) = delete;
  PoolManager& operator=(const PoolManager&) = delete;

  void start() override;
  v1::Job submit(const v1::JobSpec& spec, const std::string& request_id) override;
  v1::Job get(const std::string& name, bool with_spec) const override;
  JobPage list(const std::vector<int>& states, int page_size, const std::string& page_token) const override;
  v1::Job cancel(const std::string& name) override;
  void remove(const std::string& name) override;
  void stream(const std::string& name, std::int64_t from_frame, bool omit_positions,
              const std::function<bool(const v1::Frame&)>& write, const std::function<bool()>& gone) const override;
  bool ready() const override { return store_reachable_; }
  void begin_shutdown() override;
  void join() override;

  // The claim every write names: "<daemon_name>/<random>", new for each start of the daemon.
  const std::string& owner() const { return owner_; }

 private:
  struct Running;
  void worker_loop();
  void run_claimed(const Claim& claim);
  void keeper_loop();
  void listener_loop();
  // The end of an attempt written under its claim (retried while the store is unreachable, for
  // at most one lease: after that the claim is lost anyway).
  void finish(Running& r, v1::JobState state, const v1::JobError* error);
  std::shared_ptr<Running> find_running(const std::string& id) const;
  std::optional<v1::Job> overlay(const std::string& id) const;  // the live view of a job run here
  // An ended job's stored frames found damaged or missing: recorded in its Job.data_loss (the
  // single daemon's rule, requests::add_data_loss), then the stream ends with kDataLoss.
  [[noreturn]] void frames_damaged(const v1::Job& job, std::int64_t first, std::int64_t last, std::int64_t recorded,
                                   const std::string& why) const;

  PgStore& store_;
  ManagerOptions opt_;
  PoolOptions pool_;
  std::string owner_;
  std::atomic<bool> stopping_{false};
  // The listener's connection to the store is up (listener_loop reconnects it every 500 ms).
  std::atomic<bool> store_reachable_{true};

  mutable std::mutex mu_;  // running_, submitted_
  std::condition_variable wake_;     // the workers: a submission here, or shutdown
  std::condition_variable stop_cv_;  // the keeper's tick
  std::uint64_t submitted_ = 0;
  std::map<std::string, std::shared_ptr<Running>> running_;
  std::mutex submit_mu_;

  mutable std::mutex frames_mu_;  // a notification's generation, for the streams
  mutable std::condition_variable frames_cv_;
  std::uint64_t frames_gen_ = 0;

  std::vector<std::thread> workers_;
  std::thread keeper_, listener_;
};

}  // namespace metachron::server

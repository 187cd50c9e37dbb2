#pragma once
// The job engine (docs/service.md "One job engine"): the one implementation of the daemon's jobs,
// whichever store holds them — a single daemon's own (LocalJobStore) or a pool's shared one
// (PoolJobStore). No gRPC here: service.cpp translates.
//
// - Requests (job_engine.cpp): submit under the store's queue limit, with retries of a request
//   id answered by the first job; get and list with the live view of the jobs running here;
//   cancel (a queued job at once, one running here by its flag, one running elsewhere by a request
//   its holder reads); delete of an ended job.
// - Workers (job_engine_workers.cpp): each claims the oldest claimable job from the store and
//   runs it (job_execution.h); the attempt's end is written under the claim. One keeper renews
//   the claims of the jobs running here, writes their progress where other daemons read it,
//   picks up cancel requests, and retries the ends the store could not record: such a job stays
//   here, ended, where GetJob and the streams see it, until its end is written or its claim is
//   lost (a pool then reruns it; a single daemon resumes it at its next start).
// - Streams (job_engine_stream.cpp): the stored frames in order, then the new ones as the store
//   says they came, until the job has ended.
// A job a run leaves unfinished (the daemon stopped, crashed, or lost its claim) is claimed
// again — by this daemon at its next start, or by another of the pool once the lease runs out —
// and resumes from its checkpoint; a rerun checks the frames it reproduces against the stored
// ones bit for bit, so the result equals an uninterrupted run.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "server/admission.h"
#include "server/job_store.h"
#include "server/jobs.h"

namespace metachron::server {

struct ActiveJob;

struct ManagerOptions {
  AdmissionOptions admission;
  int workers = 1;
  double sync_interval_s = 1.0;  // a running job's frames made durable at most this often
};

struct PoolOptions {
  std::string daemon_name;  // shown in Job.daemon of the jobs it runs in a pool; unique in the pool
  // How long a claim lasts unless renewed (a shared store: how soon a dead daemon's jobs are
  // taken over), and how long an unreachable store is retried before a run is interrupted.
  std::chrono::milliseconds lease{10000};
  // How often an idle worker asks the store for work it was not told of (other daemons'
  // submissions, expired leases); a submission here wakes one at once.
  std::chrono::milliseconds poll{250};
};

class JobEngine final : public Jobs {
 public:
  JobEngine(JobStore& store, ManagerOptions options, PoolOptions pool);
  ~JobEngine() override;
  JobEngine(const JobEngine&) = delete;
  JobEngine& operator=(const JobEngine&) = delete;

  void start() override;
  v1::Job submit(const v1::JobSpec& spec, const std::string& request_id) override;
  v1::ValidateSpecResponse validate(const v1::JobSpec& spec) const override;
  v1::Job get(const std::string& name, bool with_spec) const override;
  JobPage list(const std::vector<int>& states, int page_size, const std::string& page_token) const override;
  v1::Job cancel(const std::string& name) override;
  void remove(const std::string& name) override;
  void stream(const std::string& name, std::int64_t from_frame, bool omit_positions,
              const std::function<bool(const v1::Frame&)>& write, const std::function<bool()>& gone) const override;
  bool ready() const override { return store_.ready(); }
  void begin_shutdown() override;
  void join() override;

  // The claim every write names: "<daemon_name>/<random>", new for each start of the daemon.
  const std::string& owner() const { return owner_; }

 private:
  struct Running;
  void worker_loop();
  // Runs a claimed job to the end of its attempt; false when it could not be started.
  bool run_claimed(const Claim& claim);
  // The job's row as it starts: false (the claim released) when it cannot be started here.
  bool start_attempt(Running& r, std::optional<std::string>& spec);
  // The attempt's end closed and written (record_end): true when nothing is left to do.
  bool finish(Running& r, v1::JobState state, const v1::JobError* error);
  // Writes an ended attempt (r.done) under its claim: true once written or the claim is lost
  // (nothing more to do), false while the store refuses or cannot be reached (kept, retried).
  // Caller holds r.write_mu.
  bool record_end(Running& r);
  void keeper_loop();
  void keep(const std::shared_ptr<Running>& r);
  // Off the list of jobs claimed here (if it is still this attempt's entry).
  void forget(const std::shared_ptr<Running>& r);
  std::shared_ptr<Running> find_running(const std::string& id) const;
  std::optional<v1::Job> overlay(const std::string& id) const;  // the live view of a job run here
  void wake_streams() const;
  // A store call from a request: kUnavailable when the store cannot be reached (the client
  // retries, maybe on another daemon), kResourceExhausted or kInternal when it refuses.
  template <class F>
  auto through_store(F&& f) const -> decltype(f());
  // An ended job's stored frames found damaged or missing: recorded in its Job.data_loss
  // (requests::add_data_loss), then the stream ends with kDataLoss.
  [[noreturn]] void frames_damaged(const v1::Job& job, std::int64_t first, std::int64_t last, std::int64_t recorded,
                                   const std::string& why) const;

  JobStore& store_;
  ManagerOptions opt_;
  PoolOptions pool_;
  std::string owner_;
  std::atomic<bool> stopping_{false};

  mutable std::mutex mu_;  // running_, submitted_
  std::condition_variable wake_;     // the workers: a submission here, or shutdown
  std::condition_variable stop_cv_;  // the keeper's tick
  std::uint64_t submitted_ = 0;
  std::map<std::string, std::shared_ptr<Running>> running_;  // claimed here: running, or ended unrecorded
  std::mutex submit_mu_;

  mutable std::mutex frames_mu_;  // a change's generation, for the streams
  mutable std::condition_variable frames_cv_;
  mutable std::uint64_t frames_gen_ = 0;

  std::vector<std::thread> workers_;
  std::thread keeper_;
};

}  // namespace metachron::server

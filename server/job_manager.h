#pragma once
// The job manager: a bounded queue, a pool of workers that run jobs in parallel (each with its
// own thread count), cooperative cancellation, live progress, and the frame streams. It owns
// the in-memory view of the active (queued or running) jobs; the Store is the durable truth,
// written at every state change. No gRPC here: service.cpp translates.
//
// Crash recovery: jobs the index shows QUEUED or RUNNING at start are queued again. A worker
// reruns such a job from t = 0 — deterministic for a given spec — and stores only the frames
// after those already in its frame file (RunHooks::first_frame), after checking that the last
// stored frame is reproduced bit for bit; the result equals an uninterrupted run. Shutdown
// (SIGTERM) interrupts running jobs the same way: their frames are synced and they resume on
// the next start.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "metachron/v1/simulator.pb.h"
#include "server/admission.h"
#include "server/jobs.h"
#include "server/store.h"

namespace metachron::wire {
class FrameLog;
}

namespace metachron::server {

using wire::FrameLog;
struct ActiveJob;

struct ManagerOptions {
  AdmissionOptions admission;
  int workers = 1;
  double sync_interval_s = 1.0;  // fdatasync of a running job's frames at most this often
};

class JobManager final : public Jobs {
 public:
  JobManager(Store& store, ManagerOptions options);
  ~JobManager();
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  // Queues the jobs a previous run left unfinished, then starts the workers.
  void start() override;

  // All of these throw ApiError. Names are "jobs/{id}" or the bare id.
  v1::Job submit(const v1::JobSpec& spec, const std::string& request_id) override;
  v1::Job get(const std::string& name, bool with_spec) const override;
  JobPage list(const std::vector<int>& states, int page_size, const std::string& page_token) const override;
  v1::Job cancel(const std::string& name) override;
  void remove(const std::string& name) override;

  // Hands frames from_frame, from_frame + 1, ... to write(), first the stored ones, then the
  // live job's as they come; returns when the job has ended and all were written, or as soon
  // as write() returns false or gone() returns true (the client left). Throws ApiError
  // (kUnavailable) when the daemon shuts down first.
  void stream(const std::string& name, std::int64_t from_frame, bool omit_positions,
              const std::function<bool(const v1::Frame&)>& write, const std::function<bool()>& gone) const override;

  // Stops taking jobs, interrupts the running ones (they checkpoint: frames synced, state
  // QUEUED, resumed at the next start) and wakes every stream. Then join() waits for the workers.
  void begin_shutdown() override;
  void join() override;
  bool stopping() const { return stopping_.load(); }

 private:
  using Live = ActiveJob;
  std::shared_ptr<Live> find_live(const std::string& id) const;
  void recover();
  void worker_loop();
  std::shared_ptr<Live> next_job();
  void run_job(Live& live);
  void finish(Live& live, v1::JobState state, const v1::JobError* error);
  // Writes the job's row in the index. A failure (a full disk) is logged, never thrown from the
  // workers: the job goes on in memory, its row catches up at its next write, and a restart
  // resumes it from what the index last recorded. Returns whether it was written.
  bool record(const std::string& id, const v1::Job& job) const;
  // An ended job's frames found damaged: logged once, recorded in the job (Job.data_loss), and
  // the ApiError (kDataLoss) to end the stream with.
  [[noreturn]] void frames_damaged(const std::string& id, std::int64_t first, std::int64_t last,
                                   std::int64_t recorded, const std::string& why) const;

  Store& store_;
  ManagerOptions opt_;
  mutable std::mutex mu_;  // live_, queue_, queued_; taken before any Live::mu
  std::condition_variable queue_cv_;
  std::map<std::string, std::shared_ptr<Live>> live_;
  std::deque<std::string> queue_;
  int queued_ = 0;
  std::mutex submit_mu_;  // request_id check + insert
  std::atomic<bool> stopping_{false};
  std::vector<std::thread> workers_;
};

}  // namespace metachron::server

// Job manager: the workers. Each takes the oldest queued job and runs it (job_execution.h); at
// the end the job's state, summary or error is committed.
#include <spdlog/spdlog.h>

#include "wire/frame_log.h"
#include "server/job_execution.h"
#include "server/job_live.h"
#include "server/job_manager.h"

namespace metachron::server {

std::shared_ptr<JobManager::Live> JobManager::next_job() {
  std::unique_lock lock(mu_);
  for (;;) {
    queue_cv_.wait(lock, [&] { return stopping_.load() || !queue_.empty(); });
    if (stopping_) return nullptr;
    const std::string id = queue_.front();
    queue_.pop_front();
    auto it = live_.find(id);
    if (it == live_.end()) continue;  // cancelled while queued
    std::shared_ptr<Live> live = it->second;
    std::lock_guard job_lock(live->mu);
    if (live->job.state() != v1::QUEUED) continue;
    --queued_;
    live->job.set_state(v1::RUNNING);
    live->job.set_attempts(live->job.attempts() + 1);
    *live->job.mutable_start_time() = now_timestamp();
    live->job.clear_end_time();
    record(id, live->job);
    return live;
  }
}

void JobManager::worker_loop() {
  while (auto live = next_job()) {
    try {
      run_job(*live);
    } catch (const std::exception& e) {  // finish() itself failed (the index is unwritable)
      spdlog::error("{}: {}", describe(live->job), e.what());
    }
  }
}

void JobManager::run_job(Live& live) {
  const JobEnd end = execute_job(live, store_.spec(live.id), opt_, [this] { return stopping_.load(); });
  finish(live, end.state, end.error ? &*end.error : nullptr);
}

bool JobManager::record(const std::string& id, const v1::Job& job) const {
  try {
    store_.update(id, job);
    return true;
  } catch (const std::exception& e) {
    spdlog::error("{}: the index cannot record its state {} ({}); it goes on, and a restart resumes it from "
                  "what the index last recorded",
                  describe(job), v1::JobState_Name(job.state()), e.what());
    return false;
  }
}

void JobManager::finish(Live& live, v1::JobState state, const v1::JobError* error) {
  v1::Job done;
  bool recorded = false;
  {
    std::lock_guard lock(live.mu);
    v1::Job& job = live.job;
    requests::close_attempt(job, state, error, live.log->count());
    recorded = record(live.id, job);
    live.cv.notify_all();
    done = job;
  }
  // Unrecorded (a full disk), an ended job stays in memory, where GetJob finds its real state;
  // the index still says it runs, so a restart resumes it (from its checkpoint, kept for that).
  if (is_terminal(state) && recorded) {
    live.data->drop_checkpoint();  // only unfinished jobs resume
    std::lock_guard lock(mu_);
    live_.erase(live.id);
  }
  requests::log_attempt_end(done, "interrupted by shutdown; resumes at the next start");
}

}  // namespace metachron::server

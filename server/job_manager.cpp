// Job manager: submit, get, list, cancel, delete, recovery at start (job_runner.cpp runs the
// jobs, job_stream.cpp serves the frames).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <set>

#include "server/errors.h"
#include "wire/frame_log.h"
#include "server/job_live.h"
#include "server/job_manager.h"
#include "wire/wire.h"

namespace metachron::server {

JobManager::JobManager(Store& store, ManagerOptions options) : store_(store), opt_(std::move(options)) {}

JobManager::~JobManager() {
  begin_shutdown();
  join();
}

std::shared_ptr<JobManager::Live> JobManager::find_live(const std::string& id) const {
  std::lock_guard lock(mu_);
  auto it = live_.find(id);
  return it == live_.end() ? nullptr : it->second;
}

v1::Job JobManager::submit(const v1::JobSpec& spec, const std::string& request_id) {
  requests::check_submission(stopping_, request_id);
  auto replay = [&] {
    return requests::replay(*this, request_id.empty() ? std::nullopt : store_.find_request(request_id), spec,
                            request_id);
  };
  if (auto job = replay()) return *job;  // a retry: the first answer again, no new job

  const Admitted admitted = admit(spec, opt_.admission);  // slow part (mesh), outside the locks

  std::lock_guard submit_lock(submit_mu_);
  if (auto job = replay()) return *job;  // a concurrent retry won the race
  {
    std::lock_guard lock(mu_);
    if (queued_ >= opt_.admission.limits.max_queued)
      throw ApiError(ErrorCode::kResourceExhausted,
                     "the queue is full (" + std::to_string(queued_) +
                         " jobs waiting, --max-queued); retry later or submit to another daemon");
    ++queued_;  // reserved; released below if the insert fails
  }
  auto live = std::make_shared<Live>();
  live->job = requests::queued_job(spec, admitted.threads, admitted.frames_estimate, request_id);
  v1::Job& job = live->job;
  // As submitted (a retry compares against it); the thread count it runs with is job.threads.
  const std::string spec_bytes = spec.SerializeAsString();
  try {
    for (int attempt = 0;; ++attempt) {
      live->id = requests::new_id();
      job.set_name(wire::job_name(live->id));
      // The frame file first: a crash in between leaves an orphan file (removed at the next
      // start), never a job without its file.
      live->log = std::make_shared<FrameLog>(store_.frames_path(live->id), FrameLog::Mode::kAppend);
      live->data = std::make_shared<LocalJobData>(live->log, store_.checkpoint_path(live->id));
      if (store_.insert(live->id, job, spec_bytes)) break;
      if (attempt > 8) throw std::runtime_error("cannot allocate a job id");
    }
  } catch (...) {
    std::lock_guard lock(mu_);
    --queued_;
    throw;
  }
  {
    std::lock_guard lock(mu_);
    live_[live->id] = live;
    queue_.push_back(live->id);
  }
  queue_cv_.notify_one();
  spdlog::info("{}: submitted ({} nodes, {} frames expected, {} thread{})", describe(job), admitted.nodes,
               admitted.frames_estimate, admitted.threads, admitted.threads == 1 ? "" : "s");
  return job;
}

v1::Job JobManager::get(const std::string& name, bool with_spec) const {
  const std::string id = requests::job_id(name);
  v1::Job job;
  if (auto live = find_live(id)) {
    std::lock_guard lock(live->mu);
    job = live->job;
  } else if (auto stored = store_.get(id)) {
    job = std::move(*stored);
  } else {
    throw ApiError(ErrorCode::kNotFound, "job " + wire::job_name(id) + " not found");
  }
  if (with_spec) {
    const auto bytes = store_.spec(id);
    if (!bytes || !job.mutable_spec()->ParseFromString(*bytes))
      throw ApiError(ErrorCode::kNotFound, "job " + wire::job_name(id) + " not found");
  }
  return job;
}

JobPage JobManager::list(const std::vector<int>& states, int page_size, const std::string& token) const {
  const int limit = requests::page_limit(page_size);
  const std::int64_t before = requests::page_before(token);
  requests::check_states(states);
  return requests::fill_page(store_.list(states, before, limit + 1), limit,
                             [this](const std::string& id) -> std::optional<v1::Job> {
                               auto live = find_live(id);  // the live view has the current progress
                               if (!live) return std::nullopt;
                               std::lock_guard lock(live->mu);
                               return live->job;
                             });
}

v1::Job JobManager::cancel(const std::string& name) {
  const std::string id = requests::job_id(name);
  std::unique_lock lock(mu_);
  auto it = live_.find(id);
  if (it == live_.end()) {
    lock.unlock();
    const v1::Job job = get(id, false);  // NOT_FOUND when there is none
    throw ApiError(ErrorCode::kFailedPrecondition,
                   "job " + job.name() + " has already ended (" + v1::JobState_Name(job.state()) + ")");
  }
  std::shared_ptr<Live> live = it->second;
  std::lock_guard job_lock(live->mu);
  if (is_terminal(live->job.state()))  // ended, but kept in memory: the index could not record it
    throw ApiError(ErrorCode::kFailedPrecondition,
                   "job " + live->job.name() + " has already ended (" + v1::JobState_Name(live->job.state()) + ")");
  if (live->job.state() == v1::QUEUED) {
    // Never started: ends here. The worker that pops it later skips it.
    live->job.set_state(v1::CANCELLED);
    *live->job.mutable_end_time() = now_timestamp();
    live->job.mutable_error()->set_reason(v1::JobError::CANCELLED_BY_USER);
    live->job.mutable_error()->set_message("cancelled before it started");
    --queued_;
    if (record(id, live->job)) live_.erase(it);  // else kept in memory, as finish() does
    live->cv.notify_all();
    spdlog::info("{}: cancelled while queued", describe(live->job));
    return live->job;
  }
  live->cancel = true;  // the run polls it every few hundred steps and at every frame
  spdlog::info("{}: cancel requested", describe(live->job));
  return live->job;
}

void JobManager::remove(const std::string& name) {
  const std::string id = requests::job_id(name);
  if (auto live = find_live(id)) {
    std::lock_guard lock(live->mu);
    throw ApiError(ErrorCode::kFailedPrecondition,
                   "job " + live->job.name() + " is " + v1::JobState_Name(live->job.state()) + "; cancel it first");
  }
  const v1::Job job = get(id, false);
  store_.remove(id);
  std::error_code ec;
  std::filesystem::remove(store_.frames_path(id), ec);  // open streams keep their descriptor
  spdlog::info("{}: deleted", describe(job));
}

void JobManager::recover() {
  // Frame files without a job: a crash between creating the file and inserting the row, or
  // between deleting the row and the file.
  std::set<std::string> known;
  for (auto& id : store_.all_ids()) known.insert(id);
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(store_.frames_dir(), ec)) {
    const auto p = entry.path();
    if ((p.extension() == ".frames" || p.extension() == ".checkpoint" || p.extension() == ".tmp") &&
        !known.count(p.stem().string()))
      std::filesystem::remove(p, ec);
  }
  for (auto& [id, job] : store_.in_states({v1::QUEUED, v1::RUNNING})) {
    auto live = std::make_shared<Live>();
    live->id = id;
    live->job = job;
    try {
      live->log = std::make_shared<FrameLog>(store_.frames_path(id), FrameLog::Mode::kAppend);
      live->data = std::make_shared<LocalJobData>(live->log, store_.checkpoint_path(id));
    } catch (const std::exception& e) {
      live->job.set_state(v1::FAILED);
      live->job.mutable_error()->set_reason(v1::JobError::INTERNAL);
      live->job.mutable_error()->set_message(std::string("cannot reopen its frames after a restart: ") + e.what());
      record(id, live->job);
      spdlog::error("{}: {}", describe(job), live->job.error().message());
      continue;
    }
    const bool was_running = job.state() == v1::RUNNING;
    live->job.set_state(v1::QUEUED);
    live->job.mutable_progress()->set_frames(live->log->count());
    live->job.mutable_progress()->set_eta_s(0);
    record(id, live->job);
    if (live->log->dropped_bytes() > 0)
      spdlog::warn("{}: dropped a torn frame record ({} bytes) at the end of its frame file", describe(job),
                   live->log->dropped_bytes());
    spdlog::info("{}: recovered ({}), {} frames stored; queued to resume", describe(job),
                 was_running ? "was running" : "was queued", live->log->count());
    live_[id] = live;
    queue_.push_back(id);
    ++queued_;
  }
}

void JobManager::start() {
  {
    std::lock_guard lock(mu_);
    recover();
  }
  for (int i = 0; i < std::max(1, opt_.workers); ++i) workers_.emplace_back([this] { worker_loop(); });
}

void JobManager::begin_shutdown() {
  if (stopping_.exchange(true)) return;
  std::vector<std::shared_ptr<Live>> all;
  {
    std::lock_guard lock(mu_);
    for (auto& [id, live] : live_) all.push_back(live);
  }
  queue_cv_.notify_all();
  for (auto& live : all) {
    std::lock_guard lock(live->mu);
    live->cv.notify_all();
  }
}

void JobManager::join() {
  for (auto& t : workers_)
    if (t.joinable()) t.join();
  workers_.clear();
}

}  // namespace metachron::server

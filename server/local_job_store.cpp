// A single daemon's jobs: the SQLite index and the frame files (local_job_store.h).
#include "server/local_job_store.h"

#include <spdlog/spdlog.h>
#include <sqlite3.h>

#include <algorithm>
#include <filesystem>

#include "server/job_live.h"
#include "wire/frame_log.h"

namespace metachron::server {

namespace {

using wire::FrameLog;

// The index's and the frame files' errors as the store's kind (job_store.h): none of them is
// cured by retrying at once; a full disk is SQL's class 53, the rest an I/O error (58).
template <class F>
auto guarded(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const IndexError& e) {
    throw PermanentStoreError(e.what(), e.code == SQLITE_FULL ? "53100" : "58030");
  } catch (const PermanentStoreError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw PermanentStoreError(e.what(), "58030");
  }
}

// A frame file plus a checkpoint file beside it (atomically replaced); every appended frame is
// visible to the streams at once (they read the same file).
class LocalJobData final : public JobData {
 public:
  LocalJobData(std::shared_ptr<FrameLog> log, std::string checkpoint_path, std::function<void()> appended)
      : log_(std::move(log)), checkpoint_path_(std::move(checkpoint_path)), appended_(std::move(appended)) {}
  std::int64_t count() const override { return log_->count(); }
  std::string read(std::int64_t i) const override { return log_->read(i); }
  void append(const std::string& record) override {
    log_->append(record);
    if (appended_) appended_();
  }
  void sync() override { log_->sync(); }
  std::optional<Checkpoint> checkpoint() const override {
    std::error_code ec;
    if (!std::filesystem::exists(checkpoint_path_, ec)) return std::nullopt;
    return read_checkpoint(checkpoint_path_);
  }
  void save_checkpoint(const Checkpoint& c) override { write_checkpoint(checkpoint_path_, c); }
  void drop_checkpoint() override {
    std::error_code ec;
    std::filesystem::remove(checkpoint_path_, ec);
  }

 private:
  std::shared_ptr<FrameLog> log_;
  std::string checkpoint_path_;
  std::function<void()> appended_;
};

class LocalFrameSource final : public FrameSource {
 public:
  explicit LocalFrameSource(std::shared_ptr<FrameLog> log) : log_(std::move(log)) {}
  std::vector<std::string> read(std::int64_t first, int limit) override {
    std::vector<std::string> out;
    const std::int64_t end = std::min(log_->count(), first + limit);
    for (std::int64_t i = first; i < end; ++i) {
      try {
        out.push_back(log_->read(i));
      } catch (const std::exception& e) {
        if (i == first) throw FrameDamaged(i, e.what());
        break;  // asked again from there, it says why
      }
    }
    return out;
  }

 private:
  std::shared_ptr<FrameLog> log_;
};

}  // namespace

LocalJobStore::LocalJobStore(Store& index) : index_(index) {}
LocalJobStore::~LocalJobStore() = default;

void LocalJobStore::start(std::function<void()> frames_changed) {
  frames_changed_ = std::move(frames_changed);
  std::lock_guard lock(mu_);
  recover();
}

void LocalJobStore::recover() {
  // Frame files without a job: a crash between creating the file and inserting the row, or
  // between deleting the row and the file.
  std::set<std::string> known;
  for (auto& id : index_.all_ids()) known.insert(id);
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(index_.frames_dir(), ec)) {
    const auto p = entry.path();
    if ((p.extension() == ".frames" || p.extension() == ".checkpoint" || p.extension() == ".tmp") &&
        !known.count(p.stem().string()))
      std::filesystem::remove(p, ec);
  }
  for (auto& [id, stored] : index_.in_states({v1::QUEUED, v1::RUNNING})) {
    v1::Job job = stored;
    std::shared_ptr<FrameLog> log;
    try {
      log = std::make_shared<FrameLog>(index_.frames_path(id), FrameLog::Mode::kAppend);
    } catch (const std::exception& e) {
      job.set_state(v1::FAILED);
      job.mutable_error()->set_reason(v1::JobError::INTERNAL);
      job.mutable_error()->set_message(std::string("cannot reopen its frames after a restart: ") + e.what());
      spdlog::error("{}: {}", describe(job), job.error().message());
      try {
        index_.update(id, job);
      } catch (const std::exception& w) {
        spdlog::error("{}: not recorded: {}", describe(job), w.what());
      }
      continue;
    }
    const bool was_running = job.state() == v1::RUNNING;
    job.set_state(v1::QUEUED);
    job.mutable_progress()->set_frames(log->count());
    job.mutable_progress()->set_eta_s(0);
    try {  // what GetJob shows until it starts; unrecorded, the row's RUNNING says the same
      index_.update(id, job);
    } catch (const std::exception& e) {
      spdlog::error("{}: the index cannot record it queued again ({}); it is queued all the same", describe(job),
                    e.what());
    }
    if (log->dropped_bytes() > 0)
      spdlog::warn("{}: dropped a torn frame record ({} bytes) at the end of its frame file", describe(job),
                   log->dropped_bytes());
    spdlog::info("{}: recovered ({}), {} frames stored; queued to resume", describe(job),
                 was_running ? "was running" : "was queued", log->count());
    logs_[id] = std::move(log);
    queue_.push_back(id);
  }
}

JobStore::Admission LocalJobStore::insert_queued(const std::string& id, const v1::Job& job, const std::string& spec,
                                                 std::int64_t max_queued, std::int64_t& queued) {
  std::lock_guard lock(mu_);
  queued = static_cast<std::int64_t>(queue_.size());
  if (queued >= max_queued) return Admission::kQueueFull;
  const std::string path = index_.frames_path(id);
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return Admission::kTaken;
  return guarded([&] {
    // The frame file first: a crash in between leaves an orphan file (removed at the next
    // start), never a job without its file.
    auto log = std::make_shared<FrameLog>(path, FrameLog::Mode::kAppend);
    if (!index_.insert(id, job, spec)) return Admission::kTaken;
    logs_[id] = std::move(log);
    queue_.push_back(id);
    return Admission::kInserted;
  });
}

void LocalJobStore::update(const std::string& id, const v1::Job& job) {
  guarded([&] { index_.update(id, job); });
}

std::optional<v1::Job> LocalJobStore::get(const std::string& id) const {
  return guarded([&] { return index_.get(id); });
}

std::optional<std::string> LocalJobStore::spec(const std::string& id) const {
  return guarded([&] { return index_.spec(id); });
}

std::optional<std::string> LocalJobStore::find_request(const std::string& request_id) const {
  return guarded([&] { return index_.find_request(request_id); });
}

std::vector<std::pair<std::int64_t, v1::Job>> LocalJobStore::list(const std::vector<int>& states, std::int64_t before,
                                                                  int limit) const {
  return guarded([&] { return index_.list(states, before, limit); });
}

void LocalJobStore::remove(const std::string& id) {
  guarded([&] { index_.remove(id); });
  std::error_code ec;
  std::filesystem::remove(index_.frames_path(id), ec);  // open streams keep their descriptor
  std::filesystem::remove(index_.checkpoint_path(id), ec);
  std::lock_guard lock(mu_);
  logs_.erase(id);
  cancel_requests_.erase(id);
}

std::optional<Claim> LocalJobStore::claim(const std::string& owner, std::chrono::milliseconds) {
  std::lock_guard lock(mu_);
  while (!queue_.empty()) {
    const std::string id = queue_.front();
    const auto job = guarded([&] { return index_.get(id); });  // kept queued when this throws
    queue_.pop_front();
    if (!job || is_terminal(job->state())) continue;
    claimed_.insert(id);
    return Claim{id, owner, ++claims_, *job};
  }
  return std::nullopt;
}

void LocalJobStore::update_claimed(const Claim& claim, const v1::Job& job) {
  guarded([&] { index_.update(claim.job_id, job); });
  std::lock_guard lock(mu_);
  if (job.state() == v1::RUNNING) return;
  claimed_.erase(claim.job_id);
  if (job.state() == v1::QUEUED) {  // an interrupted attempt: first in line again
    queue_.push_front(claim.job_id);
    return;
  }
  logs_.erase(claim.job_id);
  cancel_requests_.erase(claim.job_id);
}

void LocalJobStore::release(const Claim& claim) {
  std::lock_guard lock(mu_);
  if (claimed_.erase(claim.job_id)) queue_.push_front(claim.job_id);
}

bool LocalJobStore::cancel_queued(const std::string& id, const v1::Job& cancelled) {
  std::lock_guard lock(mu_);
  auto it = std::find(queue_.begin(), queue_.end(), id);
  if (it == queue_.end()) return false;  // claimed (or not queued)
  guarded([&] { index_.update(id, cancelled); });
  queue_.erase(it);
  logs_.erase(id);
  cancel_requests_.erase(id);
  return true;
}

bool LocalJobStore::request_cancel(const std::string& id) {
  if (!get(id)) return false;
  std::lock_guard lock(mu_);
  cancel_requests_.insert(id);
  return true;
}

bool LocalJobStore::cancel_requested(const std::string& id) const {
  std::lock_guard lock(mu_);
  return cancel_requests_.count(id) > 0;
}

std::shared_ptr<JobData> LocalJobStore::open_data(const Claim& claim, std::chrono::milliseconds, std::atomic<bool>&) {
  std::shared_ptr<FrameLog> log;
  {
    std::lock_guard lock(mu_);
    auto it = logs_.find(claim.job_id);
    if (it == logs_.end()) {
      auto opened = guarded(
          [&] { return std::make_shared<FrameLog>(index_.frames_path(claim.job_id), FrameLog::Mode::kAppend); });
      it = logs_.emplace(claim.job_id, std::move(opened)).first;
    }
    log = it->second;
  }
  return std::make_shared<LocalJobData>(log, index_.checkpoint_path(claim.job_id), frames_changed_);
}

std::unique_ptr<FrameSource> LocalJobStore::frames(const std::string& id) const {
  {
    std::lock_guard lock(mu_);
    if (auto it = logs_.find(id); it != logs_.end()) return std::make_unique<LocalFrameSource>(it->second);
  }
  try {
    return std::make_unique<LocalFrameSource>(
        std::make_shared<FrameLog>(index_.frames_path(id), FrameLog::Mode::kRead));
  } catch (const std::exception& e) {
    throw FrameDamaged(-1, std::string("the frame file cannot be read: ") + e.what());
  }
}

}  // namespace metachron::server

#pragma once
// Internal to the job managers (job_*.cpp, pool_*.cpp): an active job's in-memory record and
// where its frames and checkpoint go while it runs.
#include <google/protobuf/util/time_util.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/checkpoint.h"
#include "metachron/v1/simulator.pb.h"

namespace metachron::wire {
class FrameLog;
}

namespace metachron::server {

using wire::FrameLog;

// Where a running job's frames and checkpoint are kept: the single daemon's frame file and
// checkpoint file (LocalJobData), or the pool's shared store (pool_manager.cpp). One writer (the
// job's worker); count() and read() may be called from streams concurrently.
class JobData {
 public:
  virtual ~JobData() = default;
  virtual std::int64_t count() const = 0;  // frames kept so far (appended, durable or not yet)
  // Of those, the frames a reader elsewhere can see now (what Job.progress.frames reports).
  virtual std::int64_t visible() const { return count(); }
  virtual std::string read(std::int64_t i) const = 0;
  virtual void append(const std::string& record) = 0;
  virtual void sync() = 0;  // every appended frame durable
  // The latest checkpoint, if any; throws CheckpointError when it is damaged.
  virtual std::optional<Checkpoint> checkpoint() const = 0;
  // Called only after sync(): a checkpoint never claims frames that are not stored.
  virtual void save_checkpoint(const Checkpoint& c) = 0;
  virtual void drop_checkpoint() = 0;
};

// A frame file plus a checkpoint file beside it (atomically replaced).
class LocalJobData final : public JobData {
 public:
  LocalJobData(std::shared_ptr<FrameLog> log, std::string checkpoint_path)
      : log_(std::move(log)), checkpoint_path_(std::move(checkpoint_path)) {}
  std::int64_t count() const override;
  std::string read(std::int64_t i) const override;
  void append(const std::string& record) override;
  void sync() override;
  std::optional<Checkpoint> checkpoint() const override;
  void save_checkpoint(const Checkpoint& c) override;
  void drop_checkpoint() override;

 private:
  std::shared_ptr<FrameLog> log_;
  std::string checkpoint_path_;
};

struct ActiveJob {
  std::string id;
  mutable std::mutex mu;  // guards job; streams wait on cv for frames / state
  std::condition_variable cv;
  v1::Job job;                      // BASIC view, always current; the store has it as of the last change
  std::atomic<bool> cancel{false};  // CancelJob on a running job
  std::shared_ptr<FrameLog> log;    // the single daemon's frame file (null in a pool)
  std::shared_ptr<JobData> data;    // where the run keeps its frames and checkpoint
};

inline bool is_terminal(v1::JobState s) { return s == v1::SUCCEEDED || s == v1::FAILED || s == v1::CANCELLED; }

inline google::protobuf::Timestamp now_timestamp() { return google::protobuf::util::TimeUtil::GetCurrentTime(); }

// "jobs/abc (display name)" for log lines.
inline std::string describe(const v1::Job& job) {
  return job.display_name().empty() ? job.name() : job.name() + " (" + job.display_name() + ")";
}

}  // namespace metachron::server

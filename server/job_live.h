#pragma once
// Internal to the job engine (job_engine*.cpp, *_job_store.cpp): a running job's in-memory
// record and where its frames and checkpoint go while it runs.
#include <google/protobuf/util/time_util.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/checkpoint.h"
#include "metachron/v1/simulator.pb.h"
#include "server/job_engine.h"

namespace metachron::server {

// Where a running job's frames and checkpoint are kept (JobStore::open_data): the single daemon's
// frame file and checkpoint file (local_job_store.cpp), or the pool's shared store
// (pool_job_store.cpp). One writer (the job's worker); count() and read() may be called
// concurrently.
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

struct ActiveJob {
  std::string id;
  mutable std::mutex mu;  // guards job
  v1::Job job;                      // BASIC view, always current; the store has it as of the last change
  std::atomic<bool> cancel{false};  // CancelJob on a running job
  std::shared_ptr<JobData> data;    // where the run keeps its frames and checkpoint
};

// A job claimed by this daemon: running, or ended with its end not yet written (record_end).
struct JobEngine::Running {
  std::shared_ptr<ActiveJob> live;
  Claim claim;
  std::atomic<bool> lost{false};  // another daemon holds the job now: stop, write nothing
  std::mutex write_mu;            // the keeper's writes against the worker's
  bool started = false;           // its start was written, or tried (under write_mu)
  bool done = false;              // the attempt has ended (under write_mu)
  v1::Job end;                    // its end, to be written while done (under write_mu)
  bool end_logged = false;        // an unrecorded end was logged (under write_mu)
};

inline bool is_terminal(v1::JobState s) { return s == v1::SUCCEEDED || s == v1::FAILED || s == v1::CANCELLED; }

inline google::protobuf::Timestamp now_timestamp() { return google::protobuf::util::TimeUtil::GetCurrentTime(); }

// "jobs/abc (display name)" for log lines.
inline std::string describe(const v1::Job& job) {
  return job.display_name().empty() ? job.name() : job.name() + " (" + job.display_name() + ")";
}

}  // namespace metachron::server

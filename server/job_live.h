#pragma once
// Internal to the job manager (job_*.cpp): an active job's in-memory record.
#include <google/protobuf/util/time_util.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>

#include "server/frame_log.h"
#include "server/job_manager.h"

namespace metachron::server {

struct JobManager::Live {
  std::string id;
  mutable std::mutex mu;  // guards job; streams wait on cv for frames / state
  std::condition_variable cv;
  v1::Job job;                      // BASIC view, always current; the Store has it as of the last change
  std::atomic<bool> cancel{false};  // CancelJob on a running job
  std::shared_ptr<FrameLog> log;    // the job's frame file, opened for append
};

inline bool is_terminal(v1::JobState s) { return s == v1::SUCCEEDED || s == v1::FAILED || s == v1::CANCELLED; }

inline google::protobuf::Timestamp now_timestamp() { return google::protobuf::util::TimeUtil::GetCurrentTime(); }

// "jobs/abc (display name)" for log lines.
inline std::string describe(const v1::Job& job) {
  return job.display_name().empty() ? job.name() : job.name() + " (" + job.display_name() + ")";
}

}  // namespace metachron::server

#pragma once
// The run of one job, the same in a single daemon and in a pool (job_engine_workers.cpp):
// the stored spec compiled to a model, run with its frames handed to the job's JobData (a rerun
// checks the stored ones bit for bit), checkpoints taken and resumed from, progress kept in the
// job's live view, and how it ended. What the end is recorded as is the caller's.
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "server/job_live.h"
#include "server/job_engine.h"

namespace metachron::server {

// Thrown by a JobData that can no longer keep the job's frames for this daemon (the pool's claim
// was taken over, the store stayed unreachable past the lease): the run stops without ending the
// job, which resumes wherever it is claimed next.
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JobEnd {
  v1::JobState state = v1::FAILED;  // SUCCEEDED, FAILED, CANCELLED, or QUEUED (interrupted: resumes later)
  std::optional<v1::JobError> error;
};

// `interrupted` says the run must stop now without ending the job (shutdown, a lost claim); the
// job's own cancel flag ends it CANCELLED. On success the summary is in live.job. Never throws.
// spec_bytes: the stored spec (nullopt when the store has none: the job FAILS, INTERNAL).
JobEnd execute_job(ActiveJob& live, const std::optional<std::string>& spec_bytes, const ManagerOptions& opt,
                   const std::function<bool()>& interrupted);

}  // namespace metachron::server

#pragma once
// What the gRPC service asks of a daemon's jobs (answered by the one job engine, job_engine.h,
// whichever store holds them). Every method throws ApiError; names are "jobs/{id}" or the bare id.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "metachron/v1/simulator.pb.h"

namespace metachron::server {

struct JobPage {
  std::vector<v1::Job> jobs;
  std::string next_page_token;
};

class Jobs {
 public:
  virtual ~Jobs() = default;
  // Starts the workers (after recovering what a previous run left unfinished, where that is the
  // daemon's to do).
  virtual void start() = 0;

  virtual v1::Job submit(const v1::JobSpec& spec, const std::string& request_id) = 0;
  // What submit() would refuse the spec for, stored nowhere: OK, or the ApiError it would throw.
  virtual v1::ValidateSpecResponse validate(const v1::JobSpec& spec) const = 0;
  virtual v1::Job get(const std::string& name, bool with_spec) const = 0;
  virtual JobPage list(const std::vector<int>& states, int page_size, const std::string& page_token) const = 0;
  virtual v1::Job cancel(const std::string& name) = 0;
  virtual void remove(const std::string& name) = 0;

  // Hands frames from_frame, from_frame + 1, ... to write(), first the stored ones, then the
  // live job's as they come; returns when the job has ended and all were written, or as soon
  // as write() returns false or gone() returns true (the client left). Throws ApiError
  // (kUnavailable) when the daemon shuts down first.
  virtual void stream(const std::string& name, std::int64_t from_frame, bool omit_positions,
                      const std::function<bool(const v1::Frame&)>& write,
                      const std::function<bool()>& gone) const = 0;

  // Whether the daemon can serve now (its readiness, grpc.health.v1): a pool's daemon is not
  // while its store cannot be reached. A single daemon's store is its own disk: always.
  virtual bool ready() const { return true; }

  // Stops taking jobs, interrupts the running ones (they checkpoint and resume later: at the
  // next start, or on another daemon of the pool) and wakes every stream. Then join() waits.
  virtual void begin_shutdown() = 0;
  virtual void join() = 0;
};

// The pieces of the engine's requests (job_requests.cpp).
namespace requests {
// SubmitJob's own checks: the daemon is not draining, the request id is well formed.
void check_submission(bool stopping, const std::string& request_id);
// A retried submission: the job its request id made first (`existing`, from the store's index
// of request ids; nullopt for none), without its spec, or kAlreadyExists when the spec differs.
std::optional<v1::Job> replay(const Jobs& jobs, const std::optional<std::string>& existing, const v1::JobSpec& spec,
                              const std::string& request_id);
// The id in a job name; kInvalidArgument naming the field when it is not one.
std::string job_id(const std::string& name);
// ListJobs: page size (0 = 50, at most 1000), the seq a page token continues before (0 =
// from the newest; a token has at most 64 characters), the states filter (at most 16 entries);
// kInvalidArgument for bad ones.
inline constexpr std::size_t kMaxPageTokenChars = 64;
inline constexpr std::size_t kMaxStates = 16;
// A page's jobs in at most this many serialized bytes (whatever its size says; one job at
// least), under the 4-MiB message limit of gRPC's clients by default.
inline constexpr std::size_t kMaxPageBytes = std::size_t{2} << 20;
int page_limit(int page_size);
std::int64_t page_before(const std::string& token);
std::string page_token(std::int64_t seq);
void check_states(const std::vector<int>& states);
// A page from the store's rows (newest first; `limit` + 1 asked for, so that one more says there
// is a next page), each job replaced by its live view where it has one, cut at `limit` jobs or
// kMaxPageBytes, whichever comes first; the token then continues after the last job given.
JobPage fill_page(std::vector<std::pair<std::int64_t, v1::Job>> rows, int limit,
                  const std::function<std::optional<v1::Job>(const std::string& id)>& live_view);
// A fresh job id: 12 hex digits from the OS's entropy.
std::string new_id();
// The record of a job just admitted (state QUEUED), before its id is chosen.
v1::Job queued_job(const v1::JobSpec& spec, int threads, std::int64_t frames_estimate, const std::string& request_id);
// A job's record at the end of an attempt: `state` with its error (or none), the progress closed
// (QUEUED, an interrupted attempt, resumes later and keeps no summary).
void close_attempt(v1::Job& job, v1::JobState state, const v1::JobError* error, std::int64_t frames);
// The log line of an attempt's end; `interrupted` says what happens to a job put back to QUEUED.
void log_attempt_end(const v1::Job& done, const char* interrupted);
// An ended job's stored frames first..last (of `recorded`) found damaged or missing: the finding
// ("frame 7 of 30 is lost: why") added to job.data_loss unless it is there already (true: the
// job changed and must be written back), and logged when new.
std::string frames_lost(std::int64_t first, std::int64_t last, std::int64_t recorded, const std::string& why);
bool add_data_loss(v1::Job& job, const std::string& what);
}  // namespace requests

}  // namespace metachron::server

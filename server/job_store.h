#pragma once
// What the job engine (job_engine.h) needs of the place its jobs live: rows with states, claims
// on them, frames, checkpoints and cancel requests (docs/service.md "One job engine"). Two
// stores answer it:
// - LocalJobStore (local_job_store.h): a single daemon's data directory — the SQLite index
//   (store.h) and a frame file per job. This daemon is the store's only user, so its claims live
//   in memory and never expire, and a job a previous run of the daemon left RUNNING is claimable
//   again at once (its owner is gone).
// - PoolJobStore (pool_job_store.h): the pool's PostgreSQL store (pg_store.h), shared by every
//   daemon of a pool, where a claim is a lease that its holder renews and another daemon takes
//   over once it runs out.
// The engine's rules (what a request checks, when a job starts and ends, what an unrecorded end
// does, how frames are streamed) are written once over this interface.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "metachron/v1/simulator.pb.h"

namespace metachron::server {

class JobData;

// The claim a daemon holds on a job: refused writes mean another daemon has taken the job over.
struct Claim {
  std::string job_id;
  std::string owner;
  std::int64_t number = 0;  // increases with every claim of the job: the fencing token
  v1::Job job;              // the job's row as claimed
};

class LostClaim : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The store answered with an error that retrying does not cure — a full disk (SQLSTATE class 53),
// a constraint (23), a data or schema error (22, 42), an I/O error (58) — as opposed to one that
// does (the connection lost, a serialization failure or deadlock, a timeout, the server shutting
// down), which stays a plain std::runtime_error. `sqlstate` is the SQL standard's code (the
// single daemon's SQLite errors are given the matching class).
class PermanentStoreError : public std::runtime_error {
 public:
  PermanentStoreError(const std::string& why, std::string code) : std::runtime_error(why), sqlstate(std::move(code)) {}
  std::string sqlstate;
};

// A stored frame that cannot be read back as it was written (its checksum does not match, its
// record is cut): `index` is the frame's; -1 when none of the job's frames can be read.
class FrameDamaged : public std::runtime_error {
 public:
  FrameDamaged(std::int64_t frame_index, const std::string& why) : std::runtime_error(why), index(frame_index) {}
  std::int64_t index;
};

// A job's stored frames, as a stream reads them: held for the stream's life.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Records first, first + 1, ... (at most limit), in order: the answer ends before the first
  // that cannot be read, and FrameDamaged when that is `first`.
  virtual std::vector<std::string> read(std::int64_t first, int limit) = 0;
};

class JobStore {
 public:
  virtual ~JobStore() = default;

  // "the pool's job store", "the daemon's job index": what errors and log lines call it.
  virtual std::string what() const = 0;
  // Whether other daemons read and write it: a running job's progress is then written to it (they
  // serve it from there) and Job.daemon names the daemon running it.
  virtual bool shared() const = 0;
  // Whether it can be reached now (the daemon's readiness).
  virtual bool ready() const = 0;

  // Starts what the store runs beside the engine (a pool's notification listener);
  // `frames_changed` is called whenever a job's stored frames or state may have changed.
  virtual void start(std::function<void()> frames_changed) = 0;
  // No call waits past `t` (the daemon shuts down), then what start() began stops.
  virtual void begin_shutdown(std::chrono::steady_clock::time_point t) = 0;
  virtual void join() = 0;

  // --- rows -------------------------------------------------------------------------------------
  // A QUEUED job inserted under the store-wide queue limit: kQueueFull (nothing written) when
  // `max_queued` jobs wait already (`queued` gets the count seen); kTaken when the id is.
  enum class Admission { kInserted, kTaken, kQueueFull };
  virtual Admission insert_queued(const std::string& id, const v1::Job& job, const std::string& spec,
                                  std::int64_t max_queued, std::int64_t& queued) = 0;
  // Rewrites an ended job's row (its data-loss finding).
  virtual void update(const std::string& id, const v1::Job& job) = 0;
  virtual std::optional<v1::Job> get(const std::string& id) const = 0;
  virtual std::optional<std::string> spec(const std::string& id) const = 0;
  virtual std::optional<std::string> find_request(const std::string& request_id) const = 0;
  // (seq, job), newest first, seq < before (0 = from the newest), in `states` (empty = all).
  virtual std::vector<std::pair<std::int64_t, v1::Job>> list(const std::vector<int>& states, std::int64_t before,
                                                             int limit) const = 0;
  // An ended job, its frames and its checkpoint.
  virtual void remove(const std::string& id) = 0;

  // --- claims -----------------------------------------------------------------------------------
  // The oldest claimable job (queued, or running under a claim whose holder is gone), now held
  // by `owner` (state RUNNING in a shared store); nullopt when there is none.
  virtual std::optional<Claim> claim(const std::string& owner, std::chrono::milliseconds lease) = 0;
  // Extends the claim's lease; LostClaim when the job was taken over (or removed).
  virtual void renew(const Claim& claim, std::chrono::milliseconds lease) = 0;
  // The claimed job's row written (an ended state releases the claim); LostClaim after a takeover.
  virtual void update_claimed(const Claim& claim, const v1::Job& job) = 0;
  // The claim given up without a write (the job could not be started here): claimable again.
  virtual void release(const Claim& claim) = 0;
  // A queued job nobody holds, written as `cancelled` at once: false when it is not queued and
  // unclaimed any more (request_cancel then).
  virtual bool cancel_queued(const std::string& id, const v1::Job& cancelled) = 0;
  // A cancel for whoever holds the job (false when there is no such job), read by its holder.
  virtual bool request_cancel(const std::string& id) = 0;
  virtual bool cancel_requested(const std::string& id) const = 0;

  // --- a claimed job's frames and checkpoint (job_live.h) -------------------------------------
  // `lost` is set when the store finds the claim taken over; `patience`: how long an unreachable
  // store is retried before the run is interrupted (RunInterrupted).
  virtual std::shared_ptr<JobData> open_data(const Claim& claim, std::chrono::milliseconds patience,
                                             std::atomic<bool>& lost) = 0;
  // The job's stored frames for a stream; FrameDamaged (index -1) when they cannot be opened.
  virtual std::unique_ptr<FrameSource> frames(const std::string& id) const = 0;
};

}  // namespace metachron::server

#pragma once
// The shared job store of a pool of daemons (issue 20): jobs, their states, their frames and the
// claims on them in one PostgreSQL database, through libpq. The SQLite Store (store.h) stays the
// zero-setup store of a single daemon; this one is what several daemons on several hosts share.
//
// What it adds to the single daemon's index:
// - Claims with leases. A daemon takes the oldest claimable job — queued, or running under a
//   lease that has expired (its daemon died) — with SELECT ... FOR NO KEY UPDATE SKIP LOCKED, so two
//   daemons never take the same job, and renews its lease while it runs the job. Every write a
//   daemon makes for a claimed job names the claim (owner and claim number): a daemon whose
//   lease expired and whose job was taken over finds its writes refused (LostClaim) instead of
//   overwriting the new owner's (fencing).
// - Frames in the database (one row per frame record, keyed by job and index, with a CRC-32C
//   checked on every read), appended under the claim without locking the job's row, so any daemon
//   serves any job's frames; each append notifies channel "metachron_frames" with the job id,
//   so that streams on other daemons wake within the notification's latency instead of polling.
// - A cancel request per job, set by whichever daemon receives the Cancel, read by the owner.
// - Versioned schema migrations (table metachron_schema); a database whose schema is newer than
//   this build knows is refused with an error naming both versions.
// Thread-safe: one connection behind a mutex (writes are few and small; frames are batched by
// the caller's sync interval). A broken connection is reopened once per call before failing;
// every connection has bounded connects, keepalives and statement, lock and idle-transaction
// timeouts (open_connection in pg_store.cpp), and every call ends by its deadline — waiting for
// the connection and for the database's answer — with a std::runtime_error when the database
// does not answer in time (it hangs: stopped processes, a stalled disk), the connection then
// dropped and opened anew by the next call.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "metachron/v1/simulator.pb.h"
#include "server/job_store.h"

struct pg_conn;

namespace metachron::server {

class PgStore {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr int kSchemaVersion = 4;
  // How long a call waits (for the connection, then for the answer) unless the request's
  // deadline (call_deadline.h) is sooner: above the session's 15-s statement timeout, so that a slow statement is ended by
  // the server first.
  static constexpr std::chrono::seconds kCallPatience{20};
  // No call waits past `t` from now on (the daemon shuts down: what waits on a hung database
  // gives up, its job's lease runs out and the pool resumes it).
  void cap_deadlines(Clock::time_point t);
  // conninfo: a libpq connection string or URI (postgresql://...). Connects, applies the
  // migrations this build knows (under an advisory lock, so daemons starting together do not
  // race) and throws std::runtime_error for an unreachable server or a schema it does not know.
  explicit PgStore(std::string conninfo);
  ~PgStore();
  PgStore(const PgStore&) = delete;
  PgStore& operator=(const PgStore&) = delete;

  int schema_version() const;

  // --- the single daemon's index, the same semantics as Store ---------------------------------
  bool insert(const std::string& id, const v1::Job& job, const std::string& spec);
  // insert() of a QUEUED job under the pool-wide queue limit: the waiting jobs counted and the job
  // inserted under one transaction-scoped advisory lock, so daemons admitting at once never pass
  // the limit together. kQueueFull (nothing written) when `max_queued` jobs wait already;
  // `queued` gets the count seen.
  using Admission = JobStore::Admission;
  Admission insert_queued(const std::string& id, const v1::Job& job, const std::string& spec, std::int64_t max_queued,
                          std::int64_t& queued);
  void update(const std::string& id, const v1::Job& job);
  std::optional<v1::Job> get(const std::string& id) const;
  std::optional<std::string> spec(const std::string& id) const;
  std::optional<std::string> find_request(const std::string& request_id) const;
  std::vector<std::pair<std::int64_t, v1::Job>> list(const std::vector<int>& states, std::int64_t before,
                                                     int limit) const;
  std::vector<std::string> all_ids() const;
  void remove(const std::string& id);

  // --- claims ---------------------------------------------------------------------------------
  // The oldest queued job, or a running one whose lease has expired, now held by `owner` for
  // `lease` (state RUNNING); nullopt when there is none.
  std::optional<Claim> claim(const std::string& owner, std::chrono::milliseconds lease);
  // Extends the lease; throws LostClaim when the job was taken over (or removed).
  void renew(const Claim& claim, std::chrono::milliseconds lease);
  // The job's row written under the claim (its state may end it: the claim is then released).
  void update_claimed(const Claim& claim, const v1::Job& job);
  // A queued job no daemon holds, written as `cancelled` (its state CANCELLED) in one statement:
  // false when it is not queued and unclaimed any more (a daemon took it: request_cancel then).
  bool cancel_queued(const std::string& id, const v1::Job& cancelled);
  // Jobs in these states, pool-wide.
  std::int64_t count(const std::vector<int>& states) const;
  // Which daemon holds the job's current claim ("" for none).
  std::string owner(const std::string& id) const;

  // --- cancel requests ------------------------------------------------------------------------
  // false if there is no such job.
  bool request_cancel(const std::string& id);
  bool cancel_requested(const std::string& id) const;

  // --- checkpoints (core/checkpoint.h's serialized form), one per unfinished job ---------------
  // Under the claim; throws LostClaim after a takeover.
  void save_checkpoint(const Claim& claim, const std::string& record);
  std::optional<std::string> checkpoint(const std::string& id) const;
  void drop_checkpoint(const std::string& id);

  // --- settings the pool's daemons share (pool_auth.h) ------------------------------------------
  std::optional<std::string> setting(const std::string& key) const;
  // false (nothing written) when the key has a value already: the first daemon's stays.
  bool insert_setting(const std::string& key, const std::string& value);
  void put_setting(const std::string& key, const std::string& value);

  // --- frames ---------------------------------------------------------------------------------
  // Frame records (wire.h's serialized Frame) from `first`, in order, under the claim; a record
  // already stored at an index must be the same bytes (a resumed run's rerun), else LostClaim's
  // sibling std::runtime_error is thrown: the store never holds two versions of a frame.
  void append_frames(const Claim& claim, std::int64_t first, const std::vector<std::string>& records);
  // Records first, first + 1, ... (at most limit), in order, each checked against its CRC-32C:
  // the answer ends before the first that does not match, and FrameDamaged when that is `first`.
  std::vector<std::string> frames(const std::string& id, std::int64_t first, int limit) const;
  std::int64_t frame_count(const std::string& id) const;

  // Waits up to `timeout` for a frame notification on a listening connection of its own (see
  // FrameListener); separate from the store's connection so that waiting never blocks writes.
  class FrameListener {
   public:
    explicit FrameListener(const std::string& conninfo);
    ~FrameListener();
    FrameListener(const FrameListener&) = delete;
    FrameListener& operator=(const FrameListener&) = delete;
    // The job ids notified since the last call (empty on timeout or a lost connection).
    std::vector<std::string> wait(std::chrono::milliseconds timeout);
    // false once the connection is lost (the server restarted): open a new listener.
    bool healthy() const;
    // A round trip within kListenerPatienceS: false (and the connection closed, healthy() false)
    // when the server does not answer — it hangs, which TCP keepalives do not see.
    bool ping();
    static constexpr int kListenerPatienceS = 3;

   private:
    pg_conn* conn_ = nullptr;
  };
  const std::string& conninfo() const { return conninfo_; }
  // Fault injection for the tests: append_frames waits this long inside its transaction after
  // the batch's first insert, as a daemon stopped there (SIGSTOP, a partition) would. 0 = never.
  void stall_in_frames_transaction(std::chrono::milliseconds d) { stall_in_frames_transaction_ = d; }

 private:
  class Result;
  // Takes the connection for one call, by the call's deadline (CallDeadline, or kCallPatience
  // from now), which run() then keeps to; throws std::runtime_error when it is not free in time.
  std::unique_lock<std::timed_mutex> acquire() const;
  Clock::time_point deadline() const;  // the current call's, or the shutdown cap if sooner
  void connect() const;
  void drop_connection() const;
  void migrate();
  // Runs a statement with text parameters (binary where binary_mask has the parameter's bit),
  // reconnecting once when the connection is found broken. Caller holds mu_.
  Result run(const char* sql, const std::vector<std::string>& params = {}, unsigned binary_mask = 0) const;
  // The job's row; UniqueViolation when its id or request id is taken. Caller holds mu_.
  void insert_row(const std::string& id, const v1::Job& job, const std::string& spec) const;
  // BEGIN, body, COMMIT; ROLLBACK and rethrow when the body throws. Caller holds mu_.
  void in_transaction(const std::function<void()>& body) const;
  std::string conninfo_;
  mutable pg_conn* conn_ = nullptr;
  mutable bool in_transaction_ = false;  // no reconnect-and-retry inside one
  mutable std::timed_mutex mu_;
  mutable Clock::time_point deadline_{};  // of the call holding mu_
  std::atomic<Clock::rep> cap_{Clock::time_point::max().time_since_epoch().count()};
  std::chrono::milliseconds stall_in_frames_transaction_{0};
};

}  // namespace metachron::server

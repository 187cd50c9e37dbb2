#include "server/pg_store.h"

#include <libpq-fe.h>
#include <poll.h>

#include <algorithm>
#include <cstdlib>
#include <thread>

#include "server/call_deadline.h"
#include "wire/crc32c.h"
#include "server/job_row.h"

namespace metachron::server {

namespace {

// The advisory lock that serializes migrations among daemons starting together.
constexpr std::int64_t kMigrationLock = 0x6d6368726f6e;  // "mchron"
// The one that serializes admissions against the pool's queue limit (insert_queued).
constexpr std::int64_t kQueueLock = 0x6d6368717565;      // "mchque"

// Migration N brings the schema from version N - 1 to N. Append, never edit: a database keeps
// the versions it was migrated through.
constexpr const char* kMigrations[] = {
    // 1: jobs with claims and cancel requests; frames.
    R"sql(
CREATE TABLE jobs (
  seq              bigserial PRIMARY KEY,          -- creation order, for paging and claiming
  id               text NOT NULL UNIQUE,
  request_id       text UNIQUE,                    -- NULL when the client gave none
  state            integer NOT NULL,               -- metachron.v1.JobState
  spec             bytea NOT NULL,                 -- serialized metachron.v1.JobSpec
  job              bytea NOT NULL,                 -- serialized metachron.v1.Job, BASIC view
  owner            text,                           -- the daemon holding the claim
  claim_no         bigint NOT NULL DEFAULT 0,      -- fencing token: +1 per claim
  lease_until      timestamptz,                    -- the claim's end unless renewed
  cancel_requested boolean NOT NULL DEFAULT false
);
CREATE INDEX jobs_by_state ON jobs (state, seq);
CREATE TABLE frames (
  job_id text NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  idx    bigint NOT NULL,
  record bytea NOT NULL,
  PRIMARY KEY (job_id, idx)
);
)sql",
    // 2: the latest checkpoint of each unfinished job, so that a takeover resumes from it.
    R"sql(
CREATE TABLE checkpoints (
  job_id text PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
  record bytea NOT NULL                            -- core/checkpoint.h's serialized form
);
)sql",
    // 3: a CRC-32C of each frame record, verified on every read: PostgreSQL's own page checksums
    // are off by default, and a changed byte must not be served as a frame. Rows stored before
    // (NULL) are read unverified.
    R"sql(
ALTER TABLE frames ADD COLUMN crc bigint;
)sql",
    // 4: settings the pool's daemons share, such as the auth every one of them requires.
    R"sql(
CREATE TABLE pool_settings (
  key   text PRIMARY KEY,
  value text NOT NULL
);
)sql",
};
static_assert(std::size(kMigrations) == PgStore::kSchemaVersion, "one migration per schema version");

// A PostgreSQL int[] literal: {1,2,3}.
std::string int_array(const std::vector<int>& values) {
  std::string out = "{";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out += ',';
    out += std::to_string(values[i]);
  }
  return out + "}";
}

v1::Job parse_job(const std::string& bytes) { return parse_job_row(bytes, "job store"); }

// libpq's messages end in a newline and may span lines ("DETAIL: ..."): one line for a log.
std::string one_line(const char* message) {
  std::string out;
  for (const char* p = message ? message : ""; *p; ++p) {
    const char c = (*p == '\n' || *p == '\t') ? ' ' : *p;
    if (c == ' ' && (out.empty() || out.back() == ' ')) continue;
    out += c;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

// The server's errors that no retry cures (PermanentStoreError); the others (08 connection, 40
// serialization and deadlock, 55P03 lock timeout, 57 cancels, timeouts and shutdowns, 53200 out
// of memory, 53300 too many connections) pass.
bool permanent_error(const std::string& sqlstate) {
  if (sqlstate == "53100" || sqlstate == "53400") return true;  // disk full, a configuration limit
  const std::string cls = sqlstate.substr(0, 2);
  return cls == "22" || cls == "23" || cls == "42" || cls == "54" || cls == "58" || cls == "XX";
}

// SQLSTATE 23505: an insert met a UNIQUE constraint.
struct UniqueViolation : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Waits until the command sent on `c` has its answer, reading `deadline()` again at every slice
// of at most 100 ms (a deadline brought forward, at shutdown, is seen at once). false when the
// answer did not come by the deadline: the connection's state is then unknown, the caller
// closes it. true also for a broken connection (PQgetResult then says why).
template <class Deadline>
bool await_answer(PGconn* c, const Deadline& deadline) {
  for (;;) {
    const int unsent = PQflush(c);  // nonblocking connection: 1 while the request is still going out
    if (unsent < 0) return true;
    if (unsent == 0 && (!PQconsumeInput(c) || !PQisBusy(c))) return true;
    const auto left = deadline() - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) return false;
    const auto slice = std::min<std::chrono::steady_clock::duration>(left, std::chrono::milliseconds(100));
    pollfd fd{PQsocket(c), static_cast<short>(POLLIN | (unsent ? POLLOUT : 0)), 0};
    if (fd.fd < 0) return true;
    poll(&fd, 1, static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(slice).count()) + 1);
  }
}

// Sends one command (several statements when there are no parameters: the simple protocol) and
// returns its last result, or nullptr with *timed_out when no answer came by the deadline.
template <class Deadline>
PGresult* exec_until(PGconn* c, const char* sql, const std::vector<const char*>& values, const std::vector<int>& lengths,
                     const std::vector<int>& formats, const Deadline& deadline, bool* timed_out) {
  *timed_out = false;
  const bool sent = values.empty() ? PQsendQuery(c, sql)
                                   : PQsendQueryParams(c, sql, static_cast<int>(values.size()), nullptr, values.data(),
                                                       lengths.data(), formats.data(), 0);
  if (!sent) return nullptr;
  PGresult* last = nullptr;
  for (;;) {
    if (!await_answer(c, deadline)) {
      PQclear(last);
      *timed_out = true;
      return nullptr;
    }
    PGresult* r = PQgetResult(c);
    if (!r) return last;
    PQclear(last);
    last = r;
  }
}

// A command with a fixed deadline and no parameters: whether it succeeded.
bool exec_ok(PGconn* c, const char* sql, std::chrono::steady_clock::time_point deadline) {
  bool timed_out = false;
  PGresult* r = exec_until(c, sql, {}, {}, {}, [&] { return deadline; }, &timed_out);
  const bool ok = r && (PQresultStatus(r) == PGRES_COMMAND_OK || PQresultStatus(r) == PGRES_TUPLES_OK);
  PQclear(r);
  return ok;
}

// A connection; throws when the server cannot be reached within `connect_timeout_s` seconds.
// Its notices ("relation already exists, skipping", a shutdown's warning) are silenced: they
// are not the daemon's to print, errors reach the caller as exceptions.
//
// Nothing waits on the server without bound (docs/service.md, "A pool of daemons"): the connect
// gives up after its timeout; TCP keepalives find a peer that vanished (a partition) in ~25 s
// instead of Linux's 2 h; the session's own timeouts end a statement after 15 s, a lock wait
// after 10 s, and a transaction of this session left idle for 5 s (its daemon stalled: SIGSTOP,
// a partition) so that the locks it holds never outlive it; and every command waits for its
// answer only until its call's deadline (a database that hangs answers nothing, keepalives
// included). The connection is nonblocking, so that sending waits no longer than receiving.
// The URL's own settings win over these defaults.
PGconn* open_connection(const std::string& conninfo, int connect_timeout_s = 10) {
  const std::string timeout = std::to_string(std::max(2, connect_timeout_s));
  const char* keys[] = {"connect_timeout", "keepalives", "keepalives_idle", "keepalives_interval",
                        "keepalives_count", "options", "dbname", nullptr};
  const char* values[] = {timeout.c_str(), "1", "10", "5", "3",
                          "-c statement_timeout=15s -c lock_timeout=10s -c idle_in_transaction_session_timeout=5s",
                          conninfo.c_str(), nullptr};
  PGconn* c = PQconnectdbParams(keys, values, 1);
  if (!c || PQstatus(c) != CONNECTION_OK) {
    const std::string why = c ? one_line(PQerrorMessage(c)) : "out of memory";
    PQfinish(c);
    throw std::runtime_error("job store: cannot connect to PostgreSQL: " + why);
  }
  PQsetNoticeProcessor(c, [](void*, const char*) {}, nullptr);
  if (PQsetnonblocking(c, 1) != 0) {
    PQfinish(c);
    throw std::runtime_error("job store: cannot make the connection nonblocking");
  }
  return c;
}

}  // namespace

// A PGresult, cleared on scope exit; columns read as text (bytea unescaped).
class PgStore::Result {
 public:
  explicit Result(PGresult* r) : r_(r) {}
  ~Result() { PQclear(r_); }
  Result(Result&& o) noexcept : r_(o.r_) { o.r_ = nullptr; }
  Result(const Result&) = delete;
  Result& operator=(const Result&) = delete;
  int rows() const { return PQntuples(r_); }
  int affected() const { return std::atoi(PQcmdTuples(r_)); }
  bool null(int row, int col) const { return PQgetisnull(r_, row, col); }
  std::string text(int row, int col) const { return PQgetvalue(r_, row, col); }
  std::int64_t integer(int row, int col) const { return std::strtoll(PQgetvalue(r_, row, col), nullptr, 10); }
  std::string bytes(int row, int col) const {
    std::size_t n = 0;
    unsigned char* p = PQunescapeBytea(reinterpret_cast<const unsigned char*>(PQgetvalue(r_, row, col)), &n);
    if (!p) throw std::runtime_error("job store: out of memory reading a bytea column");
    std::string out(reinterpret_cast<const char*>(p), n);
    PQfreemem(p);
    return out;
  }

 private:
  PGresult* r_;
};

void PgStore::cap_deadlines(Clock::time_point t) { cap_.store(t.time_since_epoch().count()); }

PgStore::Clock::time_point PgStore::deadline() const {
  const Clock::time_point cap{Clock::duration(cap_.load())};
  return std::min(deadline_, cap);
}

std::unique_lock<std::timed_mutex> PgStore::acquire() const {
  const Clock::time_point cap{Clock::duration(cap_.load())};
  const Clock::time_point own = Clock::now() + kCallPatience;
  const Clock::time_point due = std::min({CallDeadline::current().value_or(own), own, cap});
  std::unique_lock lock(mu_, std::defer_lock);
  if (!lock.try_lock_until(due))
    throw std::runtime_error("job store: busy: the call before this one still waits for PostgreSQL (the database "
                             "hangs or is overloaded)");
  deadline_ = due;
  return lock;
}

PgStore::PgStore(std::string conninfo) : conninfo_(std::move(conninfo)) {
  auto lock = acquire();
  connect();
  migrate();
}

PgStore::~PgStore() { PQfinish(conn_); }

void PgStore::connect() const {
  PQfinish(conn_);
  conn_ = nullptr;
  const auto left = std::chrono::duration_cast<std::chrono::seconds>(deadline() - Clock::now()).count();
  if (left < 1) throw std::runtime_error("job store: no time left to reconnect to PostgreSQL within the call's deadline");
  conn_ = open_connection(conninfo_, static_cast<int>(std::min<long long>(left, 10)));
}

void PgStore::drop_connection() const {
  PQfinish(conn_);
  conn_ = nullptr;
}

PgStore::Result PgStore::run(const char* sql, const std::vector<std::string>& params, unsigned binary_mask) const {
  std::vector<const char*> values(params.size());
  std::vector<int> lengths(params.size()), formats(params.size());
  for (std::size_t i = 0; i < params.size(); ++i) {
    values[i] = params[i].data();
    lengths[i] = static_cast<int>(params[i].size());
    formats[i] = (binary_mask >> i) & 1u;
  }
  for (int attempt = 0;; ++attempt) {
    if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
      if (in_transaction_) throw std::runtime_error("job store: the connection was lost within a transaction");
      connect();
    }
    bool timed_out = false;
    PGresult* r = exec_until(conn_, sql, values, lengths, formats, [this] { return deadline(); }, &timed_out);
    if (timed_out) {
      drop_connection();  // its state is unknown; the next call opens a new one
      throw std::runtime_error("job store: no answer from PostgreSQL within the call's deadline (the database hangs "
                               "or is overloaded)");
    }
    const ExecStatusType status = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
    if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return Result(r);
    const char* state = r ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
    const std::string sqlstate = state ? state : "";
    const std::string why = one_line(r ? PQresultErrorMessage(r) : PQerrorMessage(conn_));
    PQclear(r);
    // A connection the server dropped (a restart): reconnect and run the statement once more.
    // Only outside a transaction: a statement there is its own transaction, which either
    // committed before the drop or did not run; inside one the whole transaction has failed.
    if (attempt == 0 && !in_transaction_ && PQstatus(conn_) != CONNECTION_OK) continue;
    if (sqlstate == "23505") throw UniqueViolation("job store: " + why);
    if (permanent_error(sqlstate)) throw PermanentStoreError("job store: " + why + " (SQLSTATE " + sqlstate + ")", sqlstate);
    throw std::runtime_error("job store: " + why);
  }
}

void PgStore::in_transaction(const std::function<void()>& body) const {
  run("BEGIN");
  in_transaction_ = true;
  try {
    body();
    run("COMMIT");
    in_transaction_ = false;
  } catch (...) {
    in_transaction_ = false;
    if (conn_ && !exec_ok(conn_, "ROLLBACK", deadline())) drop_connection();
    throw;
  }
}

void PgStore::migrate() {
  run("SELECT pg_advisory_lock($1)", {std::to_string(kMigrationLock)});
  try {
    run("CREATE TABLE IF NOT EXISTS metachron_schema (version integer NOT NULL)");
    Result v = run("SELECT coalesce(max(version), 0) FROM metachron_schema");
    const int have = static_cast<int>(v.integer(0, 0));
    if (have > kSchemaVersion)
      throw std::runtime_error("job store: the database's schema is version " + std::to_string(have) +
                               ", newer than this daemon knows (" + std::to_string(kSchemaVersion) +
                               "): upgrade the daemon");
    for (int next = have + 1; next <= kSchemaVersion; ++next) {
      in_transaction([&] {
        bool timed_out = false;  // several statements, no parameters: the simple protocol
        PGresult* r = exec_until(conn_, kMigrations[next - 1], {}, {}, {}, [this] { return deadline(); }, &timed_out);
        const bool ok = r && PQresultStatus(r) == PGRES_COMMAND_OK;
        const std::string why = timed_out ? "no answer within the deadline" : one_line(r ? PQresultErrorMessage(r) : PQerrorMessage(conn_));
        PQclear(r);
        if (!ok) throw std::runtime_error("job store: migration to schema " + std::to_string(next) + ": " + why);
        run("INSERT INTO metachron_schema (version) VALUES ($1)", {std::to_string(next)});
      });
    }
  } catch (...) {
    if (conn_ && !exec_ok(conn_, "SELECT pg_advisory_unlock_all()", deadline())) drop_connection();
    throw;
  }
  run("SELECT pg_advisory_unlock($1)", {std::to_string(kMigrationLock)});
}

int PgStore::schema_version() const {
  auto lock = acquire();
  return static_cast<int>(run("SELECT coalesce(max(version), 0) FROM metachron_schema").integer(0, 0));
}

void PgStore::insert_row(const std::string& id, const v1::Job& job, const std::string& spec) const {
  // $2 is NULL when the client gave no request id (text parameters: NULL is a null pointer).
  const std::string sql = job.request_id().empty()
                              ? "INSERT INTO jobs (id, request_id, state, spec, job) VALUES ($1, NULL, $2, $3, $4)"
                              : "INSERT INTO jobs (id, state, spec, job, request_id) VALUES ($1, $2, $3, $4, $5)";
  std::vector<std::string> params = {id, std::to_string(job.state()), spec, job_row(job)};
  if (!job.request_id().empty()) params.push_back(job.request_id());
  run(sql.c_str(), params, 0b1100);
}

bool PgStore::insert(const std::string& id, const v1::Job& job, const std::string& spec) {
  auto lock = acquire();
  try {
    insert_row(id, job, spec);
    return true;
  } catch (const UniqueViolation&) {
    return false;  // the id or the request id is taken
  }
}

PgStore::Admission PgStore::insert_queued(const std::string& id, const v1::Job& job, const std::string& spec,
                                          std::int64_t max_queued, std::int64_t& queued) {
  auto lock = acquire();
  Admission out = Admission::kInserted;
  try {
    in_transaction([&] {
      run("SELECT pg_advisory_xact_lock($1)", {std::to_string(kQueueLock)});
      queued = run("SELECT count(*) FROM jobs WHERE state = $1", {std::to_string(v1::QUEUED)}).integer(0, 0);
      if (queued >= max_queued) {
        out = Admission::kQueueFull;
        return;
      }
      insert_row(id, job, spec);
    });
  } catch (const UniqueViolation&) {
    return Admission::kTaken;  // the id or the request id is taken (the transaction rolled back)
  }
  return out;
}

void PgStore::update(const std::string& id, const v1::Job& job) {
  auto lock = acquire();
  run("UPDATE jobs SET state = $2, job = $3 WHERE id = $1", {id, std::to_string(job.state()), job_row(job)}, 0b100);
}

std::optional<v1::Job> PgStore::get(const std::string& id) const {
  auto lock = acquire();
  Result r = run("SELECT job FROM jobs WHERE id = $1", {id});
  if (r.rows() == 0) return std::nullopt;
  return parse_job(r.bytes(0, 0));
}

std::optional<std::string> PgStore::spec(const std::string& id) const {
  auto lock = acquire();
  Result r = run("SELECT spec FROM jobs WHERE id = $1", {id});
  if (r.rows() == 0) return std::nullopt;
  return r.bytes(0, 0);
}

std::optional<std::string> PgStore::find_request(const std::string& request_id) const {
  auto lock = acquire();
  Result r = run("SELECT id FROM jobs WHERE request_id = $1", {request_id});
  if (r.rows() == 0) return std::nullopt;
  return r.text(0, 0);
}

std::vector<std::pair<std::int64_t, v1::Job>> PgStore::list(const std::vector<int>& states, std::int64_t before,
                                                            int limit) const {
  const std::string in = int_array(states);
  auto lock = acquire();
  Result r = run(
      "SELECT seq, job FROM jobs WHERE ($1::bigint = 0 OR seq < $1::bigint) AND (cardinality($2::int[]) = 0 OR state = ANY($2::int[])) "
      "ORDER BY seq DESC LIMIT $3",
      {std::to_string(before), in, std::to_string(std::max(0, limit))});
  std::vector<std::pair<std::int64_t, v1::Job>> out;
  for (int i = 0; i < r.rows(); ++i) out.emplace_back(r.integer(i, 0), parse_job(r.bytes(i, 1)));
  return out;
}

std::vector<std::string> PgStore::all_ids() const {
  auto lock = acquire();
  Result r = run("SELECT id FROM jobs ORDER BY seq");
  std::vector<std::string> out;
  for (int i = 0; i < r.rows(); ++i) out.push_back(r.text(i, 0));
  return out;
}

void PgStore::remove(const std::string& id) {
  auto lock = acquire();
  run("DELETE FROM jobs WHERE id = $1", {id});  // its frames go with it (ON DELETE CASCADE)
}

std::optional<Claim> PgStore::claim(const std::string& owner, std::chrono::milliseconds lease) {
  auto lock = acquire();
  // SKIP LOCKED: a row another daemon is claiming right now is passed over, not waited for.
  // NO KEY UPDATE, the lock the UPDATE itself takes: it does not conflict with the key-share lock
  // that a frames transaction's foreign key holds on the row, so a daemon stalled inside one
  // never hides its job from a takeover.
  Result r = run(
      "UPDATE jobs SET owner = $1, claim_no = claim_no + 1, lease_until = now() + $2::double precision * interval '1 millisecond' "
      "WHERE seq = (SELECT seq FROM jobs WHERE state IN ($3, $4) AND (lease_until IS NULL OR lease_until < now()) "
      "             ORDER BY seq LIMIT 1 FOR NO KEY UPDATE SKIP LOCKED) "
      "RETURNING id, claim_no, job",
      {owner, std::to_string(lease.count()), std::to_string(v1::QUEUED), std::to_string(v1::RUNNING)});
  if (r.rows() == 0) return std::nullopt;
  return Claim{r.text(0, 0), owner, r.integer(0, 1), parse_job(r.bytes(0, 2))};
}

void PgStore::renew(const Claim& claim, std::chrono::milliseconds lease) {
  auto lock = acquire();
  Result r = run(
      "UPDATE jobs SET lease_until = now() + $3::double precision * interval '1 millisecond' "
      "WHERE id = $1 AND claim_no = $2 AND owner IS NOT NULL",
      {claim.job_id, std::to_string(claim.number), std::to_string(lease.count())});
  if (r.affected() != 1) throw LostClaim("job " + claim.job_id + ": claim " + std::to_string(claim.number) + " of " +
                                         claim.owner + " was taken over");
}

void PgStore::update_claimed(const Claim& claim, const v1::Job& job) {
  auto lock = acquire();
  // A job that leaves RUNNING (ended, or interrupted back to QUEUED) is released at once.
  const char* sql = job.state() == v1::RUNNING
                        ? "UPDATE jobs SET state = $3, job = $4 WHERE id = $1 AND claim_no = $2 AND owner IS NOT NULL"
                        : "UPDATE jobs SET state = $3, job = $4, owner = NULL, lease_until = NULL "
                          "WHERE id = $1 AND claim_no = $2 AND owner IS NOT NULL";
  Result r = run(sql, {claim.job_id, std::to_string(claim.number), std::to_string(job.state()), job_row(job)}, 0b1000);
  if (r.affected() != 1) throw LostClaim("job " + claim.job_id + ": claim " + std::to_string(claim.number) + " of " +
                                         claim.owner + " was taken over");
  // Streams on other daemons wake for the end as they do for frames.
  if (job.state() != v1::RUNNING) run("SELECT pg_notify('metachron_frames', $1)", {claim.job_id});
}

bool PgStore::cancel_queued(const std::string& id, const v1::Job& cancelled) {
  auto lock = acquire();
  Result r = run("UPDATE jobs SET state = $2, job = $3 WHERE id = $1 AND state = $4 AND owner IS NULL",
                 {id, std::to_string(cancelled.state()), job_row(cancelled), std::to_string(v1::QUEUED)}, 0b100);
  if (r.affected() != 1) return false;
  run("SELECT pg_notify('metachron_frames', $1)", {id});
  return true;
}

std::int64_t PgStore::count(const std::vector<int>& states) const {
  const std::string in = int_array(states);
  auto lock = acquire();
  return run("SELECT count(*) FROM jobs WHERE state = ANY($1::int[])", {in}).integer(0, 0);
}

void PgStore::save_checkpoint(const Claim& claim, const std::string& record) {
  auto lock = acquire();
  // Fenced like the frames: the claim's row must still be this daemon's.
  Result r = run(
      "INSERT INTO checkpoints (job_id, record) SELECT id, $3 FROM jobs WHERE id = $1 AND claim_no = $2 AND owner IS NOT NULL "
      "ON CONFLICT (job_id) DO UPDATE SET record = excluded.record",
      {claim.job_id, std::to_string(claim.number), record}, 0b100);
  if (r.affected() != 1) throw LostClaim("job " + claim.job_id + ": a checkpoint of a claim that was taken over");
}

std::optional<std::string> PgStore::checkpoint(const std::string& id) const {
  auto lock = acquire();
  Result r = run("SELECT record FROM checkpoints WHERE job_id = $1", {id});
  if (r.rows() == 0) return std::nullopt;
  return r.bytes(0, 0);
}

void PgStore::drop_checkpoint(const std::string& id) {
  auto lock = acquire();
  run("DELETE FROM checkpoints WHERE job_id = $1", {id});
}

std::string PgStore::owner(const std::string& id) const {
  auto lock = acquire();
  Result r = run("SELECT coalesce(owner, '') FROM jobs WHERE id = $1", {id});
  return r.rows() ? r.text(0, 0) : std::string();
}

bool PgStore::request_cancel(const std::string& id) {
  auto lock = acquire();
  return run("UPDATE jobs SET cancel_requested = true WHERE id = $1", {id}).affected() == 1;
}

bool PgStore::cancel_requested(const std::string& id) const {
  auto lock = acquire();
  Result r = run("SELECT cancel_requested FROM jobs WHERE id = $1", {id});
  return r.rows() && r.text(0, 0) == "t";
}

void PgStore::append_frames(const Claim& claim, std::int64_t first, const std::vector<std::string>& records) {
  if (records.empty()) return;
  auto lock = acquire();
  in_transaction([&] {
    // Fenced in every statement (the claim's number must still be the job's), without locking
    // the job's row: a takeover, a cancel or a progress write never waits behind this
    // transaction. A takeover committed meanwhile makes the next insert find no row: LostClaim,
    // and the batch rolls back whole.
    const std::string number = std::to_string(claim.number);
    for (std::size_t k = 0; k < records.size(); ++k) {
      if (k == 1 && stall_in_frames_transaction_.count() > 0) std::this_thread::sleep_for(stall_in_frames_transaction_);
      const std::string idx = std::to_string(first + static_cast<std::int64_t>(k));
      const std::string crc = std::to_string(wire::crc32c(records[k].data(), records[k].size()));
      Result ins = run("INSERT INTO frames (job_id, idx, record, crc) SELECT id, $2, $3, $4 FROM jobs "
                       "WHERE id = $1 AND claim_no = $5 AND owner IS NOT NULL ON CONFLICT DO NOTHING",
                       {claim.job_id, idx, records[k], crc, number}, 0b100);
      if (ins.affected() == 1) continue;
      if (run("SELECT 1 FROM jobs WHERE id = $1 AND claim_no = $2 AND owner IS NOT NULL", {claim.job_id, number})
              .rows() != 1)
        throw LostClaim("job " + claim.job_id + ": frames of a claim that was taken over");
      // Stored already (a rerun after a takeover): it must be the same frame, bit for bit.
      Result old = run("SELECT record FROM frames WHERE job_id = $1 AND idx = $2", {claim.job_id, idx});
      if (old.rows() != 1 || old.bytes(0, 0) != records[k])
        throw std::runtime_error("job store: job " + claim.job_id + " frame " + idx +
                                 " differs from the one already stored (the rerun is not reproducible)");
    }
    run("SELECT pg_notify('metachron_frames', $1)", {claim.job_id});  // delivered at COMMIT
  });
}

std::vector<std::string> PgStore::frames(const std::string& id, std::int64_t first, int limit) const {
  auto lock = acquire();
  // Contiguous from `first`: a gap (impossible under the claim's fencing) ends the answer.
  Result r = run("SELECT idx, record, crc FROM frames WHERE job_id = $1 AND idx >= $2 ORDER BY idx LIMIT $3",
                 {id, std::to_string(first), std::to_string(std::max(0, limit))});
  std::vector<std::string> out;
  for (int i = 0; i < r.rows() && r.integer(i, 0) == first + i; ++i) {
    std::string record = r.bytes(i, 1);
    if (!r.null(i, 2)) {
      const std::int64_t stored = r.integer(i, 2), actual = wire::crc32c(record.data(), record.size());
      if (stored != actual && !out.empty()) break;  // the good ones first; the next call throws
      if (stored != actual)
        throw FrameDamaged(first + i, "its bytes do not match their checksum (CRC-32C " + std::to_string(actual) +
                                          ", stored " + std::to_string(stored) + ")");
    }
    out.push_back(std::move(record));
  }
  return out;
}

std::optional<std::string> PgStore::setting(const std::string& key) const {
  auto lock = acquire();
  Result r = run("SELECT value FROM pool_settings WHERE key = $1", {key});
  if (!r.rows()) return std::nullopt;
  return r.text(0, 0);
}

bool PgStore::insert_setting(const std::string& key, const std::string& value) {
  auto lock = acquire();
  return run("INSERT INTO pool_settings (key, value) VALUES ($1, $2) ON CONFLICT DO NOTHING", {key, value})
             .affected() == 1;
}

void PgStore::put_setting(const std::string& key, const std::string& value) {
  auto lock = acquire();
  run("INSERT INTO pool_settings (key, value) VALUES ($1, $2) ON CONFLICT (key) DO UPDATE SET value = $2",
      {key, value});
}

std::int64_t PgStore::frame_count(const std::string& id) const {
  auto lock = acquire();
  return run("SELECT count(*) FROM frames WHERE job_id = $1", {id}).integer(0, 0);
}

PgStore::FrameListener::FrameListener(const std::string& conninfo)
    : conn_(open_connection(conninfo, kListenerPatienceS)) {
  const auto deadline = Clock::now() + std::chrono::seconds(kListenerPatienceS);
  if (!exec_ok(conn_, "LISTEN metachron_frames", deadline)) {
    const std::string why = one_line(PQerrorMessage(conn_));
    PQfinish(conn_);
    throw std::runtime_error("job store: LISTEN: " + (why.empty() ? std::string("no answer in time") : why));
  }
}

PgStore::FrameListener::~FrameListener() { PQfinish(conn_); }

bool PgStore::FrameListener::ping() {
  if (!conn_) return false;
  const auto deadline = Clock::now() + std::chrono::seconds(kListenerPatienceS);
  if (exec_ok(conn_, "SELECT 1", deadline)) return true;
  PQfinish(conn_);
  conn_ = nullptr;
  return false;
}

bool PgStore::FrameListener::healthy() const { return conn_ && PQstatus(conn_) == CONNECTION_OK; }

std::vector<std::string> PgStore::FrameListener::wait(std::chrono::milliseconds timeout) {
  std::vector<std::string> ids;
  if (!conn_) return ids;
  auto drain = [&] {
    PQconsumeInput(conn_);
    while (PGnotify* n = PQnotifies(conn_)) {
      ids.emplace_back(n->extra);
      PQfreemem(n);
    }
  };
  drain();
  if (!ids.empty()) return ids;
  pollfd fd{PQsocket(conn_), POLLIN, 0};
  if (fd.fd >= 0 && poll(&fd, 1, static_cast<int>(timeout.count())) > 0) {
    // A readable socket with nothing to consume is a closed connection (a server restart):
    // healthy() turns false and the caller opens a new listener.
    if (!PQconsumeInput(conn_)) {
      PQfinish(conn_);
      conn_ = nullptr;
      return ids;
    }
    drain();
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

}  // namespace metachron::server

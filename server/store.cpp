#include "server/store.h"

#include <sqlite3.h>

#include <filesystem>
#include <stdexcept>

#include "server/job_row.h"

namespace metachron::server {

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  seq        INTEGER PRIMARY KEY AUTOINCREMENT,  -- creation order, for paging
  id         TEXT NOT NULL UNIQUE,
  request_id TEXT UNIQUE,                        -- NULL when the client gave none
  state      INTEGER NOT NULL,                   -- metachron.v1.JobState
  spec       BLOB NOT NULL,                      -- serialized metachron.v1.JobSpec
  job        BLOB NOT NULL                       -- serialized metachron.v1.Job, BASIC view
);
CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs(state, seq);
)sql";

// A prepared statement, finalized on scope exit.
class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw IndexError(std::string("index database: ") + sqlite3_errmsg(db), sqlite3_errcode(db));
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  void text(int i, const std::string& v) { check(sqlite3_bind_text(s_, i, v.data(), int(v.size()), SQLITE_TRANSIENT)); }
  void blob(int i, const std::string& v) { check(sqlite3_bind_blob(s_, i, v.data(), int(v.size()), SQLITE_TRANSIENT)); }
  void integer(int i, std::int64_t v) { check(sqlite3_bind_int64(s_, i, v)); }
  void null(int i) { check(sqlite3_bind_null(s_, i)); }
  // true while there is a row; throws on errors (SQLITE_CONSTRAINT included: callers check).
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    if (rc == SQLITE_CONSTRAINT) throw ConstraintError();
    throw IndexError(std::string("index database: ") + sqlite3_errmsg(db_), rc);
  }
  std::string column_blob(int i) const {
    const void* p = sqlite3_column_blob(s_, i);
    return p ? std::string(static_cast<const char*>(p), std::size_t(sqlite3_column_bytes(s_, i))) : std::string();
  }
  std::string column_text(int i) const {
    const unsigned char* p = sqlite3_column_text(s_, i);
    return p ? std::string(reinterpret_cast<const char*>(p)) : std::string();
  }
  std::int64_t column_int(int i) const { return sqlite3_column_int64(s_, i); }
  struct ConstraintError {};

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) throw IndexError(std::string("index database: ") + sqlite3_errmsg(db_), rc);
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

v1::Job parse_job(const std::string& bytes) { return parse_job_row(bytes, "index database"); }

}  // namespace

Store::Store(const std::string& data_dir) {
  namespace fs = std::filesystem;
  frames_dir_ = (fs::path(data_dir) / "frames").string();
  std::error_code ec;
  fs::create_directories(frames_dir_, ec);
  if (ec) throw std::runtime_error(frames_dir_ + ": cannot create: " + ec.message());
  const std::string db_path = (fs::path(data_dir) / "index.sqlite").string();
  if (sqlite3_open_v2(db_path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw std::runtime_error(db_path + ": cannot open: " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  // WAL: readers never block the writer; FULL: a committed state change survives power loss
  // (NORMAL would already survive kill -9).
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=FULL");
  exec(kSchema);
}

Store::~Store() { sqlite3_close(db_); }

void Store::exec(const char* sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw IndexError("index database: " + msg, sqlite3_errcode(db_));
  }
}

bool Store::insert(const std::string& id, const v1::Job& job, const std::string& spec) {
  std::lock_guard lock(mu_);
  Stmt s(db_, "INSERT INTO jobs (id, request_id, state, spec, job) VALUES (?, ?, ?, ?, ?)");
  s.text(1, id);
  if (job.request_id().empty())
    s.null(2);
  else
    s.text(2, job.request_id());
  s.integer(3, job.state());
  s.blob(4, spec);
  s.blob(5, job_row(job));
  try {
    s.step();
  } catch (const Stmt::ConstraintError&) {
    return false;
  }
  return true;
}

void Store::update(const std::string& id, const v1::Job& job) {
  std::lock_guard lock(mu_);
  Stmt s(db_, "UPDATE jobs SET state = ?, job = ? WHERE id = ?");
  s.integer(1, job.state());
  s.blob(2, job_row(job));
  s.text(3, id);
  s.step();
}

std::optional<v1::Job> Store::get(const std::string& id) const {
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT job FROM jobs WHERE id = ?");
  s.text(1, id);
  if (!s.step()) return std::nullopt;
  return parse_job(s.column_blob(0));
}

std::optional<std::string> Store::spec(const std::string& id) const {
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT spec FROM jobs WHERE id = ?");
  s.text(1, id);
  if (!s.step()) return std::nullopt;
  return s.column_blob(0);
}

std::optional<std::string> Store::find_request(const std::string& request_id) const {
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT id FROM jobs WHERE request_id = ?");
  s.text(1, request_id);
  if (!s.step()) return std::nullopt;
  return s.column_text(0);
}

std::vector<std::pair<std::int64_t, v1::Job>> Store::list(const std::vector<int>& states, std::int64_t before,
                                                          int limit) const {
  std::string sql = "SELECT seq, job FROM jobs WHERE seq < ?";
  if (!states.empty()) {
    sql += " AND state IN (";
    for (std::size_t i = 0; i < states.size(); ++i) sql += i ? ", ?" : "?";
    sql += ")";
  }
  sql += " ORDER BY seq DESC LIMIT ?";
  std::lock_guard lock(mu_);
  Stmt s(db_, sql.c_str());
  int k = 1;
  s.integer(k++, before > 0 ? before : INT64_MAX);
  for (int st : states) s.integer(k++, st);
  s.integer(k, limit);
  std::vector<std::pair<std::int64_t, v1::Job>> out;
  while (s.step()) out.emplace_back(s.column_int(0), parse_job(s.column_blob(1)));
  return out;
}

std::vector<std::pair<std::string, v1::Job>> Store::in_states(const std::vector<int>& states) const {
  std::vector<std::pair<std::string, v1::Job>> out;
  if (states.empty()) return out;
  std::string sql = "SELECT id, job FROM jobs WHERE state IN (";
  for (std::size_t i = 0; i < states.size(); ++i) sql += i ? ", ?" : "?";
  sql += ") ORDER BY seq";
  std::lock_guard lock(mu_);
  Stmt s(db_, sql.c_str());
  for (std::size_t i = 0; i < states.size(); ++i) s.integer(int(i) + 1, states[i]);
  while (s.step()) out.emplace_back(s.column_text(0), parse_job(s.column_blob(1)));
  return out;
}

std::vector<std::string> Store::all_ids() const {
  std::lock_guard lock(mu_);
  Stmt s(db_, "SELECT id FROM jobs");
  std::vector<std::string> out;
  while (s.step()) out.push_back(s.column_text(0));
  return out;
}

void Store::remove(const std::string& id) {
  std::lock_guard lock(mu_);
  Stmt s(db_, "DELETE FROM jobs WHERE id = ?");
  s.text(1, id);
  s.step();
}

std::string Store::frames_path(const std::string& id) const { return frames_dir_ + "/" + id + ".frames"; }
std::string Store::checkpoint_path(const std::string& id) const { return frames_dir_ + "/" + id + ".checkpoint"; }

}  // namespace metachron::server

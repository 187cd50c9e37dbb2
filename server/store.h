#pragma once
// The durable job index: one SQLite database (C API, WAL journal, synchronous=FULL) in the data
// directory, plus one append-only frame file per job (frame_log.h) under frames/.
//
// A row holds the job's id, its state and request id (indexed), the spec as submitted
// (serialized JobSpec) and the rest of the Job message (serialized, BASIC view). Every state
// change is one committed transaction, and the frames are fdatasync'ed before a job is marked
// ended, so after a crash the index never claims frames the file does not have.
// Thread-safe (one connection behind a mutex: the writes are few and small).
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "metachron/v1/simulator.pb.h"

struct sqlite3;

namespace metachron::server {

// An error of the index database; `code` is SQLite's (SQLITE_FULL for a full disk).
class IndexError : public std::runtime_error {
 public:
  IndexError(const std::string& why, int sqlite_code) : std::runtime_error(why), code(sqlite_code) {}
  int code;
};

class Store {
 public:
  // Opens (creating if needed) DIR/index.sqlite and DIR/frames/; throws std::runtime_error.
  explicit Store(const std::string& data_dir);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  // Inserts a new job (spec = serialized JobSpec). false if the id is taken.
  bool insert(const std::string& id, const v1::Job& job, const std::string& spec);
  // Rewrites the job's row (state and message); no-op for a deleted job.
  void update(const std::string& id, const v1::Job& job);
  std::optional<v1::Job> get(const std::string& id) const;
  std::optional<std::string> spec(const std::string& id) const;
  // The id of the job submitted with this request id, if any.
  std::optional<std::string> find_request(const std::string& request_id) const;
  // (seq, job), newest first, seq < before (0 = from the newest), in `states` (empty = all),
  // at most limit.
  std::vector<std::pair<std::int64_t, v1::Job>> list(const std::vector<int>& states, std::int64_t before,
                                                     int limit) const;
  // Jobs in one of these states, oldest first (recovery after a restart).
  std::vector<std::pair<std::string, v1::Job>> in_states(const std::vector<int>& states) const;
  std::vector<std::string> all_ids() const;
  void remove(const std::string& id);

  std::string frames_path(const std::string& id) const;
  // The job's latest checkpoint (core/checkpoint.h), beside its frames while it is unfinished.
  std::string checkpoint_path(const std::string& id) const;
  const std::string& frames_dir() const { return frames_dir_; }

 private:
  void exec(const char* sql) const;
  sqlite3* db_ = nullptr;
  std::string frames_dir_;
  mutable std::mutex mu_;
};

}  // namespace metachron::server

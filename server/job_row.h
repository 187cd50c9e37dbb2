#pragma once
// A job's row in either store (store.h's SQLite index, pg_store.h's shared PostgreSQL store):
// the Job message serialized without its spec, which has a column of its own.
#include <stdexcept>
#include <string>

#include "metachron/v1/simulator.pb.h"

namespace metachron::server {

inline std::string job_row(const v1::Job& job) {
  v1::Job copy = job;
  copy.clear_spec();
  std::string out;
  copy.SerializeToString(&out);
  return out;
}

// `store` names the store in the error ("index database", "job store").
inline v1::Job parse_job_row(const std::string& bytes, const char* store) {
  v1::Job j;
  if (!j.ParseFromString(bytes)) throw std::runtime_error(std::string(store) + ": a job row is damaged");
  return j;
}

}  // namespace metachron::server

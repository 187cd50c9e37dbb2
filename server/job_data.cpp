// A single daemon's JobData: the job's frame file and its checkpoint file (job_live.h).
#include <filesystem>

#include "wire/frame_log.h"
#include "server/job_live.h"

namespace metachron::server {

std::int64_t LocalJobData::count() const { return log_->count(); }
std::string LocalJobData::read(std::int64_t i) const { return log_->read(i); }
void LocalJobData::append(const std::string& record) { log_->append(record); }
void LocalJobData::sync() { log_->sync(); }

std::optional<Checkpoint> LocalJobData::checkpoint() const {
  std::error_code ec;
  if (!std::filesystem::exists(checkpoint_path_, ec)) return std::nullopt;
  return read_checkpoint(checkpoint_path_);
}

void LocalJobData::save_checkpoint(const Checkpoint& c) { write_checkpoint(checkpoint_path_, c); }

void LocalJobData::drop_checkpoint() {
  std::error_code ec;
  std::filesystem::remove(checkpoint_path_, ec);
}

}  // namespace metachron::server

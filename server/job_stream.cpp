// Job manager: frame streams. Stored frames are read back from the job's frame file (any
// index, in order); a live job is then followed on its condition variable until it ends.
#include <chrono>

#include "server/errors.h"
#include "server/job_live.h"
#include "server/wire.h"

namespace metachron::server {

void JobManager::stream(const std::string& name, std::int64_t from_frame, bool omit_positions,
                        const std::function<bool(const v1::Frame&)>& write, const std::function<bool()>& gone) const {
  const std::string id = checked_id(name);
  if (from_frame < 0)
    throw ApiError(ErrorCode::kInvalidArgument, "from_frame: must be >= 0, got " + std::to_string(from_frame));
  std::shared_ptr<Live> live = find_live(id);
  std::shared_ptr<FrameLog> log;
  if (live) {
    log = live->log;
  } else {
    (void)get(id, false);  // NOT_FOUND when there is none
    try {
      log = std::make_shared<FrameLog>(store_.frames_path(id), FrameLog::Mode::kRead);
    } catch (const std::exception& e) {
      throw ApiError(ErrorCode::kDataLoss, std::string("the job's frames cannot be read: ") + e.what());
    }
  }
  // Whether the job has ended, read *before* counting the frames: a job marks itself ended
  // only after its last frame is in the file, so "ended, then n frames" means all n.
  auto ended = [&] {
    if (!live) return true;
    std::lock_guard lock(live->mu);
    return is_terminal(live->job.state());
  };
  std::int64_t next = from_frame;
  bool first_pass = true;
  v1::Frame frame;
  for (;;) {
    const bool done = ended();
    const std::int64_t n = log->count();
    if (first_pass && done && next > n)
      throw ApiError(ErrorCode::kOutOfRange, "from_frame: " + std::to_string(next) + " is past the job's end (" +
                                                 std::to_string(n) + " frames, 0.." + std::to_string(n - 1) + ")");
    first_pass = false;
    for (; next < n; ++next) {
      if (stopping_ && !done) break;
      std::string bytes;
      try {
        bytes = log->read(next);
      } catch (const std::exception& e) {
        throw ApiError(ErrorCode::kDataLoss, e.what());
      }
      if (!frame.ParseFromString(bytes))
        throw ApiError(ErrorCode::kDataLoss, "stored frame " + std::to_string(next) + " cannot be parsed");
      if (omit_positions) frame.clear_positions_m();
      if (gone() || !write(frame)) return;
    }
    if (done && next >= n) return;
    if (stopping_)
      throw ApiError(ErrorCode::kUnavailable, "the daemon is shutting down; reconnect with from_frame " +
                                                  std::to_string(next) + " when it is back");
    std::unique_lock lock(live->mu);
    live->cv.wait_for(lock, std::chrono::milliseconds(250),
                      [&] { return stopping_.load() || is_terminal(live->job.state()) || log->count() > next; });
    lock.unlock();
    if (gone()) return;
  }
}

}  // namespace metachron::server

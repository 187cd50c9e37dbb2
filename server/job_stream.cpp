// Job manager: frame streams. Stored frames are read back from the job's frame file (any
// index, in order); a live job is then followed on its condition variable until it ends.
#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "server/errors.h"
#include "wire/frame_log.h"
#include "server/job_live.h"
#include "server/job_manager.h"
#include "wire/wire.h"

namespace metachron::server {

void JobManager::stream(const std::string& name, std::int64_t from_frame, bool omit_positions,
                        const std::function<bool(const v1::Frame&)>& write, const std::function<bool()>& gone) const {
  const std::string id = requests::job_id(name);
  if (from_frame < 0)
    throw ApiError(ErrorCode::kInvalidArgument, "from_frame: must be >= 0, got " + std::to_string(from_frame));
  std::shared_ptr<Live> live = find_live(id);
  std::shared_ptr<FrameLog> log;
  std::int64_t recorded = -1;  // an ended job's frame count as recorded when it ended
  if (live) {
    log = live->log;
  } else {
    recorded = get(id, false).progress().frames();  // NOT_FOUND when there is none
    try {
      log = std::make_shared<FrameLog>(store_.frames_path(id), FrameLog::Mode::kRead);
    } catch (const std::exception& e) {
      frames_damaged(id, 0, recorded - 1, recorded, std::string("the frame file cannot be read: ") + e.what());
    }
  }
  // Whether the job has ended, read *before* counting the frames: a job marks itself ended
  // only after its last frame is in the file, so "ended, then n frames" means all n.
  auto ended = [&] {
    if (!live) return true;
    std::lock_guard lock(live->mu);
    return is_terminal(live->job.state());
  };
  // A stored frame that cannot be read: an ended job's is recorded as lost (frames_damaged).
  auto lost = [&](std::int64_t frame_index, const std::string& why) {
    if (!live) frames_damaged(id, frame_index, frame_index, recorded, why);
    throw ApiError(ErrorCode::kDataLoss, why);
  };
  std::int64_t next = from_frame;
  bool first_pass = true;
  v1::Frame frame;
  for (;;) {
    const bool done = ended();
    const std::int64_t n = log->count();
    const std::int64_t total = std::max(n, recorded);
    if (first_pass && done && next > total)
      throw ApiError(ErrorCode::kOutOfRange, "from_frame: " + std::to_string(next) + " is past the job's end (" +
                                                 std::to_string(total) + " frames, 0.." + std::to_string(total - 1) +
                                                 ")");
    first_pass = false;
    for (; next < n; ++next) {
      if (stopping_ && !done) break;
      std::string bytes;
      try {
        bytes = log->read(next);
      } catch (const std::exception& e) {
        lost(next, e.what());
      }
      if (!frame.ParseFromString(bytes)) lost(next, "stored frame " + std::to_string(next) + " cannot be parsed");
      if (omit_positions) frame.clear_positions_m();
      if (gone() || !write(frame)) return;
    }
    if (done && next >= n) {
      // Fewer whole records than the job recorded: a length field or the file's tail is
      // damaged, and every frame from the first unreadable record on is lost.
      if (recorded > n)
        frames_damaged(id, n, recorded - 1, recorded, "the frame file ends or breaks at record " + std::to_string(n));
      return;
    }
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

void JobManager::frames_damaged(const std::string& id, std::int64_t first, std::int64_t last, std::int64_t recorded,
                                const std::string& why) const {
  const std::string what = requests::frames_lost(first, last, recorded, why);
  try {
    v1::Job job = get(id, false);
    if (requests::add_data_loss(job, what)) store_.update(id, job);
  } catch (const std::exception& e) {  // the index itself is unwritable: the stream still says so
    spdlog::error("jobs/{}: stored frames damaged ({}); not recorded: {}", id, what, e.what());
  }
  throw ApiError(ErrorCode::kDataLoss, "the job's stored " + what);
}

}  // namespace metachron::server

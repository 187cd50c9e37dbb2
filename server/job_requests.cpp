// The request checks the single daemon and the pool share (jobs.h, namespace requests).
#include <google/protobuf/util/message_differencer.h>
#include <spdlog/spdlog.h>

#include <cstring>
#include <mutex>
#include <random>

#include "server/admission.h"
#include "server/errors.h"
#include "server/job_live.h"
#include "server/jobs.h"
#include "wire/wire.h"

namespace metachron::server::requests {

namespace {
constexpr const char* kTokenPrefix = "before:";
}

std::string frames_lost(std::int64_t first, std::int64_t last, std::int64_t recorded, const std::string& why) {
  const std::string which = first == last ? "frame " + std::to_string(first) + " of " + std::to_string(recorded) + " is"
                                          : "frames " + std::to_string(first) + ".." + std::to_string(last) + " of " +
                                                std::to_string(recorded) + " are";
  return which + " lost: " + why;
}

bool add_data_loss(v1::Job& job, const std::string& what) {
  if (job.data_loss().find(what) != std::string::npos) return false;  // each finding once
  spdlog::error("{}: stored frames damaged: {}", job.name(), what);
  job.set_data_loss(job.data_loss().empty() ? what : job.data_loss() + "; " + what);
  return true;
}

std::string job_id(const std::string& name) {
  const std::string id = wire::parse_job_name(name);
  if (id.empty())
    throw ApiError(ErrorCode::kInvalidArgument,
                   "name: '" + name.substr(0, 80) + "' is not a job name (jobs/ID, ID of a-z, 0-9, -)");
  return id;
}

void check_submission(bool stopping, const std::string& request_id) {
  if (stopping)
    throw ApiError(ErrorCode::kUnavailable, "the daemon is shutting down; submit to another one or retry later");
  if (const std::string why = check_request_id(request_id); !why.empty())
    throw ApiError(ErrorCode::kInvalidArgument, "request_id: " + why);
}

std::optional<v1::Job> replay(const Jobs& jobs, const std::optional<std::string>& existing, const v1::JobSpec& spec,
                              const std::string& request_id) {
  if (!existing) return std::nullopt;
  v1::Job job = jobs.get(*existing, true);
  if (!google::protobuf::util::MessageDifferencer::Equals(job.spec(), spec))
    throw ApiError(ErrorCode::kAlreadyExists,
                   "request_id: '" + request_id + "' was already used for " + job.name() + " with a different spec");
  job.clear_spec();
  return job;
}

int page_limit(int page_size) {
  if (page_size < 0)
    throw ApiError(ErrorCode::kInvalidArgument, "page_size: must be >= 0, got " + std::to_string(page_size));
  return page_size == 0 ? 50 : std::min(page_size, 1000);
}

std::int64_t page_before(const std::string& token) {
  if (token.empty()) return 0;
  if (token.size() > kMaxPageTokenChars)
    throw ApiError(ErrorCode::kInvalidArgument, "page_token: " + std::to_string(token.size()) +
                                                    " characters, at most " + std::to_string(kMaxPageTokenChars) +
                                                    " (a next_page_token of ListJobs)");
  try {
    if (!token.starts_with(kTokenPrefix)) throw std::invalid_argument("prefix");
    std::size_t used = 0;
    const std::int64_t before = std::stoll(token.substr(std::strlen(kTokenPrefix)), &used);
    if (used + std::strlen(kTokenPrefix) != token.size() || before <= 0) throw std::invalid_argument("rest");
    return before;
  } catch (const std::exception&) {
    throw ApiError(ErrorCode::kInvalidArgument, "page_token: not a next_page_token of ListJobs");
  }
}

std::string page_token(std::int64_t seq) { return kTokenPrefix + std::to_string(seq); }

JobPage fill_page(std::vector<std::pair<std::int64_t, v1::Job>> rows, int limit,
                  const std::function<std::optional<v1::Job>(const std::string& id)>& live_view) {
  JobPage page;
  std::size_t bytes = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (static_cast<int>(k) == limit) {  // the row past the page: there is a next one
      page.next_page_token = page_token(rows[k - 1].first);
      break;
    }
    v1::Job job = std::move(rows[k].second);
    if (auto live = live_view(wire::parse_job_name(job.name()))) job = std::move(*live);
    bytes += job.ByteSizeLong();
    if (!page.jobs.empty() && bytes > kMaxPageBytes) {  // full by size: this job opens the next page
      page.next_page_token = page_token(rows[k - 1].first);
      break;
    }
    page.jobs.push_back(std::move(job));
  }
  return page;
}

void check_states(const std::vector<int>& states) {
  if (states.size() > kMaxStates)
    throw ApiError(ErrorCode::kInvalidArgument, "states: " + std::to_string(states.size()) + " entries, at most " +
                                                    std::to_string(kMaxStates));
  for (int s : states)
    if (!v1::JobState_IsValid(s) || s == v1::JOB_STATE_UNSPECIFIED)
      throw ApiError(ErrorCode::kInvalidArgument, "states: " + std::to_string(s) + " is not a job state");
}

std::string new_id() {
  // Unguessable enough for a name, short enough to type.
  static std::mutex mu;
  static std::mt19937_64 rng{std::random_device{}()};
  std::lock_guard lock(mu);
  char b[16];
  std::snprintf(b, sizeof b, "%012llx", static_cast<unsigned long long>(rng() & 0xFFFFFFFFFFFFull));
  return b;
}

v1::Job queued_job(const v1::JobSpec& spec, int threads, std::int64_t frames_estimate, const std::string& request_id) {
  v1::Job job;
  job.set_display_name(spec.name());
  job.set_preset(spec.preset());
  job.set_state(v1::QUEUED);
  *job.mutable_create_time() = now_timestamp();
  job.set_request_id(request_id);
  job.set_threads(static_cast<std::uint32_t>(threads));
  job.mutable_progress()->set_duration_s(spec.solver().duration_s());
  job.mutable_progress()->set_total_frames(frames_estimate);
  return job;
}

void close_attempt(v1::Job& job, v1::JobState state, const v1::JobError* error, std::int64_t frames) {
  job.set_state(state);
  auto* p = job.mutable_progress();
  p->set_frames(frames);
  p->set_eta_s(0);
  p->clear_phase();  // not running any more
  if (state == v1::SUCCEEDED) {
    p->set_fraction(1);
    if (p->total_steps() > 0) p->set_steps(p->total_steps());
    p->set_simulated_time_s(p->duration_s());
  }
  if (error)
    *job.mutable_error() = *error;
  else
    job.clear_error();
  if (state == v1::QUEUED)
    job.clear_summary();
  else
    *job.mutable_end_time() = now_timestamp();
}

void log_attempt_end(const v1::Job& done, const char* interrupted) {
  const auto& p = done.progress();
  switch (done.state()) {
    case v1::SUCCEEDED:
      spdlog::info("{}: succeeded, {} frames in {:.3g} s", describe(done), p.frames(), p.wall_time_s());
      break;
    case v1::CANCELLED:
      spdlog::info("{}: cancelled at t = {:.6g} s, {} frames kept", describe(done), p.simulated_time_s(), p.frames());
      break;
    case v1::FAILED:
      spdlog::warn("{}: failed: {}", describe(done), done.error().message());
      break;
    default:
      spdlog::info("{}: {} after {} frames", describe(done), interrupted, p.frames());
  }
}

}  // namespace metachron::server::requests

// The job engine's requests: submit, get, list, cancel, delete, and the frame streams (job_engine.h).
#include "server/job_engine.h"

#include <spdlog/spdlog.h>

#include "server/errors.h"
#include "server/job_live.h"
#include "wire/wire.h"

namespace metachron::server {

namespace {
constexpr auto kShutdownPatience = std::chrono::seconds(5);
}

template <class F>
auto JobEngine::through_store(F&& f) const -> decltype(f()) {
  try {
    return f();
  } catch (const ApiError&) {
    throw;
  } catch (const FrameDamaged&) {  // the store answered: its data is damaged, not unreachable
    throw;
  } catch (const PermanentStoreError& e) {
    throw ApiError(e.sqlstate.rfind("53", 0) == 0 ? ErrorCode::kResourceExhausted : ErrorCode::kInternal,
                   store_.what() + " refused the request: " + e.what());
  } catch (const std::exception& e) {
    // The cause names the database's host and port: the daemon's log has it, the client does not.
    spdlog::warn("{} cannot be reached: {}", store_.what(), e.what());
    throw ApiError(ErrorCode::kUnavailable,
                   store_.what() + " cannot be reached right now; retry (the daemon's log says why)");
  }
}

JobEngine::JobEngine(JobStore& store, ManagerOptions options, PoolOptions pool)
    : store_(store), opt_(std::move(options)), pool_(std::move(pool)) {
  owner_ = pool_.daemon_name + "/" + requests::new_id();
}

JobEngine::~JobEngine() {
  begin_shutdown();
  join();
}

std::shared_ptr<JobEngine::Running> JobEngine::find_running(const std::string& id) const {
  std::lock_guard lock(mu_);
  auto it = running_.find(id);
  return it == running_.end() ? nullptr : it->second;
}

std::optional<v1::Job> JobEngine::overlay(const std::string& id) const {
  auto r = find_running(id);
  if (!r) return std::nullopt;
  std::lock_guard lock(r->live->mu);
  return r->live->job;
}

void JobEngine::wake_streams() const {
  std::lock_guard lock(frames_mu_);
  ++frames_gen_;
  frames_cv_.notify_all();
}

v1::ValidateSpecResponse JobEngine::validate(const v1::JobSpec& spec) const {
  v1::ValidateSpecResponse r;
  try {
    admit(spec, opt_.admission);
    r.set_ok(true);
  } catch (const ApiError& e) {
    r.set_status(e.code() == ErrorCode::kResourceExhausted ? "RESOURCE_EXHAUSTED" : "INVALID_ARGUMENT");
    r.set_message(e.what());
    for (const auto& f : e.fields()) {
      auto* v = r.add_violations();
      v->set_field(f.field);
      v->set_description(f.description);
    }
  }
  return r;
}

v1::Job JobEngine::submit(const v1::JobSpec& spec, const std::string& request_id) {
  requests::check_submission(stopping_, request_id);
  auto replay = [&] {
    return requests::replay(
        *this, request_id.empty() ? std::nullopt : through_store([&] { return store_.find_request(request_id); }),
        spec, request_id);
  };
  if (auto job = replay()) return *job;  // a retry (on this daemon or another): the first answer again

  const Admitted admitted = admit(spec, opt_.admission);  // slow part (mesh), outside the locks
  std::lock_guard submit_lock(submit_mu_);
  v1::Job job = requests::queued_job(spec, admitted.threads, admitted.frames_estimate, request_id);
  // As submitted (a retry compares against it); the thread count it runs with is job.threads.
  const std::string spec_bytes = spec.SerializeAsString();
  for (int attempt = 0;; ++attempt) {
    const std::string id = requests::new_id();
    job.set_name(wire::job_name(id));
    std::int64_t queued = 0;
    // Counted and inserted at once, store-wide: daemons admitting together never pass --max-queued.
    const auto admission = through_store(
        [&] { return store_.insert_queued(id, job, spec_bytes, opt_.admission.limits.max_queued, queued); });
    if (admission == JobStore::Admission::kQueueFull)
      throw ApiError(ErrorCode::kResourceExhausted,
                     std::string(store_.shared() ? "the pool's queue" : "the queue") + " is full (" +
                         std::to_string(queued) + " jobs waiting, --max-queued); retry later" +
                         (store_.shared() ? "" : " or submit to another daemon"));
    if (admission == JobStore::Admission::kInserted) break;
    if (auto again = replay()) return *again;  // the same request id won meanwhile
    if (attempt > 8) throw ApiError(ErrorCode::kInternal, "cannot allocate a job id");
  }
  {
    std::lock_guard lock(mu_);
    ++submitted_;
  }
  wake_.notify_one();
  spdlog::info("{}: submitted{} ({} nodes, {} frames expected, {} thread{})", describe(job),
               store_.shared() ? " to the pool" : "", admitted.nodes, admitted.frames_estimate, admitted.threads,
               admitted.threads == 1 ? "" : "s");
  return job;
}

v1::Job JobEngine::get(const std::string& name, bool with_spec) const {
  const std::string id = requests::job_id(name);
  std::optional<v1::Job> job = overlay(id);
  if (!job) job = through_store([&] { return store_.get(id); });
  if (!job) throw ApiError(ErrorCode::kNotFound, "job " + wire::job_name(id) + " not found");
  if (with_spec) {
    const auto bytes = through_store([&] { return store_.spec(id); });
    if (!bytes || !job->mutable_spec()->ParseFromString(*bytes))
      throw ApiError(ErrorCode::kNotFound, "job " + wire::job_name(id) + " not found");
  }
  return *job;
}

JobPage JobEngine::list(const std::vector<int>& states, int page_size, const std::string& token) const {
  const int limit = requests::page_limit(page_size);
  const std::int64_t before = requests::page_before(token);
  requests::check_states(states);
  return requests::fill_page(through_store([&] { return store_.list(states, before, limit + 1); }), limit,
                             [this](const std::string& id) { return overlay(id); });
}

v1::Job JobEngine::cancel(const std::string& name) {
  const std::string id = requests::job_id(name);
  auto ended_already = [&](const v1::Job& job) {
    return ApiError(ErrorCode::kFailedPrecondition,
                    "job " + job.name() + " has already ended (" + v1::JobState_Name(job.state()) + ")");
  };
  if (auto r = find_running(id)) {
    std::lock_guard lock(r->live->mu);
    if (is_terminal(r->live->job.state())) throw ended_already(r->live->job);
    r->live->cancel = true;  // the run polls it every few hundred steps and at every frame
    spdlog::info("{}: cancel requested", describe(r->live->job));
    return r->live->job;
  }
  v1::Job job = get(id, false);
  if (is_terminal(job.state())) throw ended_already(job);
  if (job.state() == v1::QUEUED) {
    v1::Job cancelled = job;
    v1::JobError error;
    error.set_reason(v1::JobError::CANCELLED_BY_USER);
    error.set_message("cancelled before it started");
    requests::close_attempt(cancelled, v1::CANCELLED, &error, job.progress().frames());
    if (through_store([&] { return store_.cancel_queued(id, cancelled); })) {
      spdlog::info("{}: cancelled while queued", describe(cancelled));
      wake_streams();
      return cancelled;
    }
  }
  // Claimed just now here, or running on another daemon of the pool: its holder reads the
  // request within a keeper tick and stops the run.
  through_store([&] { return store_.request_cancel(id); });
  job = get(id, false);
  if (store_.shared())
    spdlog::info("{}: cancel requested of the daemon running it ({})", describe(job), job.daemon());
  else
    spdlog::info("{}: cancel requested as it starts", describe(job));
  return job;
}

void JobEngine::remove(const std::string& name) {
  const std::string id = requests::job_id(name);
  const v1::Job job = get(id, false);
  if (!is_terminal(job.state()))
    throw ApiError(ErrorCode::kFailedPrecondition,
                   "job " + job.name() + " is " + v1::JobState_Name(job.state()) + "; cancel it first");
  if (find_running(id))  // ended here, but its end is not stored yet
    throw ApiError(ErrorCode::kUnavailable, "job " + job.name() + " has ended but " + store_.what() +
                                                " has not recorded it yet; retry later");
  through_store([&] {
    store_.remove(id);
    return 0;
  });
  spdlog::info("{}: deleted", describe(job));
}

void JobEngine::frames_damaged(const v1::Job& job, std::int64_t first, std::int64_t last, std::int64_t recorded,
                               const std::string& why) const {
  const std::string what = requests::frames_lost(first, last, recorded, why);
  if (is_terminal(job.state())) {  // a running job's row is its holder's to write
    try {
      v1::Job updated = job;
      if (requests::add_data_loss(updated, what)) store_.update(requests::job_id(job.name()), updated);
    } catch (const std::exception& e) {  // the store refuses the write: the stream still says so
      spdlog::error("{}: stored frames damaged ({}); not recorded: {}", job.name(), what, e.what());
    }
  }
  throw ApiError(ErrorCode::kDataLoss, "the job's stored " + what);
}

void JobEngine::stream(const std::string& name, std::int64_t from_frame, bool omit_positions,
                       const std::function<bool(const v1::Frame&)>& write, const std::function<bool()>& gone) const {
  const std::string id = requests::job_id(name);
  if (from_frame < 0)
    throw ApiError(ErrorCode::kInvalidArgument, "from_frame: must be >= 0, got " + std::to_string(from_frame));
  constexpr int kBatch = 64;
  std::unique_ptr<FrameSource> source;
  std::int64_t next = from_frame;
  bool first_pass = true;
  v1::Frame frame;
  for (;;) {
    std::uint64_t gen;
    {
      std::lock_guard lock(frames_mu_);
      gen = frames_gen_;
    }
    // The job's state read *before* its frames: a job is recorded ended only after its last
    // frame is stored, so "ended, then n frames" means all n.
    std::optional<v1::Job> job = overlay(id);
    if (!job) job = through_store([&] { return store_.get(id); });
    if (!job) throw ApiError(ErrorCode::kNotFound, "job " + wire::job_name(id) + " not found");
    const bool done = is_terminal(job->state());
    const std::int64_t recorded = job->progress().frames();
    std::vector<std::string> batch;
    try {
      if (!source) source = through_store([&] { return store_.frames(id); });
      batch = through_store([&] { return source->read(next, kBatch); });
    } catch (const FrameDamaged& e) {
      if (e.index < 0) frames_damaged(*job, 0, recorded - 1, recorded, e.what());
      frames_damaged(*job, e.index, e.index, recorded, e.what());
    }
    if (first_pass && done && batch.empty() && next > recorded)
      throw ApiError(ErrorCode::kOutOfRange, "from_frame: " + std::to_string(next) + " is past the job's end (" +
                                                 std::to_string(recorded) + " frames, 0.." +
                                                 std::to_string(recorded - 1) + ")");
    first_pass = false;
    for (const auto& bytes : batch) {
      if (!frame.ParseFromString(bytes)) frames_damaged(*job, next, next, recorded, "its record cannot be parsed");
      if (omit_positions) frame.clear_positions_m();
      if (gone() || !write(frame)) return;
      ++next;
    }
    // A full batch, or an ended job with frames still to come (the store's answer ends before a
    // damaged frame: asked again from there, it says which): read on.
    if (static_cast<int>(batch.size()) == kBatch || (done && !batch.empty() && recorded > next)) continue;
    if (done) {
      if (recorded > next) frames_damaged(*job, next, recorded - 1, recorded, "missing from the store");
      return;
    }
    if (stopping_)
      throw ApiError(ErrorCode::kUnavailable,
                     std::string("the daemon is shutting down; reconnect") +
                         (store_.shared() ? " (to any daemon of the pool)" : " when it is back") + " with from_frame " +
                         std::to_string(next));
    std::unique_lock lock(frames_mu_);
    // A change wakes it at once; the timeout bounds the latency should one be missed (a pool's
    // listener reconnecting after a store restart).
    frames_cv_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_.load() || frames_gen_ != gen; });
    lock.unlock();
    if (gone()) return;
  }
}

void JobEngine::start() {
  store_.start([this] { wake_streams(); });
  for (int i = 0; i < std::max(1, opt_.workers); ++i) workers_.emplace_back([this] { worker_loop(); });
  keeper_ = std::thread([this] { keeper_loop(); });
}

void JobEngine::begin_shutdown() {
  if (stopping_.exchange(true)) return;
  // What waits on the store gives up soon: a hung database must not hold the exit (the jobs'
  // leases run out and the pool resumes them), while a healthy one has time for the last writes.
  store_.begin_shutdown(std::chrono::steady_clock::now() + kShutdownPatience);
  {
    std::lock_guard lock(mu_);
    wake_.notify_all();
    stop_cv_.notify_all();
  }
  wake_streams();
}

void JobEngine::join() {
  for (auto& t : workers_)
    if (t.joinable()) t.join();
  workers_.clear();
  if (keeper_.joinable()) keeper_.join();
  store_.join();
}

}  // namespace metachron::server

// A daemon's jobs in a pool sharing one PostgreSQL store (pool_manager.h).
#include "server/pool_manager.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "server/admission.h"
#include "server/errors.h"
#include "server/job_execution.h"
#include "server/job_live.h"
#include "wire/wire.h"

namespace metachron::server {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kShutdownPatience = std::chrono::seconds(5);

// A store call from a request: an unreachable store is UNAVAILABLE (the client retries, maybe
// on another daemon), not INTERNAL.
template <class F>
auto through_store(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ApiError&) {
    throw;
  } catch (const FrameDamaged&) {  // the store answered: its data is damaged, not unreachable
    throw;
  } catch (const PermanentStoreError& e) {
    throw ApiError(e.sqlstate.rfind("53", 0) == 0 ? ErrorCode::kResourceExhausted : ErrorCode::kInternal,
                   std::string("the pool's job store refused the request: ") + e.what());
  } catch (const std::exception& e) {
    // The cause names the database's host and port: the daemon's log has it, the client does not.
    spdlog::warn("the pool's job store cannot be reached: {}", e.what());
    throw ApiError(ErrorCode::kUnavailable, "the pool's job store cannot be reached right now; retry (the daemon's "
                                            "log says why)");
  }
}

// A running job's frames and checkpoint in the pool's store: frames wait in memory for the next
// sync, which writes them in one transaction under the claim. A store that is down is retried
// for up to one lease; after that (or once the claim is lost) the run is interrupted.
class PoolJobData final : public JobData {
 public:
  PoolJobData(PgStore& store, Claim claim, std::chrono::milliseconds patience, std::atomic<bool>& lost)
      : store_(store), claim_(std::move(claim)), patience_(patience), lost_(lost),
        durable_(store.frame_count(claim_.job_id)) {}

  std::int64_t count() const override {
    std::lock_guard lock(mu_);
    return durable_ + static_cast<std::int64_t>(pending_.size());
  }
  std::int64_t visible() const override {  // streams serve stored frames only
    std::lock_guard lock(mu_);
    return durable_;
  }
  std::string read(std::int64_t i) const override {
    {
      std::lock_guard lock(mu_);
      if (i >= durable_) return pending_.at(static_cast<std::size_t>(i - durable_));
    }
    auto got = retried([&] { return store_.frames(claim_.job_id, i, 1); });
    if (got.size() != 1) throw std::runtime_error("stored frame " + std::to_string(i) + " is missing from the store");
    return got[0];
  }
  void append(const std::string& record) override {
    std::lock_guard lock(mu_);
    pending_.push_back(record);
  }
  void sync() override {
    std::vector<std::string> batch;
    std::int64_t first = 0;
    {
      std::lock_guard lock(mu_);
      if (pending_.empty()) return;
      batch = pending_;
      first = durable_;
    }
    retried([&] {
      store_.append_frames(claim_, first, batch);
      return 0;
    });
    std::lock_guard lock(mu_);
    durable_ += static_cast<std::int64_t>(batch.size());
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(batch.size()));
  }
  std::optional<Checkpoint> checkpoint() const override {
    auto bytes = store_.checkpoint(claim_.job_id);
    if (!bytes) return std::nullopt;
    return checkpoint_from_bytes(*bytes);
  }
  void save_checkpoint(const Checkpoint& c) override {
    const std::string bytes = checkpoint_bytes(c);
    retried([&] {
      store_.save_checkpoint(claim_, bytes);
      return 0;
    });
  }
  void drop_checkpoint() override { store_.drop_checkpoint(claim_.job_id); }

 private:
  // A store that cannot be reached is retried for a lease (the run is then interrupted and the
  // job resumes where it is claimed next); one that answers with a permanent error (a full
  // disk, a constraint) is tried kPermanentTries times, then the error ends the run: the job
  // FAILS with it, its stored frames kept.
  static constexpr int kPermanentTries = 3;
  template <class F>
  auto retried(F&& f) const -> decltype(f()) {
    const auto give_up = Clock::now() + patience_;
    for (int refused = 1;; ++refused) {
      if (lost_) throw RunInterrupted("its claim was taken over by another daemon");
      try {
        return f();
      } catch (const LostClaim& e) {
        lost_ = true;
        throw RunInterrupted(e.what());
      } catch (const PermanentStoreError& e) {
        if (refused >= kPermanentTries)
          throw std::runtime_error("the pool's job store refused the job's data " + std::to_string(refused) +
                                   " times: " + e.what());
        spdlog::warn("jobs/{}: {}; trying again ({} of {})", claim_.job_id, e.what(), refused, kPermanentTries);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      } catch (const std::exception& e) {
        if (Clock::now() > give_up)
          throw RunInterrupted(std::string("the job store stayed unreachable for a lease: ") + e.what());
        spdlog::warn("jobs/{}: {}; retrying", claim_.job_id, e.what());
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    }
  }

  PgStore& store_;
  const Claim claim_;
  const std::chrono::milliseconds patience_;
  std::atomic<bool>& lost_;
  mutable std::mutex mu_;
  std::int64_t durable_ = 0;
  std::vector<std::string> pending_;
};

}  // namespace

struct PoolManager::Running {
  std::shared_ptr<ActiveJob> live;
  Claim claim;
  std::atomic<bool> lost{false};  // another daemon holds the job now: stop, write nothing
  std::mutex write_mu;            // the keeper's writes against the worker's last one
  bool done = false;              // the worker wrote the attempt's end (under write_mu)
};

PoolManager::PoolManager(PgStore& store, ManagerOptions options, PoolOptions pool)
    : store_(store), opt_(std::move(options)), pool_(std::move(pool)) {
  owner_ = pool_.daemon_name + "/" + requests::new_id();
}

PoolManager::~PoolManager() {
  begin_shutdown();
  join();
}

void PoolManager::start() {
  for (int i = 0; i < std::max(1, opt_.workers); ++i) workers_.emplace_back([this] { worker_loop(); });
  keeper_ = std::thread([this] { keeper_loop(); });
  listener_ = std::thread([this] { listener_loop(); });
}

std::shared_ptr<PoolManager::Running> PoolManager::find_running(const std::string& id) const {
  std::lock_guard lock(mu_);
  auto it = running_.find(id);
  return it == running_.end() ? nullptr : it->second;
}

std::optional<v1::Job> PoolManager::overlay(const std::string& id) const {
  auto r = find_running(id);
  if (!r) return std::nullopt;
  std::lock_guard lock(r->live->mu);
  return r->live->job;
}

v1::Job PoolManager::submit(const v1::JobSpec& spec, const std::string& request_id) {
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
  const std::string spec_bytes = spec.SerializeAsString();
  for (int attempt = 0;; ++attempt) {
    const std::string id = requests::new_id();
    job.set_name(wire::job_name(id));
    std::int64_t queued = 0;
    // Counted and inserted at once, pool-wide: daemons admitting together never pass --max-queued.
    const auto admission = through_store(
        [&] { return store_.insert_queued(id, job, spec_bytes, opt_.admission.limits.max_queued, queued); });
    if (admission == PgStore::Admission::kQueueFull)
      throw ApiError(ErrorCode::kResourceExhausted,
                     "the pool's queue is full (" + std::to_string(queued) + " jobs waiting, --max-queued); retry later");
    if (admission == PgStore::Admission::kInserted) break;
    if (auto again = replay()) return *again;  // the same request id won on another daemon meanwhile
    if (attempt > 8) throw ApiError(ErrorCode::kInternal, "cannot allocate a job id");
  }
  {
    std::lock_guard lock(mu_);
    ++submitted_;
  }
  wake_.notify_one();
  spdlog::info("{}: submitted to the pool ({} nodes, {} frames expected, {} thread{})", describe(job), admitted.nodes,
               admitted.frames_estimate, admitted.threads, admitted.threads == 1 ? "" : "s");
  return job;
}

v1::Job PoolManager::get(const std::string& name, bool with_spec) const {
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

JobPage PoolManager::list(const std::vector<int>& states, int page_size, const std::string& token) const {
  const int limit = requests::page_limit(page_size);
  const std::int64_t before = requests::page_before(token);
  requests::check_states(states);
  return requests::fill_page(through_store([&] { return store_.list(states, before, limit + 1); }), limit,
                             [this](const std::string& id) { return overlay(id); });
}

v1::Job PoolManager::cancel(const std::string& name) {
  const std::string id = requests::job_id(name);
  auto ended_already = [&](const v1::Job& job) {
    return ApiError(ErrorCode::kFailedPrecondition,
                    "job " + job.name() + " has already ended (" + v1::JobState_Name(job.state()) + ")");
  };
  if (auto r = find_running(id)) {
    r->live->cancel = true;
    std::lock_guard lock(r->live->mu);
    if (is_terminal(r->live->job.state())) throw ended_already(r->live->job);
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
      return cancelled;
    }
  }
  // Running on a daemon of the pool (or claimed just now): its keeper reads the request within
  // a keeper tick and stops the run.
  through_store([&] { return store_.request_cancel(id); });
  job = get(id, false);
  spdlog::info("{}: cancel requested of the daemon running it ({})", describe(job), job.daemon());
  return job;
}

void PoolManager::remove(const std::string& name) {
  const std::string id = requests::job_id(name);
  const v1::Job job = get(id, false);
  if (!is_terminal(job.state()))
    throw ApiError(ErrorCode::kFailedPrecondition,
                   "job " + job.name() + " is " + v1::JobState_Name(job.state()) + "; cancel it first");
  through_store([&] {
    store_.remove(id);
    return 0;
  });
  spdlog::info("{}: deleted", describe(job));
}

void PoolManager::frames_damaged(const v1::Job& job, std::int64_t first, std::int64_t last, std::int64_t recorded,
                                 const std::string& why) const {
  const std::string what = requests::frames_lost(first, last, recorded, why);
  if (is_terminal(job.state())) {  // a running job's frames are its owner's to write
    try {
      v1::Job updated = job;
      if (requests::add_data_loss(updated, what)) store_.update(requests::job_id(job.name()), updated);
    } catch (const std::exception& e) {  // the store refuses the write: the stream still says so
      spdlog::error("{}: stored frames damaged ({}); not recorded: {}", job.name(), what, e.what());
    }
  }
  throw ApiError(ErrorCode::kDataLoss, "the job's stored " + what);
}

void PoolManager::stream(const std::string& name, std::int64_t from_frame, bool omit_positions,
                         const std::function<bool(const v1::Frame&)>& write, const std::function<bool()>& gone) const {
  const std::string id = requests::job_id(name);
  if (from_frame < 0)
    throw ApiError(ErrorCode::kInvalidArgument, "from_frame: must be >= 0, got " + std::to_string(from_frame));
  constexpr int kBatch = 64;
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
    const auto job = through_store([&] { return store_.get(id); });
    if (!job) throw ApiError(ErrorCode::kNotFound, "job " + wire::job_name(id) + " not found");
    const bool done = is_terminal(job->state());
    const std::int64_t recorded = job->progress().frames();
    std::vector<std::string> batch;
    try {
      batch = through_store([&] { return store_.frames(id, next, kBatch); });
    } catch (const FrameDamaged& e) {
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
      throw ApiError(ErrorCode::kUnavailable, "the daemon is shutting down; reconnect (to any daemon of the pool) "
                                              "with from_frame " + std::to_string(next));
    std::unique_lock lock(frames_mu_);
    // A notification wakes it at once; the timeout bounds the latency should one be missed (a
    // listener reconnecting after a store restart).
    frames_cv_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_.load() || frames_gen_ != gen; });
    lock.unlock();
    if (gone()) return;
  }
}

void PoolManager::worker_loop() {
  bool store_down = false;
  while (!stopping_) {
    std::optional<Claim> claim;
    try {
      claim = store_.claim(owner_, pool_.lease);
      if (store_down) spdlog::info("the pool's job store is reachable again");
      store_down = false;
    } catch (const std::exception& e) {
      if (!store_down) spdlog::error("cannot claim jobs: {}", e.what());
      store_down = true;
    }
    if (claim) {
      run_claimed(*claim);
      continue;
    }
    std::unique_lock lock(mu_);
    const std::uint64_t seen = submitted_;
    wake_.wait_for(lock, pool_.poll, [&] { return stopping_.load() || submitted_ != seen; });
  }
}

void PoolManager::run_claimed(const Claim& claim) {
  auto r = std::make_shared<Running>();
  r->claim = claim;
  r->live = std::make_shared<ActiveJob>();
  ActiveJob& live = *r->live;
  live.id = claim.job_id;
  live.job = claim.job;
  std::optional<std::string> spec;
  try {
    live.data = std::make_shared<PoolJobData>(store_, claim, pool_.lease, r->lost);
    live.cancel = store_.cancel_requested(claim.job_id);
    spec = store_.spec(claim.job_id);
    live.job.set_state(v1::RUNNING);
    live.job.set_attempts(live.job.attempts() + 1);
    *live.job.mutable_start_time() = now_timestamp();
    live.job.clear_end_time();
    live.job.set_daemon(pool_.daemon_name);
    // Admitted by whichever daemon took the submission: run with at most this daemon's threads
    // (the results do not depend on the thread count).
    const auto cap = static_cast<std::uint32_t>(std::max(1, opt_.admission.limits.max_threads_per_job));
    live.job.set_threads(std::clamp<std::uint32_t>(live.job.threads(), 1, cap));
    live.job.mutable_progress()->set_frames(live.data->count());
    store_.update_claimed(claim, live.job);
  } catch (const std::exception& e) {  // the store went away (or the claim with it): its lease expires
    spdlog::warn("jobs/{}: claimed but not started: {}", claim.job_id, e.what());
    return;
  }
  {
    std::lock_guard lock(mu_);
    running_[claim.job_id] = r;
  }
  const JobEnd end = execute_job(live, spec, opt_, [&] { return stopping_.load() || r->lost.load(); });
  if (r->lost) {
    spdlog::warn("{}: taken over by another daemon of the pool; stopped here", describe(live.job));
  } else {
    finish(*r, end.state, end.error ? &*end.error : nullptr);
  }
  std::lock_guard lock(mu_);
  running_.erase(claim.job_id);
}

void PoolManager::finish(Running& r, v1::JobState state, const v1::JobError* error) {
  ActiveJob& live = *r.live;
  v1::Job done;
  {
    std::lock_guard lock(live.mu);
    requests::close_attempt(live.job, state, error, live.data->visible());
    done = live.job;
  }
  std::lock_guard write_lock(r.write_mu);
  r.done = true;
  const auto give_up = Clock::now() + pool_.lease;
  for (;;) {
    try {
      store_.update_claimed(r.claim, done);
      break;
    } catch (const LostClaim& e) {
      spdlog::warn("{}: its end not recorded, the job was taken over: {}", describe(done), e.what());
      return;
    } catch (const std::exception& e) {
      if (Clock::now() > give_up) {
        spdlog::error("{}: its end ({}) not recorded: {}; the lease runs out and the pool reruns it", describe(done),
                      v1::JobState_Name(state), e.what());
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  if (is_terminal(state)) {
    try {
      live.data->drop_checkpoint();
    } catch (const std::exception&) {  // deleted with the job, or dropped at its next end
    }
  }
  {
    std::lock_guard lock(live.mu);
    live.cv.notify_all();
  }
  requests::log_attempt_end(done, "interrupted; released to the pool");
}

void PoolManager::keeper_loop() {
  // A tick of a third of the lease (at most a second: it also carries progress and cancels), so
  // two ticks can fail before the lease runs out.
  const auto tick = std::min<std::chrono::milliseconds>(pool_.lease / 3, std::chrono::milliseconds(1000));
  while (!stopping_) {
    std::vector<std::shared_ptr<Running>> all;
    {
      std::unique_lock lock(mu_);
      stop_cv_.wait_for(lock, tick, [&] { return stopping_.load(); });
      for (auto& [id, r] : running_) all.push_back(r);
    }
    for (auto& r : all) {
      std::lock_guard write_lock(r->write_mu);
      if (r->done || r->lost) continue;
      try {
        store_.renew(r->claim, pool_.lease);
        if (!r->live->cancel && store_.cancel_requested(r->claim.job_id)) {
          r->live->cancel = true;
          spdlog::info("jobs/{}: cancel requested through another daemon", r->claim.job_id);
        }
        v1::Job snapshot;
        {
          std::lock_guard lock(r->live->mu);
          snapshot = r->live->job;
        }
        if (snapshot.state() == v1::RUNNING) store_.update_claimed(r->claim, snapshot);
      } catch (const LostClaim& e) {
        r->lost = true;
        spdlog::warn("{}", e.what());
      } catch (const std::exception& e) {  // the store is down: the next tick tries again
        spdlog::warn("jobs/{}: lease not renewed: {}", r->claim.job_id, e.what());
      }
    }
  }
}

void PoolManager::listener_loop() {
  // The listener's connection is also the readiness probe: lost (the server went away), or no
  // answer to a round trip within its patience (the server hangs, which keepalives do not see).
  constexpr auto kPingEvery = std::chrono::seconds(2);
  std::unique_ptr<PgStore::FrameListener> listener;
  auto last_ping = Clock::now();
  while (!stopping_) {
    if (listener && Clock::now() - last_ping >= kPingEvery) {
      last_ping = Clock::now();
      if (!listener->ping() && store_reachable_.exchange(false))
        spdlog::warn("the pool's job store does not answer (within {} s)", PgStore::FrameListener::kListenerPatienceS);
    }
    if (!listener || !listener->healthy()) {
      listener.reset();
      try {
        listener = std::make_unique<PgStore::FrameListener>(store_.conninfo());
        last_ping = Clock::now();
        if (!store_reachable_.exchange(true)) spdlog::info("the pool's job store is reachable again");
      } catch (const std::exception& e) {
        if (store_reachable_.exchange(false)) spdlog::warn("the pool's job store cannot be reached: {}", e.what());
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        continue;
      }
    } else if (listener->wait(std::chrono::milliseconds(250)).empty()) {
      continue;
    }
    // A notification, or a new listener (notifications may have been missed meanwhile).
    std::lock_guard lock(frames_mu_);
    ++frames_gen_;
    frames_cv_.notify_all();
  }
}

void PoolManager::begin_shutdown() {
  if (stopping_.exchange(true)) return;
  // What waits on the store gives up soon: a hung database must not hold the exit (the jobs'
  // leases run out and the pool resumes them), while a healthy one has time for the last writes.
  store_.cap_deadlines(Clock::now() + kShutdownPatience);
  {
    std::lock_guard lock(mu_);
    wake_.notify_all();
    stop_cv_.notify_all();
  }
  std::lock_guard lock(frames_mu_);
  frames_cv_.notify_all();
}

void PoolManager::join() {
  for (auto& t : workers_)
    if (t.joinable()) t.join();
  workers_.clear();
  if (keeper_.joinable()) keeper_.join();
  if (listener_.joinable()) listener_.join();
}

}  // namespace metachron::server

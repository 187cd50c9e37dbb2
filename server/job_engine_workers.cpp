// The job engine's workers and keeper (job_engine.h): claim, run, record the end; renew, carry
// progress and cancels, retry the ends the store could not record.
#include <spdlog/spdlog.h>

#include <algorithm>

#include "server/job_engine.h"
#include "server/job_execution.h"
#include "server/job_live.h"

namespace metachron::server {

void JobEngine::worker_loop() {
  bool store_down = false;
  while (!stopping_) {
    std::optional<Claim> claim;
    try {
      claim = store_.claim(owner_, pool_.lease);
      if (store_down) spdlog::info("{} answers claims again", store_.what());
      store_down = false;
    } catch (const std::exception& e) {
      if (!store_down) spdlog::error("cannot claim jobs: {}", e.what());
      store_down = true;
    }
    // A job that could not be started is claimable again at once: wait before the next claim
    // rather than spin on it.
    if (claim && run_claimed(*claim)) continue;
    std::unique_lock lock(mu_);
    const std::uint64_t seen = submitted_;
    wake_.wait_for(lock, pool_.poll, [&] { return stopping_.load() || submitted_ != seen; });
  }
}

bool JobEngine::start_attempt(Running& r, std::optional<std::string>& spec) {
  ActiveJob& live = *r.live;
  const std::string& id = r.claim.job_id;
  try {
    live.data = store_.open_data(r.claim, pool_.lease, r.lost);
    if (store_.cancel_requested(id)) live.cancel = true;
    spec = store_.spec(id);
  } catch (const std::exception& e) {  // the store went away (or the claim with it)
    spdlog::warn("jobs/{}: claimed but not started: {}", id, e.what());
    try {
      store_.release(r.claim);
    } catch (const std::exception&) {  // a pool's lease runs out all the same
    }
    return false;
  }
  v1::Job started;
  {
    std::lock_guard lock(live.mu);
    v1::Job& job = live.job;
    job.set_state(v1::RUNNING);
    job.set_attempts(job.attempts() + 1);
    *job.mutable_start_time() = now_timestamp();
    job.clear_end_time();
    if (store_.shared()) job.set_daemon(pool_.daemon_name);
    // Admitted by whichever daemon took the submission: run with at most this daemon's threads
    // (the results do not depend on the thread count).
    const auto cap = static_cast<std::uint32_t>(std::max(1, opt_.admission.limits.max_threads_per_job));
    job.set_threads(std::clamp<std::uint32_t>(job.threads(), 1, cap));
    job.mutable_progress()->set_frames(live.data->visible());
    started = job;
  }
  std::lock_guard write_lock(r.write_mu);
  r.started = true;
  try {
    store_.update_claimed(r.claim, started);
  } catch (const LostClaim& e) {
    spdlog::warn("jobs/{}: claimed but taken over before it started: {}", id, e.what());
    return false;
  } catch (const std::exception& e) {  // it runs; the next write of its row catches up
    spdlog::error("{}: {} cannot record its start ({}); it runs all the same", describe(started), store_.what(),
                  e.what());
  }
  return true;
}

bool JobEngine::run_claimed(const Claim& claim) {
  auto r = std::make_shared<Running>();
  r->claim = claim;
  r->live = std::make_shared<ActiveJob>();
  r->live->id = claim.job_id;
  r->live->job = claim.job;
  {
    // Listed before it starts, so that a cancel through this daemon finds it here.
    std::lock_guard lock(mu_);
    running_[claim.job_id] = r;
  }
  std::optional<std::string> spec;
  if (!start_attempt(*r, spec)) {
    forget(r);
    return false;
  }
  const JobEnd end = execute_job(*r->live, spec, opt_, [&] { return stopping_.load() || r->lost.load(); });
  if (r->lost) {
    spdlog::warn("{}: taken over by another daemon of the pool; stopped here", describe(r->live->job));
    forget(r);
    return true;
  }
  if (finish(*r, end.state, end.error ? &*end.error : nullptr)) forget(r);  // else kept: the keeper writes it
  wake_streams();
  requests::log_attempt_end(r->end, store_.shared() ? "interrupted; released to the pool"
                                                    : "interrupted by shutdown; resumes at the next start");
  return true;
}

bool JobEngine::finish(Running& r, v1::JobState state, const v1::JobError* error) {
  ActiveJob& live = *r.live;
  v1::Job done;
  {
    std::lock_guard lock(live.mu);
    requests::close_attempt(live.job, state, error, live.data->visible());
    done = live.job;
  }
  std::lock_guard write_lock(r.write_mu);
  r.done = true;
  r.end = std::move(done);
  return record_end(r);
}

bool JobEngine::record_end(Running& r) {
  const v1::Job& done = r.end;
  try {
    store_.update_claimed(r.claim, done);
  } catch (const LostClaim& e) {
    spdlog::warn("{}: its end not recorded, the job was taken over: {}", describe(done), e.what());
    return true;
  } catch (const std::exception& e) {
    if (!r.end_logged)
      spdlog::error("{}: {} cannot record its end ({}) now: {}; kept here, and tried again every keeper tick{}",
                    describe(done), store_.what(), v1::JobState_Name(done.state()), e.what(),
                    store_.shared() ? " until its lease runs out (the pool then reruns it)"
                                    : " (a restart resumes it from what the index last recorded)");
    r.end_logged = true;
    return false;
  }
  if (r.end_logged) spdlog::info("{}: its end ({}) is recorded now", describe(done), v1::JobState_Name(done.state()));
  if (is_terminal(done.state())) {
    try {
      r.live->data->drop_checkpoint();  // only unfinished jobs resume
    } catch (const std::exception&) {  // deleted with the job, or dropped at its next end
    }
  }
  return true;
}

void JobEngine::forget(const std::shared_ptr<Running>& r) {
  std::lock_guard lock(mu_);
  if (auto it = running_.find(r->claim.job_id); it != running_.end() && it->second == r) running_.erase(it);
}

void JobEngine::keeper_loop() {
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
    for (auto& r : all) keep(r);
  }
}

void JobEngine::keep(const std::shared_ptr<Running>& r) {
  std::unique_lock write_lock(r->write_mu);
  if (r->lost || !r->started) return;
  if (r->done) {
    // Its lease is not renewed: in a pool an end that cannot be written lets the job be rerun.
    if (!record_end(*r)) return;
    write_lock.unlock();
    forget(r);
    wake_streams();
    return;
  }
  try {
    store_.renew(r->claim, pool_.lease);
    if (!r->live->cancel && store_.cancel_requested(r->claim.job_id)) {
      r->live->cancel = true;
      spdlog::info("jobs/{}: cancel requested{}", r->claim.job_id, store_.shared() ? " through another daemon" : "");
    }
    if (!store_.shared()) return;  // its progress is served from memory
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

}  // namespace metachron::server

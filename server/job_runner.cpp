// Job manager: the workers. Each takes the oldest queued job, builds its model and runs it,
// storing every frame as it comes; at the end the job's state, summary or error is committed.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "core/checkpoint.h"
#include "core/util/errors.h"
#include "core/simulation.h"
#include "core/solver/forces.h"
#include "spec/spec_io.h"
#include "spec/prepare.h"
#include "server/errors.h"
#include "server/job_live.h"
#include "server/wire.h"
#include "core/util/units.h"

namespace metachron::server {

namespace {

using Clock = std::chrono::steady_clock;

// A job's failure with the reason clients see.
struct JobFailure {
  v1::JobError::Reason reason;
  std::string message;
};

void set_progress(v1::JobProgress* p, const Progress& core, std::int64_t frames, double compile_s) {
  p->set_simulated_time_s(core.time * units::kSPerTime);
  p->set_duration_s(core.duration * units::kSPerTime);
  p->set_steps(core.step);
  p->set_total_steps(core.total_steps);
  p->set_frames(frames);
  p->set_wall_time_s(compile_s + core.wall_seconds);
  p->set_eta_s(core.eta_seconds);
  // By simulated time: the implicit solver's steps are adaptive (no total_steps).
  p->set_fraction(core.duration > 0 ? std::clamp(core.time / core.duration, 0.0, 1.0) : 0.0);
}

struct CancelledWhileCompiling {};

std::string fmt_g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// The spec a checkpoint must be of, and the checkpoint to resume from, if any.
std::optional<Checkpoint> usable_checkpoint(const std::string& path, const std::string& fingerprint,
                                            std::int64_t stored_frames, const std::string& job) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  try {
    Checkpoint c = read_checkpoint(path);
    if (c.fingerprint != fingerprint) {
      spdlog::warn("{}: its checkpoint is of another spec; rerunning from the start", job);
      return std::nullopt;
    }
    if (c.frame_index >= stored_frames) {
      spdlog::warn("{}: its checkpoint is past the stored frames ({} > {}); rerunning from the start", job,
                   c.frame_index + 1, stored_frames);
      return std::nullopt;
    }
    spdlog::info("{}: resuming from its checkpoint at t = {:.6g} s (frame {})", job, c.state.time * units::kSPerTime,
                 c.frame_index);
    return c;
  } catch (const CheckpointError& e) {
    spdlog::warn("{}: {}; rerunning from the start", job, e.what());
    return std::nullopt;
  }
}


}  // namespace

std::shared_ptr<JobManager::Live> JobManager::next_job() {
  std::unique_lock lock(mu_);
  for (;;) {
    queue_cv_.wait(lock, [&] { return stopping_.load() || !queue_.empty(); });
    if (stopping_) return nullptr;
    const std::string id = queue_.front();
    queue_.pop_front();
    auto it = live_.find(id);
    if (it == live_.end()) continue;  // cancelled while queued
    std::shared_ptr<Live> live = it->second;
    std::lock_guard job_lock(live->mu);
    if (live->job.state() != v1::QUEUED) continue;
    --queued_;
    live->job.set_state(v1::RUNNING);
    live->job.set_attempts(live->job.attempts() + 1);
    *live->job.mutable_start_time() = now_timestamp();
    live->job.clear_end_time();
    record(id, live->job);
    return live;
  }
}

void JobManager::worker_loop() {
  while (auto live = next_job()) {
    try {
      run_job(*live);
    } catch (const std::exception& e) {  // finish() itself failed (the index is unwritable)
      spdlog::error("{}: {}", describe(live->job), e.what());
    }
  }
}

void JobManager::run_job(Live& live) {
  const v1::Job start = [&] {
    std::lock_guard lock(live.mu);
    return live.job;
  }();
  const std::int64_t stored = live.log->count();
  spdlog::info("{}: started (attempt {}, {} thread{}{})", describe(start), start.attempts(), start.threads(),
               start.threads() == 1 ? "" : "s",
               stored > 0 ? ", resuming after " + std::to_string(stored) + " stored frames" : "");
  // The job's phase (and, once compiled, how long that took), as GetJob shows it.
  auto set_phase = [&](v1::JobProgress::Phase phase, double compile_s) {
    std::lock_guard lock(live.mu);
    auto* p = live.job.mutable_progress();
    p->set_phase(phase);
    p->set_compile_time_s(compile_s);
    p->set_wall_time_s(compile_s);
    live.cv.notify_all();
  };
  std::optional<JobFailure> failure;
  bool cancelled_compiling = false, wall_exceeded = false;
  RunResult result;
  try {
    v1::JobSpec spec;
    const auto bytes = store_.spec(live.id);
    if (!bytes || !spec.ParseFromString(*bytes)) throw std::runtime_error("the stored spec is unreadable");
    spec.mutable_solver()->set_threads(start.threads());
    set_phase(v1::JobProgress::COMPILING, 0);
    const auto compile_start = Clock::now();
    const Model model = spec::prepare(spec, spec::confined_to(opt_.admission.allowed_data_dir)).model;
    const double compile_s = std::chrono::duration<double>(Clock::now() - compile_start).count();
    set_phase(v1::JobProgress::SIMULATING, compile_s);
    if (model.solver.method == SolverMethod::kExplicit) {  // fixed steps: the exact counts
      const std::int64_t total = total_steps(model);
      const std::int64_t max_steps = opt_.admission.limits.max_steps;
      if (max_steps > 0 && total > max_steps)
        throw JobFailure{v1::JobError::LIMIT_EXCEEDED,
                         "the automatic time step (" + fmt_g(model.time_step * units::kSPerTime) + " s) gives " +
                             std::to_string(total) + " steps; this daemon runs at most " + std::to_string(max_steps) +
                             " per job (--max-steps)"};
      std::lock_guard lock(live.mu);
      auto* p = live.job.mutable_progress();
      p->set_total_steps(total);
      p->set_total_frames(frame_count(model));
    }
    // Compilation is one call that cannot stop halfway: a cancel that came meanwhile ends the
    // job here, before its first step.
    if (live.cancel.load()) throw CancelledWhileCompiling{};

    RunHooks hooks;
    // Re-emit the last stored frame too: it must come out bit for bit as stored, or the rerun
    // is not the run that produced the stored frames (a changed binary or data file).
    hooks.first_frame = std::max<std::int64_t>(0, stored - 1);
    // A checkpoint of this spec whose frames are all stored: go on from it instead of t = 0.
    const std::string checkpoint_path = store_.checkpoint_path(live.id);
    const std::string print = spec::fingerprint(spec);
    std::optional<Checkpoint> resume = usable_checkpoint(checkpoint_path, print, stored, describe(start));
    hooks.checkpoint_interval = resume ? resume->interval : default_checkpoint_interval(model);
    bool checkpoint_failed = false;
    hooks.on_checkpoint = [&](Checkpoint& c) {
      c.fingerprint = print;
      try {
        live.log->sync();  // the checkpoint never claims frames that are not on disk
        write_checkpoint(checkpoint_path, c);
      } catch (const std::exception& e) {  // a full disk: the job goes on, a restart reruns further back
        if (!checkpoint_failed) spdlog::warn("{}: checkpoint not stored: {}", describe(start), e.what());
        checkpoint_failed = true;
      }
    };
    auto last_sync = Clock::now();
    const auto sync_every = std::chrono::duration<double>(opt_.sync_interval_s);
    hooks.on_frame = [&](const Frame& f) {
      const std::string bytes = wire::to_proto(f).SerializeAsString();
      if (f.index < stored) {
        if (bytes != live.log->read(f.index))
          throw JobFailure{v1::JobError::INTERNAL, "the rerun does not reproduce stored frame " +
                                                       std::to_string(f.index) +
                                                       " (the daemon or the data file changed since it was stored)"};
        return;
      }
      live.log->append(bytes);
      if (Clock::now() - last_sync >= sync_every) {
        live.log->sync();
        last_sync = Clock::now();
      }
      std::lock_guard lock(live.mu);
      auto* p = live.job.mutable_progress();
      p->set_frames(live.log->count());
      p->set_simulated_time_s(f.time * units::kSPerTime);
      p->set_steps(f.step);
      if (p->duration_s() > 0) p->set_fraction(std::clamp(p->simulated_time_s() / p->duration_s(), 0.0, 1.0));
      live.cv.notify_all();
    };
    hooks.on_progress = [&](const Progress& p) {
      std::lock_guard lock(live.mu);
      set_progress(live.job.mutable_progress(), p, live.log->count(), compile_s);
    };
    const double max_wall = opt_.admission.limits.max_job_wall_s;
    hooks.cancelled = [&] {
      if (max_wall > 0 && std::chrono::duration<double>(Clock::now() - compile_start).count() > max_wall)
        wall_exceeded = true;
      return wall_exceeded || live.cancel.load() || stopping_.load();
    };
    result = run(model, hooks, resume ? &*resume : nullptr);
  } catch (const CancelledWhileCompiling&) {
    cancelled_compiling = true;
  } catch (const JobFailure& f) {
    failure = f;
  } catch (const SimulationError& e) {
    failure = JobFailure{v1::JobError::DIVERGED, e.what()};
  } catch (const spec::SpecError& e) {  // validated at submit; a data file may have changed since
    failure = JobFailure{v1::JobError::BAD_MODEL, e.what()};
  } catch (const ModelError& e) {
    failure = JobFailure{v1::JobError::BAD_MODEL, std::string("cannot build the model: ") + e.what()};
  } catch (const std::bad_alloc&) {
    failure = JobFailure{v1::JobError::INTERNAL, "out of memory"};
  } catch (const std::exception& e) {
    failure = JobFailure{v1::JobError::INTERNAL, e.what()};
  }
  try {
    live.log->sync();  // before the index says the job ended: it never claims unsynced frames
  } catch (const std::exception& e) {
    if (!failure) failure = JobFailure{v1::JobError::INTERNAL, e.what()};
  }

  if (failure) {
    v1::JobError err;
    err.set_reason(failure->reason);
    err.set_message(failure->message);
    finish(live, v1::FAILED, &err);
    return;
  }
  {
    std::lock_guard lock(live.mu);
    wire::to_proto(result.summary, live.job.mutable_summary());
  }
  if (wall_exceeded && result.status != RunStatus::kCompleted) {
    v1::JobError err;
    err.set_reason(v1::JobError::LIMIT_EXCEEDED);
    err.set_message("ran past this daemon's wall-time limit of " + fmt_g(opt_.admission.limits.max_job_wall_s) +
                    " s (--max-job-wall-s); the frames produced are kept");
    finish(live, v1::FAILED, &err);
    return;
  }
  if (cancelled_compiling) {
    v1::JobError err;
    err.set_reason(v1::JobError::CANCELLED_BY_USER);
    err.set_message("cancelled while its model compiled, before the first step");
    finish(live, v1::CANCELLED, &err);
  } else if (result.status == RunStatus::kCompleted) {
    finish(live, v1::SUCCEEDED, nullptr);
  } else if (live.cancel) {
    v1::JobError err;
    err.set_reason(v1::JobError::CANCELLED_BY_USER);
    err.set_message("cancelled while running; the frames produced are kept");
    finish(live, v1::CANCELLED, &err);
  } else {
    finish(live, v1::QUEUED, nullptr);  // shutdown: resumed at the next start
  }
}

bool JobManager::record(const std::string& id, const v1::Job& job) const {
  try {
    store_.update(id, job);
    return true;
  } catch (const std::exception& e) {
    spdlog::error("{}: the index cannot record its state {} ({}); it goes on, and a restart resumes it from "
                  "what the index last recorded",
                  describe(job), v1::JobState_Name(job.state()), e.what());
    return false;
  }
}

void JobManager::finish(Live& live, v1::JobState state, const v1::JobError* error) {
  v1::Job done;
  bool recorded = false;
  {
    std::lock_guard lock(live.mu);
    v1::Job& job = live.job;
    job.set_state(state);
    auto* p = job.mutable_progress();
    p->set_frames(live.log->count());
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
    recorded = record(live.id, job);
    live.cv.notify_all();
    done = job;
  }
  // Unrecorded (a full disk), an ended job stays in memory, where GetJob finds its real state;
  // the index still says it runs, so a restart resumes it (from its checkpoint, kept for that).
  if (is_terminal(state) && recorded) {
    std::error_code ec;
    std::filesystem::remove(store_.checkpoint_path(live.id), ec);  // only unfinished jobs resume
    std::lock_guard lock(mu_);
    live_.erase(live.id);
  }
  const auto wall = done.progress().wall_time_s();
  switch (state) {
    case v1::SUCCEEDED:
      spdlog::info("{}: succeeded, {} frames in {:.3g} s", describe(done), done.progress().frames(), wall);
      break;
    case v1::CANCELLED:
      spdlog::info("{}: cancelled at t = {:.6g} s, {} frames kept", describe(done), done.progress().simulated_time_s(),
                   done.progress().frames());
      break;
    case v1::FAILED:
      spdlog::warn("{}: failed: {}", describe(done), done.error().message());
      break;
    default:
      spdlog::info("{}: interrupted by shutdown after {} frames; resumes at the next start", describe(done),
                   done.progress().frames());
  }
}

}  // namespace metachron::server

// The run of one job (job_execution.h).
#include "server/job_execution.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "core/checkpoint.h"
#include "core/simulation.h"
#include "core/solver/forces.h"
#include "core/util/errors.h"
#include "core/util/units.h"
#include "wire/wire.h"
#include "spec/prepare.h"
#include "spec/spec_io.h"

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

// The checkpoint to resume from, if the job has one of this spec whose frames are all stored.
std::optional<Checkpoint> usable_checkpoint(const JobData& data, const std::string& fingerprint,
                                            std::int64_t stored_frames, const std::string& job) {
  try {
    std::optional<Checkpoint> c = data.checkpoint();
    if (!c) return std::nullopt;
    if (c->fingerprint != fingerprint) {
      spdlog::warn("{}: its checkpoint is of another spec; rerunning from the start", job);
      return std::nullopt;
    }
    if (c->frame_index >= stored_frames) {
      spdlog::warn("{}: its checkpoint is past the stored frames ({} > {}); rerunning from the start", job,
                   c->frame_index + 1, stored_frames);
      return std::nullopt;
    }
    spdlog::info("{}: resuming from its checkpoint at t = {:.6g} s (frame {})", job, c->state.time * units::kSPerTime,
                 c->frame_index);
    return c;
  } catch (const std::exception& e) {  // CheckpointError, or a store that cannot be read
    spdlog::warn("{}: {}; rerunning from the start", job, e.what());
    return std::nullopt;
  }
}

JobEnd ended(v1::JobState state, v1::JobError::Reason reason = v1::JobError::REASON_UNSPECIFIED,
             const std::string& message = "") {
  JobEnd end{state, std::nullopt};
  if (!message.empty()) {
    end.error.emplace();
    end.error->set_reason(reason);
    end.error->set_message(message);
  }
  return end;
}

}  // namespace

JobEnd execute_job(ActiveJob& live, const std::optional<std::string>& spec_bytes, const ManagerOptions& opt,
                   const std::function<bool()>& interrupted) {
  if (!spec_bytes) return ended(v1::FAILED, v1::JobError::INTERNAL, "the stored spec is missing");
  const v1::Job start = [&] {
    std::lock_guard lock(live.mu);
    return live.job;
  }();
  JobData& data = *live.data;
  const std::int64_t stored = data.count();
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
  };
  std::optional<JobFailure> failure;
  bool cancelled_compiling = false, wall_exceeded = false, interrupted_by_data = false;
  RunResult result;
  try {
    v1::JobSpec spec;
    if (!spec.ParseFromString(*spec_bytes)) throw std::runtime_error("the stored spec is unreadable");
    spec.mutable_solver()->set_threads(start.threads());
    set_phase(v1::JobProgress::COMPILING, 0);
    const auto compile_start = Clock::now();
    const Model model = spec::prepare(spec, spec::confined_to(opt.admission.allowed_data_dir)).model;
    const double compile_s = std::chrono::duration<double>(Clock::now() - compile_start).count();
    set_phase(v1::JobProgress::SIMULATING, compile_s);
    if (model.solver.method == SolverMethod::kExplicit) {  // fixed steps: the exact counts
      const std::int64_t total = total_steps(model);
      const std::int64_t max_steps = opt.admission.limits.max_steps;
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
    const std::string print = spec::fingerprint(spec);
    std::optional<Checkpoint> resume = usable_checkpoint(data, print, stored, describe(start));
    hooks.checkpoint_interval = resume ? resume->interval : default_checkpoint_interval(model);
    bool checkpoint_failed = false;
    hooks.on_checkpoint = [&](Checkpoint& c) {
      c.fingerprint = print;
      try {
        data.sync();  // the checkpoint never claims frames that are not stored
        data.save_checkpoint(c);
      } catch (const std::exception& e) {  // a full disk: the job goes on, a restart reruns further back
        if (!checkpoint_failed) spdlog::warn("{}: checkpoint not stored: {}", describe(start), e.what());
        checkpoint_failed = true;
      }
    };
    auto last_sync = Clock::now();
    const auto sync_every = std::chrono::duration<double>(opt.sync_interval_s);
    hooks.on_frame = [&](const Frame& f) {
      const std::string bytes = wire::to_proto(f).SerializeAsString();
      if (f.index < stored) {
        if (bytes != data.read(f.index))
          throw JobFailure{v1::JobError::INTERNAL, "the rerun does not reproduce stored frame " +
                                                       std::to_string(f.index) +
                                                       " (the daemon or the data file changed since it was stored)"};
        return;
      }
      data.append(bytes);
      if (Clock::now() - last_sync >= sync_every) {
        data.sync();
        last_sync = Clock::now();
      }
      std::lock_guard lock(live.mu);
      auto* p = live.job.mutable_progress();
      p->set_frames(data.visible());
      p->set_simulated_time_s(f.time * units::kSPerTime);
      p->set_steps(f.step);
      if (p->duration_s() > 0) p->set_fraction(std::clamp(p->simulated_time_s() / p->duration_s(), 0.0, 1.0));
      };
    hooks.on_progress = [&](const Progress& p) {
      std::lock_guard lock(live.mu);
      set_progress(live.job.mutable_progress(), p, data.visible(), compile_s);
    };
    const double max_wall = opt.admission.limits.max_job_wall_s;
    hooks.cancelled = [&] {
      if (max_wall > 0 && std::chrono::duration<double>(Clock::now() - compile_start).count() > max_wall)
        wall_exceeded = true;
      return wall_exceeded || live.cancel.load() || interrupted();
    };
    result = run(model, hooks, resume ? &*resume : nullptr);
  } catch (const CancelledWhileCompiling&) {
    cancelled_compiling = true;
  } catch (const RunInterrupted& e) {
    spdlog::warn("{}: interrupted: {}", describe(start), e.what());
    interrupted_by_data = true;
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
  if (interrupted_by_data) return ended(v1::QUEUED);
  try {
    data.sync();  // before the store says the job ended: it never claims frames it does not have
  } catch (const RunInterrupted&) {
    return ended(v1::QUEUED);
  } catch (const std::exception& e) {
    if (!failure) failure = JobFailure{v1::JobError::INTERNAL, e.what()};
  }

  if (failure) return ended(v1::FAILED, failure->reason, failure->message);
  {
    std::lock_guard lock(live.mu);
    wire::to_proto(result.summary, live.job.mutable_summary());
  }
  if (wall_exceeded && result.status != RunStatus::kCompleted)
    return ended(v1::FAILED, v1::JobError::LIMIT_EXCEEDED,
                 "ran past this daemon's wall-time limit of " + fmt_g(opt.admission.limits.max_job_wall_s) +
                     " s (--max-job-wall-s); the frames produced are kept");
  if (cancelled_compiling)
    return ended(v1::CANCELLED, v1::JobError::CANCELLED_BY_USER, "cancelled while its model compiled, before the first step");
  if (result.status == RunStatus::kCompleted) return ended(v1::SUCCEEDED);
  if (live.cancel) return ended(v1::CANCELLED, v1::JobError::CANCELLED_BY_USER, "cancelled while running; the frames produced are kept");
  return ended(v1::QUEUED);  // interrupted: resumed later
}

}  // namespace metachron::server

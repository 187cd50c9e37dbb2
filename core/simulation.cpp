#include "core/simulation.h"

#include <cstdio>

#include <chrono>
#include <cmath>
#include <string>

#include "core/solver/implicit_euler.h"
#include "core/solver/integrator.h"
#include "core/solver/multirate_verlet.h"
#include "core/util/units.h"

namespace metachron {

double default_checkpoint_interval(const Model& m) { return m.solver.duration / 20; }

std::int64_t steps_per_frame(const Model& m) {
  const double interval = m.output.frame_interval;
  if (!(interval > 0)) return std::max<std::int64_t>(1, total_steps(m));
  return std::max<std::int64_t>(1, std::llround(interval / m.time_step));
}

std::int64_t total_steps(const Model& m) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(m.solver.duration / m.time_step - 1e-9)));
}

std::int64_t frame_count(double duration, double interval) {
  if (!(interval > 0) || !(duration > 0)) return 2;
  const double n = duration / interval;
  if (!(n < 1e15)) return INT64_MAX;
  const auto whole = static_cast<std::int64_t>(std::floor(n + 1e-9));
  return whole + 1 + (n - double(whole) > 1e-9 ? 1 : 0);
}

std::int64_t frame_count(const Model& m) {
  if (m.solver.method == SolverMethod::kImplicit) return frame_count(m.solver.duration, m.output.frame_interval);
  const std::int64_t per_frame = steps_per_frame(m), total = total_steps(m);
  return total / per_frame + 1 + (total % per_frame ? 1 : 0);
}

namespace {
void check_finite(const State& s) {
  for (double q : s.x)
    if (!std::isfinite(q))
      throw SimulationError("state became non-finite at t = " + std::to_string(s.time * units::kSPerTime) +
                            " s: the time step is too large for this model");
}
}  // namespace

namespace {
RunResult run_steps(const Model& m, const RunHooks& hooks, const Checkpoint* resume);

// What a failed run's error should add: an explicit step above the estimated stability limit
// is the usual cause of an inverted element or a non-finite state.
std::string failure_context(const Model& m) {
  if (m.solver.method == SolverMethod::kImplicit || !(m.stable_time_step > 0) ||
      !(m.time_step > m.stable_time_step))
    return "";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                " (solver.time_step_s = %.4g s is %.3gx the estimated stable step %.4g s; 0 picks the step "
                "automatically)",
                m.time_step * units::kSPerTime, m.time_step / m.stable_time_step, m.stable_time_step * units::kSPerTime);
  return buf;
}
}  // namespace

RunResult run(const Model& m, const RunHooks& hooks, const Checkpoint* resume) {
  try {
    return run_steps(m, hooks, resume);
  } catch (const SimulationError& e) {
    const std::string context = failure_context(m);
    if (context.empty()) throw;
    throw SimulationError(e.what() + context);
  }
}

namespace {
RunResult run_steps(const Model& m, const RunHooks& hooks, const Checkpoint* resume) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  const double wall_before = resume ? resume->wall_seconds : 0.0;
  auto wall_now = [&] { return wall_before + std::chrono::duration<double>(clock::now() - t0).count(); };
  RunResult out;
  State s = resume ? resume->state : initial_state(m);
  if (static_cast<int>(s.x.size()) != 3 * m.node_count)
    throw SimulationError("the checkpoint is of another model (" + std::to_string(s.x.size() / 3) + " nodes, not " +
                          std::to_string(m.node_count) + ")");
  auto integrator = make_integrator(m);
  if (resume) integrator->load_state(resume->integrator);
  if (!s.forces_valid) integrator->setup(s);  // a checkpoint carries the forces the next step starts from
  const std::int64_t per_frame = steps_per_frame(m), total = total_steps(m);
  const std::int64_t start_step = s.step;
  SummaryBuilder summary = resume ? resume->summary : SummaryBuilder{};
  const int full_every = m.output.full_state_every;
  std::int64_t last_emitted = resume ? resume->frame_index : -1;
  // The floor's impulse from this frame time on (a resume starts at a frame: the checkpoint's).
  auto restart_floor_impulse = [&] {
    if (!m.wall.enabled) return;
    s.floor_impulse.assign(s.x.size(), 0.0);
    s.floor_impulse_from = s.time;
  };
  restart_floor_impulse();
  auto emit = [&](std::int64_t index) {
    Frame f = observe(m, s, index, full_every > 0 && index % full_every == 0);
    restart_floor_impulse();
    summary.add(f);
    last_emitted = index;
    if (index >= hooks.first_frame && hooks.on_frame) hooks.on_frame(f);
  };
  const double every = resume ? resume->interval : hooks.checkpoint_interval;
  double next_checkpoint = every > 0 ? (std::floor(s.time / every + 1e-9) + 1) * every : INFINITY;
  // After a frame: a checkpoint when one is due and the run goes on.
  auto maybe_checkpoint = [&](bool finished) {
    if (finished || !(s.time >= next_checkpoint * (1 - 1e-12))) return;
    next_checkpoint = (std::floor(s.time / every + 1e-9) + 1) * every;
    integrator->checkpoint_sync();
    if (!hooks.on_checkpoint) return;
    Checkpoint c;
    c.state = s;
    c.frame_index = last_emitted;
    c.summary = summary;
    c.integrator = integrator->save_state();
    c.interval = every;
    c.wall_seconds = wall_now();
    hooks.on_checkpoint(c);
  };
  std::int64_t frame_index = s.step / per_frame;
  if (!resume && m.solver.method != SolverMethod::kImplicit && (s.step % per_frame == 0 || s.step == total))
    emit(frame_index);
  auto last_report = clock::now();
  bool cancelled = false;
  // Progress at most every 0.2 s of wall time (always when `force`); `done` is the fraction.
  auto report = [&](std::int64_t frames, std::int64_t steps_total, double done, bool force) {
    const auto now = clock::now();
    if (!hooks.on_progress || (!force && now - last_report <= std::chrono::milliseconds(200))) return;
    last_report = now;
    Progress p;
    p.time = s.time;
    p.duration = m.solver.duration;
    p.step = s.step;
    p.total_steps = steps_total;
    p.frames = frames;
    p.wall_seconds = wall_before + std::chrono::duration<double>(now - t0).count();
    p.eta_seconds = done > 0 ? p.wall_seconds * (1 - done) / done : 0;
    hooks.on_progress(p);
  };
  if (m.solver.method == SolverMethod::kImplicit) {
    // Adaptive steps: frames at multiples of the frame interval in time, not in steps.
    auto* implicit = dynamic_cast<ImplicitEuler*>(integrator.get());
    const double interval = m.output.frame_interval > 0 ? m.output.frame_interval : m.solver.duration;
    const std::int64_t frames = std::max<std::int64_t>(1, std::llround(std::ceil(m.solver.duration / interval - 1e-9)));
    std::int64_t k = static_cast<std::int64_t>(std::floor(s.time / interval + 1e-9));
    if (std::abs(s.time - k * interval) > 1e-9 * interval) throw SimulationError("resume state is not on a frame time");
    if (!resume) emit(k);
    for (++k; k <= frames && !cancelled; ++k) {
      const double target = std::min(m.solver.duration, k * interval);
      while (s.time < target - 1e-12 * target) {
        implicit->advance_to(s, std::min(target, s.time + implicit->step_toward(target - s.time)));
        if (hooks.cancelled && hooks.cancelled()) { cancelled = true; break; }
        report(k, 0, s.time / m.solver.duration, false);
      }
      if (cancelled) break;
      check_finite(s);
      emit(k);
      maybe_checkpoint(k == frames);
    }
    if (!cancelled) report(frames, 0, 1.0, true);  // the end, as the explicit loop reports it
  }
  while (m.solver.method != SolverMethod::kImplicit && s.step < total) {
    integrator->step(s);
    const bool frame_due = s.step % per_frame == 0 || s.step == total;
    if (frame_due) {
      check_finite(s);
      emit(s.step % per_frame == 0 ? s.step / per_frame : frame_index + 1);
      frame_index = s.step / per_frame;
      maybe_checkpoint(s.step == total);
    }
    if ((s.step & 255) == 0 || frame_due) {
      if (hooks.cancelled && hooks.cancelled()) { cancelled = true; break; }
      report(frame_index + 1, total,
             double(s.step - start_step) / double(std::max<std::int64_t>(1, total - start_step)), s.step == total);
    }
  }
  check_finite(s);
  out.status = cancelled ? RunStatus::kCancelled : RunStatus::kCompleted;
  out.summary = summary.finish(m);
  out.summary.complete = !cancelled;
  out.summary.solver = integrator->name();
  if (const auto* multi = dynamic_cast<const MultiRateVerlet*>(integrator.get())) {
    const auto& st = multi->stats();
    out.summary.mean_fine_nodes = st.steps > 0 ? double(st.fine_node_steps) / double(st.steps) : 0.0;
    out.summary.missed_touchdowns = st.missed_touchdowns;
  }
  out.summary.wall_seconds = wall_now();
  out.final_state = std::move(s);
  return out;
}
}  // namespace

}  // namespace metachron

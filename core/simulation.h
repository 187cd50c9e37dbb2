#pragma once
// Runs a compiled model from t = 0 to its duration, handing frames to a sink. This is what the
// CLI's `run`, the daemon's workers and the tests call.
#include <functional>
#include <memory>
#include <string>

#include "core/checkpoint.h"
#include "core/model/model.h"
#include "core/observe/frame.h"
#include "core/observe/summary.h"
#include "core/solver/state.h"

namespace metachron {

struct Progress {
  double time = 0, duration = 0;   // ms
  std::int64_t step = 0, total_steps = 0, frames = 0;
  double wall_seconds = 0, eta_seconds = 0;
};

struct RunHooks {
  std::function<void(const Frame&)> on_frame;           // every frame, in order
  std::function<void(const Progress&)> on_progress;     // about every 0.2 s of wall time
  std::function<bool()> cancelled;                      // polled every few hundred steps
  std::int64_t first_frame = 0;  // frames before this are not handed to on_frame
  // Checkpoints: at the first frame at or after each multiple of checkpoint_interval (ms of
  // simulated time; 0 = none) the integrator drops what it cannot save (checkpoint_sync) and
  // on_checkpoint gets the checkpoint to store. A resumed run keeps the interval it was
  // started with, so both take the same sync points.
  double checkpoint_interval = 0;
  std::function<void(Checkpoint&)> on_checkpoint;
};

enum class RunStatus { kCompleted, kCancelled };

struct RunResult {
  RunStatus status = RunStatus::kCompleted;
  Summary summary;
  State final_state;
};

// The checkpoint interval runs get unless told otherwise: a twentieth of the duration (ms).
double default_checkpoint_interval(const Model& model);

// Number of steps between frames and in total for the model's settings (explicit solvers).
std::int64_t steps_per_frame(const Model& model);
std::int64_t total_steps(const Model& model);

// The frames of a run: one at t = 0, one per whole frame interval, and a last one at the end
// when the duration is not a whole number of intervals; no interval (<= 0): the first and the
// last. `duration` and `interval` in the same unit. Exact when the step divides the interval
// (the automatic explicit step, the implicit solver, which lands on every frame time); what
// admission estimates from a spec before the model exists.
std::int64_t frame_count(double duration, double interval);
// The exact count for a compiled model: with an explicit step, frames every steps_per_frame()
// steps and at the last; otherwise frame_count(duration, interval).
std::int64_t frame_count(const Model& model);

// Throws SimulationError (with time and reason) if the run diverges. With `resume`, goes on from
// that checkpoint (frames after its frame_index are emitted) and ends bit for bit as the
// uninterrupted run with the same checkpoint interval would.
RunResult run(const Model& model, const RunHooks& hooks, const Checkpoint* resume = nullptr);

}  // namespace metachron

#pragma once
// Total nodal force of the model at (x, v, t): springs + volume term + magnetic + gravity
// (+ drag/noise when a thermostat is on), then per-axis zeroing of constrained nodes.
#include <cstdint>
#include <vector>

#include "core/model/model.h"

namespace metachron {

// Thrown when the state leaves the model's domain (inverted element, non-finite values).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Scratch memory for force evaluation, sized once per model.
struct ForceWorkspace {
  explicit ForceWorkspace(const Model& model);
  std::vector<double> element_scratch;  // 24 per element
};

// Optional per-term output, each 3N (for parity checks against LAMMPS force breakdowns).
struct ForceBreakdown {
  std::vector<double> springs, volume, magnetic, gravity, drag;
};

struct ForceInputs {
  const double* x;
  const double* v;    // velocity seen by velocity-dependent forces (LAMMPS: half-step)
  double time;        // ms, for the field program
  std::int64_t step;  // for the noise stream
  double dt;          // ms, for the noise amplitude
};

// f = total force (overwritten). Throws SimulationError on an inverted element.
void compute_forces(const Model& model, ForceWorkspace& ws, const ForceInputs& in, double* f,
                    ForceBreakdown* parts = nullptr);

// Internal (elastic) forces only: springs + volume term. Used for statics and stability.
void internal_forces(const Model& model, ForceWorkspace& ws, const double* x, double* f);

// Uniform [0,1) deviate of a counter-based stream: reproducible for any thread count.
double noise_uniform(std::uint64_t seed, std::int64_t step, std::uint64_t component);

}  // namespace metachron

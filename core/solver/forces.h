#pragma once
// Total nodal force of the model at (x, v, t): springs + volume term + magnetic + gravity
// (+ drag/noise when a thermostat is on), then per-axis zeroing of constrained nodes.
#include <cstdint>
#include <vector>

#include "core/model/model.h"
#include "core/solver/state.h"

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

// Optional per-term output, each 3N (for parity checks against LAMMPS force breakdowns;
// the drag part is the deterministic drag only).
struct ForceBreakdown {
  std::vector<double> springs, volume, magnetic, gravity, drag;
};

struct ForceInputs {
  const double* x;
  const double* v;    // velocity seen by velocity-dependent forces (LAMMPS: half-step)
  double time;        // ms, for the field program
  std::int64_t step;  // for the noise stream
  double dt;          // ms, for the noise amplitude and the contact histories
  bool setup = false;           // first evaluation of a run: contact histories are not advanced
  State* contact = nullptr;     // contact histories to use and update; null = no contact
  // Implicit solver: floor contact set, Coulomb caps and friction smoothing lengths fixed for the
  // step (per node; wall_force_smoothed); null = the explicit law (contact decided by the
  // overlap, cap from the current normal force).
  const std::uint8_t* wall_set = nullptr;
  const double* wall_cap = nullptr;
  const double* wall_eps = nullptr;
};

// f = total force (overwritten). Throws SimulationError on an inverted element.
void compute_forces(const Model& model, ForceWorkspace& ws, const ForceInputs& in, double* f,
                    ForceBreakdown* parts = nullptr);

// The fused per-step force evaluation, to be called by every thread of an enclosing parallel
// region (or serially): f_i = gravity + springs + volume term + magnetic + drag/noise, then the
// axis locks; if kick_v is given, also v_i += kick * f_i / m_i. One element pass and one node
// pass with a fixed summation order, so the result is bit-identical for any thread count.
// An inverted element's index is stored in `inverted` (shared by the region; -1 stays -1).
void force_pass(const Model& model, ForceWorkspace& ws, const ForceInputs& in, double* f, double* kick_v,
                double kick, int& inverted);

// Serial part of contact, run before force_pass: sizes the wall state, updates the pair list
// and computes node-node contact forces into state.self.force.
void prepare_contact(const Model& model, const ForceInputs& in);

// Internal (elastic) forces only: springs + volume term. Used for statics and stability.
void internal_forces(const Model& model, ForceWorkspace& ws, const double* x, double* f);

// Uniform [0,1) deviate of a counter-based stream: reproducible for any thread count.
double noise_uniform(std::uint64_t seed, std::int64_t step, std::uint64_t component);

}  // namespace metachron

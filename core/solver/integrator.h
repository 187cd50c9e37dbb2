#pragma once
// Time integrators: plain objects that advance a State under an immutable Model. The explicit
// velocity-Verlet integrator is the reference one; an implicit solver will sit beside it.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "core/model/model.h"
#include "core/solver/forces.h"
#include "core/solver/state.h"

namespace metachron {

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  // First force evaluation at the state's (x, v, t), as LAMMPS' run setup.
  virtual void setup(State& state) = 0;
  // One step of the model's time step.
  virtual void step(State& state) = 0;
  // Checkpoints (core/checkpoint.h): what the integrator carries from step to step beyond the
  // State, and a point where it drops what cannot be saved (the implicit solver's kept
  // factorization), taken at every checkpoint by the interrupted and the uninterrupted run alike.
  virtual std::string save_state() const { return {}; }
  virtual void load_state(const std::string& /*bytes*/) {}
  virtual void checkpoint_sync() {}
  // Steps until state.time reaches t (ms), landing on it exactly where the integrator can.
  virtual void advance_to(State& state, double t) {
    while (state.time < t - 1e-9 * std::max(1.0, std::abs(t))) step(state);
  }
};

// Velocity Verlet in LAMMPS' order: v += dt/2 f/m; x += dt v; f(x, v_half, t + dt);
// v += dt/2 f/m. Clamped nodes are reset to their reference position with zero velocity.
// cache_field: the sources' field carried between steps by its gradient (FieldCache); false
// samples it afresh at every step (the tests' comparison).
class ExplicitVerlet final : public Integrator {
 public:
  explicit ExplicitVerlet(const Model& model, bool cache_field = true);
  std::string name() const override { return "explicit-verlet"; }
  void setup(State& state) override;
  void step(State& state) override;
  void checkpoint_sync() override { ws_.sync_field_cache(); }

 private:
  const Model& model_;
  ForceWorkspace ws_;
};

std::unique_ptr<Integrator> make_integrator(const Model& model);

// Fresh state at the reference configuration (placement offset applied), zero velocity, t = 0.
State initial_state(const Model& model);

}  // namespace metachron

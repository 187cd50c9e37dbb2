#include <cmath>
#include <string>

#include "core/solver/implicit_euler.h"
#include "core/solver/integrator.h"
#include "core/solver/multirate_verlet.h"
#include "core/util/units.h"

namespace metachron {

State initial_state(const Model& m) {
  State s;
  const int n3 = 3 * m.node_count;
  s.x.resize(n3);
  s.v.assign(n3, 0.0);
  s.f.assign(n3, 0.0);
  for (int i = 0; i < m.node_count; ++i)
    for (int d = 0; d < 3; ++d) s.x[3 * i + d] = m.reference[i][d];
  return s;
}

ExplicitVerlet::ExplicitVerlet(const Model& model, bool cache_field) : model_(model), ws_(model) {
  ws_.cache_field(cache_field);
}

void ExplicitVerlet::setup(State& s) {
  // LAMMPS' run setup: forces at the current (full-step) velocities; histories not advanced.
  compute_forces(model_, ws_, {s.x.data(), s.v.data(), s.time, s.step, model_.time_step, true, &s}, s.f.data());
  s.forces_valid = true;
}

void ExplicitVerlet::step(State& s) {
  if (!s.forces_valid) setup(s);
  const Model& m = model_;
  const int n = m.node_count;
  const double dt = m.time_step, half = 0.5 * dt;
  double* x = s.x.data();
  double* v = s.v.data();
  double* f = s.f.data();
  const double* im = m.inv_mass.data();
  const std::int64_t next = s.step + 1;
  // Time from the step count (as LAMMPS' elapsed time), not accumulated, so it never drifts.
  ForceInputs in{x, v, static_cast<double>(next) * dt, next, dt, false, &s};
  in.floor_impulse = floor_impulse(s);
  int inverted = -1;
  const int* order = m.node_order.size() == static_cast<size_t>(n) ? m.node_order.data() : nullptr;
  bool pairs_stale = false;
  const bool self = m.self.enabled;
  // One parallel region per step: kick + drift, element pass, node pass + kick.
#pragma omp parallel num_threads(m.solver.threads) if (m.solver.threads > 1)
  {
#pragma omp for schedule(static)
    for (int k = 0; k < n; ++k) {
      const int i = order ? order[k] : k;  // the node pass's order: each thread drifts what it reads next
      const double h = half * im[i];
      for (int d = 0; d < 3; ++d) {
        v[3 * i + d] += h * f[3 * i + d];
        x[3 * i + d] += dt * v[3 * i + d];
      }
      if (m.lock_mask[i] == 7) {  // fix move linear 0 0 0: clamped at the reference, at rest
        for (int d = 0; d < 3; ++d) {
          x[3 * i + d] = m.reference[i][d];
          v[3 * i + d] = 0.0;
        }
      }
    }
    if (self) mark_pair_list_stale(m.self, x, n, s.self, pairs_stale);
#pragma omp single
    prepare_contact(m, in, self ? int(pairs_stale) : -1);  // serial: pair list and node-node forces
    force_pass(m, ws_, in, f, v, half, inverted);
  }
  s.step = next;
  s.time = in.time;
  if (inverted >= 0)
    throw SimulationError("element " + std::to_string(inverted + 1) + " inverted at t = " +
                          std::to_string(s.time * units::kSPerTime) + " s: the time step is too large or the loads too strong");
  check_field_finite(m, ws_, x, s.time);
}

std::unique_ptr<Integrator> make_integrator(const Model& model) {
  if (model.solver.method == SolverMethod::kImplicit) return std::make_unique<ImplicitEuler>(model);
  if (model.substeps > 1) return std::make_unique<MultiRateVerlet>(model);
  return std::make_unique<ExplicitVerlet>(model);
}

}  // namespace metachron

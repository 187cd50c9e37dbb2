#include <cmath>
#include <string>

#include "core/solver/integrator.h"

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

ExplicitVerlet::ExplicitVerlet(const Model& model) : model_(model), ws_(model) {}

void ExplicitVerlet::setup(State& s) {
  compute_forces(model_, ws_, {s.x.data(), s.v.data(), s.time, s.step, model_.time_step}, s.f.data());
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
  for (int i = 0; i < n; ++i) {
    const double h = half * im[i];
    for (int d = 0; d < 3; ++d) {
      v[3 * i + d] += h * f[3 * i + d];
      x[3 * i + d] += dt * v[3 * i + d];
    }
  }
  // fix move linear 0 0 0: clamped nodes sit at their reference with zero velocity.
  for (int i : m.clamped)
    for (int d = 0; d < 3; ++d) {
      x[3 * i + d] = m.reference[i][d];
      v[3 * i + d] = 0.0;
    }
  ++s.step;
  // Time from the step count (as LAMMPS' elapsed time), not accumulated, so it never drifts.
  s.time = static_cast<double>(s.step) * dt;
  compute_forces(m, ws_, {x, v, s.time, s.step, dt}, f);
  for (int i = 0; i < n; ++i) {
    const double h = half * im[i];
    for (int d = 0; d < 3; ++d) v[3 * i + d] += h * f[3 * i + d];
  }
}

std::unique_ptr<Integrator> make_integrator(const Model& model) {
  if (model.solver.method == SolverMethod::kImplicit)
    throw std::invalid_argument("solver.method: IMPLICIT is not available yet; use EXPLICIT");
  return std::make_unique<ExplicitVerlet>(model);
}

}  // namespace metachron

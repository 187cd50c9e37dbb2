#include "core/solver/forces.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace metachron {

ForceWorkspace::ForceWorkspace(const Model& m) : element_scratch(24 * m.volume.element_count()) {}

namespace {
inline std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

void check_inverted(int e) {
  if (e >= 0)
    throw SimulationError("element " + std::to_string(e + 1) +
                          " inverted (volume ratio J <= 0): the step is too large or the loads too strong");
}
}  // namespace

double noise_uniform(std::uint64_t seed, std::int64_t step, std::uint64_t component) {
  const std::uint64_t h = splitmix64(splitmix64(seed ^ 0x6A09E667F3BCC909ull) + static_cast<std::uint64_t>(step)) ^
                          splitmix64(component + 0xBB67AE8584CAA73Bull);
  return static_cast<double>(splitmix64(h) >> 11) * 0x1.0p-53;
}

void internal_forces(const Model& m, ForceWorkspace& ws, const double* x, double* f) {
  std::fill(f, f + 3 * m.node_count, 0.0);
  const int threads = m.solver.threads;
  m.springs.add_forces(x, f, threads);
  check_inverted(m.volume.add_forces(x, f, ws.element_scratch.data(), threads));
}

void compute_forces(const Model& m, ForceWorkspace& ws, const ForceInputs& in, double* f, ForceBreakdown* parts) {
  const int n = m.node_count, n3 = 3 * n;
  const int threads = m.solver.threads;
  if (parts) {
    for (auto* v : {&parts->springs, &parts->volume, &parts->magnetic, &parts->gravity, &parts->drag})
      v->assign(n3, 0.0);
    m.springs.add_forces(in.x, parts->springs.data(), threads);
    check_inverted(m.volume.add_forces(in.x, parts->volume.data(), ws.element_scratch.data(), threads));
    m.magnetic.add_forces(field_vector(m.field, in.time), parts->magnetic.data());
    for (int i = 0; i < n3; ++i) parts->gravity[i] = m.gravity_force[i];
  }
  // Sum order per node is fixed (springs, volume, magnetic, gravity, drag), whatever the threads.
  std::copy(m.gravity_force.begin(), m.gravity_force.end(), f);
  m.springs.add_forces(in.x, f, threads);
  check_inverted(m.volume.add_forces(in.x, f, ws.element_scratch.data(), threads));
  if (m.field.magnitude_t != 0) m.magnetic.add_forces(field_vector(m.field, in.time), f);
  if (m.solver.drag_time > 0) {
    // fix langevin: F = -(m/tau) v + sqrt(24 kT m / (tau dt)) (U - 1/2) per component.
    const double tau = m.solver.drag_time, kT = m.solver.temperature;
    const bool noisy = kT > 0;
    for (int i = 0; i < n; ++i) {
      const double mi = m.mass[i];
      const double amp = noisy ? std::sqrt(24.0 * kT * mi / (tau * in.dt)) : 0.0;
      for (int d = 0; d < 3; ++d) {
        double fd = -(mi / tau) * in.v[3 * i + d];
        if (noisy) fd += amp * (noise_uniform(m.solver.seed, in.step, 3ull * i + d) - 0.5);
        f[3 * i + d] += fd;
        if (parts) parts->drag[3 * i + d] = fd;
      }
    }
  }
  // setforce-style constraints act last, on the total (model.md §8.1: fix order).
  for (int i : m.locked) {
    const std::uint8_t mask = m.lock_mask[i];
    for (int d = 0; d < 3; ++d)
      if (mask & (1u << d)) f[3 * i + d] = 0.0;
  }
}

}  // namespace metachron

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

void prepare_contact(const Model& m, const ForceInputs& in) {
  if (!in.contact) return;
  State& s = *in.contact;
  const int n = m.node_count;
  if (m.wall.enabled && s.wall.history.size() != static_cast<size_t>(n)) {
    s.wall.history.assign(n, {});
    s.wall.force.assign(3 * n, 0.0);
    s.wall.touching.assign(n, 0);
  }
  if (m.self.enabled) {
    update_pair_list(m.self, in.x, n, s.self);
    self_contact_forces(m.self, in.x, in.v, m.mass.data(), n, in.dt, in.setup, s.self);
  }
}

void force_pass(const Model& m, ForceWorkspace& ws, const ForceInputs& in, double* f, double* kick_v, double kick,
                int& inverted) {
  double* scratch = ws.element_scratch.data();
  m.volume.element_forces(in.x, scratch, inverted);  // ends with a barrier
  const int n = m.node_count;
  const Vec3 B = field_vector(m.field, in.time);
  const double* q = m.magnetic.weight().data();
  const double* g = m.gravity_force.data();
  const bool drag = m.solver.drag_time > 0;
  const double tau = m.solver.drag_time, kT = m.solver.temperature;
  const bool noisy = drag && kT > 0;
  const std::uint8_t* lock = m.lock_mask.data();
  const bool wall = m.wall.enabled && in.contact;
  const double* pair_f = m.self.enabled && in.contact ? in.contact->self.force.data() : nullptr;
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) {
    // Fixed sum order per node: gravity, springs, volume term, magnetic, drag/noise.
    double fx = g[3 * i], fy = g[3 * i + 1], fz = g[3 * i + 2];
    m.springs.accumulate(i, in.x, fx, fy, fz);
    m.volume.gather(i, scratch, fx, fy, fz);
    fx += q[i] * B.x;
    fy += q[i] * B.y;
    fz += q[i] * B.z;
    if (drag) {
      // fix langevin: F = -(m/tau) v + sqrt(24 kT m / (tau dt)) (U - 1/2) per component.
      const double mi = m.mass[i], c = mi / tau;
      const double* v = in.v + 3 * i;
      fx -= c * v[0];
      fy -= c * v[1];
      fz -= c * v[2];
      if (noisy) {
        const double amp = std::sqrt(24.0 * kT * mi / (tau * in.dt));
        const std::uint64_t k = 3ull * static_cast<std::uint64_t>(i);
        fx += amp * (noise_uniform(m.solver.seed, in.step, k) - 0.5);
        fy += amp * (noise_uniform(m.solver.seed, in.step, k + 1) - 0.5);
        fz += amp * (noise_uniform(m.solver.seed, in.step, k + 2) - 0.5);
      }
    }
    if (pair_f) {
      fx += pair_f[3 * i];
      fy += pair_f[3 * i + 1];
      fz += pair_f[3 * i + 2];
    }
    if (wall) {  // fix wall/gran, post_force after addforce and langevin
      WallContactState& w = in.contact->wall;
      double* fw = w.force.data() + 3 * i;
      if (in.wall_set) {
        wall_force_smoothed(m.wall, in.x[3 * i + 2], in.v + 3 * i, m.mass[i], in.dt, in.wall_set[i] != 0,
                            in.wall_cap[i], in.wall_eps[i], w.history[i], fw);
        w.touching[i] = in.wall_set[i];
      } else {
        wall_force(m.wall, in.x[3 * i + 2], in.v + 3 * i, m.mass[i], in.dt, in.setup, w.history[i], fw,
                   w.touching[i]);
      }
      fx += fw[0];
      fy += fw[1];
      fz += fw[2];
    }
    // setforce-style constraints act last, on the total (model.md §8.1: fix order).
    if (const std::uint8_t mask = lock[i]) {
      if (mask & 1) fx = 0;
      if (mask & 2) fy = 0;
      if (mask & 4) fz = 0;
    }
    f[3 * i] = fx;
    f[3 * i + 1] = fy;
    f[3 * i + 2] = fz;
    if (kick_v) {
      const double h = kick * m.inv_mass[i];
      kick_v[3 * i] += h * fx;
      kick_v[3 * i + 1] += h * fy;
      kick_v[3 * i + 2] += h * fz;
    }
  }
}

void compute_forces(const Model& m, ForceWorkspace& ws, const ForceInputs& in, double* f, ForceBreakdown* parts) {
  const int n3 = 3 * m.node_count;
  if (parts) {
    for (auto* v : {&parts->springs, &parts->volume, &parts->magnetic, &parts->gravity, &parts->drag})
      v->assign(n3, 0.0);
    m.springs.add_forces(in.x, parts->springs.data(), 1);
    check_inverted(m.volume.add_forces(in.x, parts->volume.data(), ws.element_scratch.data(), 1));
    if (m.field.magnitude_t != 0) m.magnetic.add_forces(field_vector(m.field, in.time), parts->magnetic.data());
    for (int i = 0; i < n3; ++i) parts->gravity[i] = m.gravity_force[i];
    if (m.solver.drag_time > 0)
      for (int i = 0; i < n3; ++i) parts->drag[i] = -(m.mass[i / 3] / m.solver.drag_time) * in.v[i];
  }
  prepare_contact(m, in);
  int inverted = -1;
  const int threads = m.solver.threads;
#pragma omp parallel num_threads(threads) if (threads > 1)
  force_pass(m, ws, in, f, nullptr, 0.0, inverted);
  check_inverted(inverted);
}

}  // namespace metachron

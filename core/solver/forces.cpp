#include "core/solver/forces.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/util/simd.h"
#include "core/util/units.h"

namespace metachron {

namespace {
inline std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A draw hashes the step's key with a hash of the component; the latter is the same every step.
inline std::uint64_t component_hash(std::uint64_t component) { return splitmix64(component + 0xBB67AE8584CAA73Bull); }
inline double uniform_hashed(std::uint64_t key, std::uint64_t component_hash) {
  return static_cast<double>(splitmix64(key ^ component_hash) >> 11) * 0x1.0p-53;
}

std::vector<std::uint64_t> noise_hash_table(const Model& m) {
  std::vector<std::uint64_t> h;
  if (m.solver.drag_time > 0 && m.solver.temperature > 0) {
    h.resize(3 * static_cast<size_t>(m.node_count));
    for (size_t c = 0; c < h.size(); ++c) h[c] = component_hash(c);
  }
  return h;
}

void check_inverted(int e) {
  if (e >= 0)
    throw SimulationError("element " + std::to_string(e + 1) +
                          " inverted (volume ratio J <= 0): the step is too large or the loads too strong");
}
}  // namespace

std::uint64_t noise_step_key(std::uint64_t seed, std::int64_t step) {
  return splitmix64(splitmix64(seed ^ 0x6A09E667F3BCC909ull) + static_cast<std::uint64_t>(step));
}

std::uint64_t noise_substep_key(std::uint64_t seed, std::int64_t substep) {
  return splitmix64(splitmix64(seed ^ 0x3C6EF372FE94F82Bull) + static_cast<std::uint64_t>(substep));
}

double noise_uniform_keyed(std::uint64_t key, std::uint64_t component) {
  return uniform_hashed(key, component_hash(component));
}

ForceWorkspace::ForceWorkspace(const Model& m)
    : element_scratch(24 * m.volume.element_count()),
      noise_hash(noise_hash_table(m)),
      field_scratch(24 * static_cast<size_t>(m.field_load.element_count())) {
  field_cache.points.resize(m.field_load.point_count());
  field_cache.reach = m.source_reach;
}

FieldCache* begin_field(const Model& m, ForceWorkspace& ws, double time) {
  ws.field_now = m.sources.at(time);
  if (!ws.field_cache.enabled) return nullptr;
  ws.field_cache.begin(ws.field_now);
  return &ws.field_cache;
}

void check_field_finite(const Model& m, ForceWorkspace& ws, const double* x, double time) {
  if (ws.field_bad < 0) return;
  const int e = ws.field_bad;
  ws.field_bad = -1;
  std::string why;
  for (int n : m.mesh.elements[e]) {
    why = m.sources.diagnose({x[3 * n], x[3 * n + 1], x[3 * n + 2]}, time);
    if (!why.empty()) break;
  }
  if (why.empty()) why = "the field of the sources is not finite";
  throw SimulationError(why + " (element " + std::to_string(e + 1) + ", t = " +
                        std::to_string(time * units::kSPerTime) + " s)");
}

double noise_uniform(std::uint64_t seed, std::int64_t step, std::uint64_t component) {
  return noise_uniform_keyed(noise_step_key(seed, step), component);
}

void internal_forces(const Model& m, ForceWorkspace& ws, const double* x, double* f) {
  std::fill(f, f + 3 * m.node_count, 0.0);
  const int threads = m.solver.threads;
  m.springs.add_forces(x, f, threads);
  check_inverted(m.volume.add_forces(x, f, ws.element_scratch.data(), threads));
}

void prepare_contact(const Model& m, const ForceInputs& in, int pairs_stale) {
  if (!in.contact) return;
  State& s = *in.contact;
  const int n = m.node_count;
  if (m.wall.enabled && s.wall.history.size() != static_cast<size_t>(n)) {
    s.wall.history.assign(n, {});
    s.wall.force.assign(3 * n, 0.0);
    s.wall.touching.assign(n, 0);
  }
  if (m.self.enabled) {
    update_pair_list(m.self, in.x, n, s.self, pairs_stale);
    self_contact_forces(m.self, in.x, in.v, m.mass.data(), n, in.dt, in.setup, s.self, in.pair_smoothing);
  }
}

namespace {
// What every node's force of one evaluation shares.
Xyz field_lanes(Vec3 b) { return Xyz{b.x, b.y, b.z, 0.0}; }

struct NodeForceTerms {
  const Model& m;
  const ForceInputs& in;
  const double* scratch;  // volume-term element forces
  Xyz B;  // the field, {Bx, By, Bz, 0}
  bool drag, noisy, wall;
  const double* pair_f;
  const std::uint64_t* noise_hash;  // ForceWorkspace::noise_hash
  const double* field_f;            // non-uniform field's element forces, or null
};

NodeForceTerms node_force_terms(const Model& m, const ForceWorkspace& ws, const ForceInputs& in, double time) {
  const bool drag = m.solver.drag_time > 0;
  const double* scratch = ws.element_scratch.data();
  return {m,
          in,
          scratch,
          field_lanes(field_vector(m.field, time)),
          drag,
          drag && m.solver.temperature > 0,
          m.wall.enabled && in.contact != nullptr,
          m.self.enabled && in.contact ? in.contact->self.force.data() : nullptr,
          ws.noise_hash.data(),
          m.field_load.element_count() > 0 ? ws.field_scratch.data() : nullptr};
}

// Node i's total force with step dt (noise amplitude, floor history) and noise stream `key`,
// one SIMD value per node (core/util/simd.h: the same operations per component as a scalar
// form, so the same bits).
[[gnu::always_inline]] inline Xyz node_force(const NodeForceTerms& t, int i, double dt, std::uint64_t key) {
  const Model& m = t.m;
  const ForceInputs& in = t.in;
  // Fixed sum order per node: gravity, springs, volume term, magnetic, drag/noise.
  Xyz f = load_xyz(m.gravity_force.data() + 3 * i);
  f += m.springs.accumulate(i, in.x);
  f += m.volume.gather(i, t.scratch);
  f += m.magnetic.weight()[i] * t.B;
  if (t.field_f) f += m.field_load.gather(i, t.field_f);
  if (t.drag) {
    // fix langevin: F = -(m/tau) v + sqrt(24 kT m / (tau dt)) (U - 1/2) per component.
    const double mi = m.mass[i], tau = m.solver.drag_time, c = mi / tau;
    f -= c * load_xyz(in.v + 3 * i);
    if (t.noisy) {
      const double amp = std::sqrt(24.0 * m.solver.temperature * mi / (tau * dt));
      const std::uint64_t* h = t.noise_hash + 3 * i;
      const Xyz u = {uniform_hashed(key, h[0]), uniform_hashed(key, h[1]), uniform_hashed(key, h[2]), 0.5};
      f += amp * (u - 0.5);
    }
  }
  if (t.pair_f) f += load_xyz(t.pair_f + 3 * i);
  if (t.wall) {  // fix wall/gran, post_force after addforce and langevin
    WallContactState& w = in.contact->wall;
    double* fw = w.force.data() + 3 * i;
    if (in.wall_set) {
      wall_force_smoothed(m.wall, in.x[3 * i + 2], in.v + 3 * i, m.mass[i], dt, in.wall_set[i] != 0, in.wall_cap[i],
                          in.wall_eps[i], w.history[i], fw);
      w.touching[i] = in.wall_set[i];
    } else {
      wall_force(m.wall, in.x[3 * i + 2], in.v + 3 * i, m.mass[i], dt, in.setup, w.history[i], fw, w.touching[i]);
    }
    f += load_xyz(fw);
    // Each evaluation stands for dt of the force (the two half kicks around it); the setup's
    // is left out (its half kick is the run's first, an end effect of dt/2).
    if (in.floor_impulse && !in.setup && (fw[0] != 0 || fw[1] != 0 || fw[2] != 0))
      for (int d = 0; d < 3; ++d) in.floor_impulse[3 * i + d] += dt * fw[d];
  }
  // setforce-style constraints act last, on the total (docs/model.md §8.3: fix order).
  if (const std::uint8_t mask = m.lock_mask[i]) {
    if (mask & 1) f[0] = 0;
    if (mask & 2) f[1] = 0;
    if (mask & 4) f[2] = 0;
  }
  return f;
}
}  // namespace

METACHRON_AVX2_CLONE
void force_pass(const Model& m, ForceWorkspace& ws, const ForceInputs& in, double* f, double* kick_v, double kick,
                int& inverted) {
  double* scratch = ws.element_scratch.data();
  m.volume.element_forces(in.x, scratch, inverted);  // ends with a barrier
  if (m.field_load.element_count() > 0) {
    FieldCache* cache = nullptr;
#pragma omp single copyprivate(cache)
    cache = begin_field(m, ws, in.time);  // ends with a barrier
    m.field_load.element_forces(ws.field_now, in.x, ws.field_scratch.data(), ws.field_bad, cache);  // ends with a barrier
  }
  const int n = m.node_count;
  const NodeForceTerms terms = node_force_terms(m, ws, in, in.time);
  const bool noisy = terms.noisy;
  const std::uint64_t key = noisy ? noise_step_key(m.solver.seed, in.step) : 0;
  const std::uint64_t fine_key = noisy && in.fine ? noise_substep_key(m.solver.seed, in.fine_step) : 0;
  const double fine_kick = in.fine ? 0.5 * in.fine_dt : 0.0;
  const int* order = m.node_order.size() == static_cast<size_t>(n) ? m.node_order.data() : nullptr;
#pragma omp for schedule(static)
  for (int k = 0; k < n; ++k) {
    const int i = order ? order[k] : k;
    const bool fine = in.fine && in.fine[i];
    const Xyz fi = node_force(terms, i, fine ? in.fine_dt : in.dt, fine ? fine_key : key);
    store_xyz(f + 3 * i, fi);
    if (kick_v) {
      const double h = (fine ? fine_kick : kick) * m.inv_mass[i];
      store_xyz(kick_v + 3 * i, load_xyz(kick_v + 3 * i) + h * fi);
    }
  }
}

int fine_node_forces(const Model& m, ForceWorkspace& ws, const ForceInputs& in, const std::vector<int>& nodes,
                     const std::vector<int>& elements, double* f) {
  double* scratch = ws.element_scratch.data();
  int inverted = -1;
  for (int e : elements)
    if (!m.volume.element_force(e, in.x, scratch + 24 * e)) inverted = e;
  if (m.field_load.element_count() > 0) {
    FieldCache* cache = begin_field(m, ws, in.time);
    for (int e : elements)
      if (const int k = m.field_load.slot(e);
          k >= 0 && !m.field_load.element_force(k, ws.field_now, in.x, ws.field_scratch.data() + 24 * k, cache))
        ws.field_bad = e;
  }
  const NodeForceTerms terms = node_force_terms(m, ws, in, in.time);
  const std::uint64_t key = terms.noisy ? noise_substep_key(m.solver.seed, in.fine_step) : 0;
  for (int i : nodes) store_xyz(f + 3 * i, node_force(terms, i, in.fine_dt, key));
  return inverted;
}

void compute_forces(const Model& m, ForceWorkspace& ws, const ForceInputs& in, double* f) {
  prepare_contact(m, in);
  int inverted = -1;
  const int threads = m.solver.threads;
#pragma omp parallel num_threads(threads) if (threads > 1)
  force_pass(m, ws, in, f, nullptr, 0.0, inverted);
  check_inverted(inverted);
  check_field_finite(m, ws, in.x, in.time);
}

}  // namespace metachron

#include "core/solver/multirate_verlet.h"

#include <cmath>
#include <string>

#include "core/util/bytes.h"
#include "core/util/units.h"

namespace metachron {

MultiRateVerlet::MultiRateVerlet(const Model& model, bool cache_field)
    : model_(model),
      ws_(model),
      fine_(model.node_count, 0),
      mark_(model.node_count, -1),
      element_mark_(model.volume.element_count(), -1) {
  ws_.cache_field(cache_field);
}

std::string MultiRateVerlet::save_state() const {
  ByteWriter w;
  w.put_vector(fine_);
  w.put(stats_);
  return w.bytes();
}

void MultiRateVerlet::load_state(const std::string& bytes) {
  if (bytes.empty()) return;
  ByteReader r(bytes);
  std::vector<std::uint8_t> fine;
  r.get_vector(fine);
  if (fine.size() != fine_.size()) throw std::runtime_error("multi-rate state of another model");
  fine_ = std::move(fine);
  r.get(stats_);
  force_rebuild_ = true;
}

void MultiRateVerlet::setup(State& s) {
  compute_forces(model_, ws_, {s.x.data(), s.v.data(), s.time, s.step, model_.time_step, true, &s}, s.f.data());
  s.forces_valid = true;
}

// The band: a node is fine while its gap to the floor (beyond the contact distance) is below
// the band width plus twice its normal travel in one step, or while it touches; it leaves at
// twice that width, so a node rattling at the band's edge does not switch every step. Called by
// every thread of the step's region (each decides its share of the nodes); ends with the lists
// rebuilt by one thread when the band changed.
void MultiRateVerlet::select_fine_nodes(const State& s) {
  const Model& m = model_;
  const double dT = m.time_step, band = m.fine_band;
  const double zone = contact::contact_reach(m.wall.law);  // the cohesive zone acts from this gap
  const double* x = s.x.data();
  const double* v = s.v.data();
  const std::uint8_t* touching = s.wall.touching.empty() ? nullptr : s.wall.touching.data();
  bool changed = false;
  std::int64_t missed = 0;
#pragma omp for schedule(static) nowait
  for (int i = 0; i < m.node_count; ++i) {
    std::uint8_t in = 0;
    if (m.inv_mass[i] > 0) {
      const double gap = std::abs(x[3 * i + 2] - m.wall.height) - m.wall.radius - zone;
      const double reach = 2 * std::abs(v[3 * i + 2]) * dT + (fine_[i] ? 2 * band : band);
      const bool touches = touching && touching[i];
      in = touches || gap < reach;
      if (touches && !fine_[i]) ++missed;
    }
    changed |= in != fine_[i];
    fine_[i] = in;
  }
  if (changed) {
#pragma omp atomic write
    band_changed_ = true;
  }
  if (missed) {
#pragma omp atomic
    stats_.missed_touchdowns += missed;
  }
#pragma omp barrier
#pragma omp single
  {
    if (band_changed_ || stats_.steps == 0 || force_rebuild_) {
      rebuild_lists();
      if (!force_rebuild_) ++stats_.set_rebuilds;
      force_rebuild_ = false;
    }
    band_changed_ = false;
    for (size_t h = 0; h < halo_.size(); ++h)
      for (int d = 0; d < 3; ++d) halo_x0_[3 * h + d] = x[3 * halo_[h] + d];
  }
}

// Fine nodes, the elements they belong to (their volume term is evaluated at every sub-step)
// and the halo: the other nodes those elements and the fine nodes' springs read.
void MultiRateVerlet::rebuild_lists() {
  const Model& m = model_;
  ++epoch_;
  fine_nodes_.clear();
  fine_elements_.clear();
  halo_.clear();
  const auto& start = m.volume.incidence_start();
  const auto& slots = m.volume.incidence();
  const auto& rows = m.springs.row_start();
  const auto& cols = m.springs.col();
  const auto& elements = m.volume.elements();
  auto add_halo = [&](int b) {
    if (!fine_[b] && mark_[b] != epoch_) {
      mark_[b] = epoch_;
      halo_.push_back(b);
    }
  };
  for (int i = 0; i < m.node_count; ++i) {
    if (!fine_[i]) continue;
    fine_nodes_.push_back(i);
    for (int q = start[i]; q < start[i + 1]; ++q) {
      const int e = slots[q] / 8;
      if (element_mark_[e] == epoch_) continue;
      element_mark_[e] = epoch_;
      fine_elements_.push_back(e);
      for (int b : elements[e].nodes) add_halo(b);
    }
    for (int q = rows[i]; q < rows[i + 1]; ++q) add_halo(cols[q]);
  }
  halo_x0_.resize(3 * halo_.size());
}

// Sub-steps 1 .. k-1 of the fine nodes (the k-th ends with the step's force pass). The halo
// follows its drift x0 + t v; the fine nodes' end-of-sub-step and start-of-next half kicks are
// one kick of dt.
void MultiRateVerlet::fine_substeps(State& s, std::int64_t fine0, int& inverted) {
  const Model& m = model_;
  const int k = m.substeps;
  const double dt = m.fine_time_step, t0 = static_cast<double>(s.step) * m.time_step;
  double* x = s.x.data();
  double* v = s.v.data();
  double* f = s.f.data();
  const double* im = m.inv_mass.data();
  const int nh = static_cast<int>(halo_.size());
  for (int j = 1; j < k; ++j) {
    const double tj = j * dt;
    for (int h = 0; h < nh; ++h)
      for (int d = 0; d < 3; ++d) x[3 * halo_[h] + d] = halo_x0_[3 * h + d] + tj * v[3 * halo_[h] + d];
    ForceInputs in{x, v, t0 + tj, s.step + 1, m.time_step, false, &s};
    in.floor_impulse = floor_impulse(s);
    in.fine_dt = dt;
    in.fine_step = fine0 + j;
    const int e = fine_node_forces(m, ws_, in, fine_nodes_, fine_elements_, f);
    if (e >= 0) inverted = e;
    for (int i : fine_nodes_)
      for (int d = 0; d < 3; ++d) {
        v[3 * i + d] += dt * im[i] * f[3 * i + d];
        x[3 * i + d] += dt * v[3 * i + d];
      }
  }
  for (int h = 0; h < nh; ++h)
    for (int d = 0; d < 3; ++d) x[3 * halo_[h] + d] = halo_x0_[3 * h + d] + m.time_step * v[3 * halo_[h] + d];
}

void MultiRateVerlet::step(State& s) {
  if (!s.forces_valid) setup(s);
  const Model& m = model_;
  const int n = m.node_count;
  const double dT = m.time_step, dt = m.fine_time_step;
  double* x = s.x.data();
  double* v = s.v.data();
  double* f = s.f.data();
  const double* im = m.inv_mass.data();
  const std::int64_t next = s.step + 1, fine0 = s.step * m.substeps;
  ForceInputs in{x, v, static_cast<double>(next) * dT, next, dT, false, &s};
  in.floor_impulse = floor_impulse(s);
  in.fine = fine_.data();
  in.fine_dt = dt;
  in.fine_step = fine0 + m.substeps;
  const std::uint8_t* fine = fine_.data();
  int inverted = -1;
  const int* order = m.node_order.size() == static_cast<size_t>(n) ? m.node_order.data() : nullptr;
  bool pairs_stale = false;
  const bool self = m.self.enabled;
#pragma omp parallel num_threads(m.solver.threads) if (m.solver.threads > 1)
  {
    select_fine_nodes(s);
#pragma omp for schedule(static)
    for (int k = 0; k < n; ++k) {
      const int i = order ? order[k] : k;  // the node pass's order: each thread drifts what it reads next
      const double h = fine[i] ? dt : dT;
      for (int d = 0; d < 3; ++d) {
        v[3 * i + d] += 0.5 * h * im[i] * f[3 * i + d];
        x[3 * i + d] += h * v[3 * i + d];
      }
      if (m.lock_mask[i] == 7) {  // clamped at the reference, at rest (never fine)
        for (int d = 0; d < 3; ++d) {
          x[3 * i + d] = m.reference[i][d];
          v[3 * i + d] = 0.0;
        }
      }
    }
#pragma omp single
    fine_substeps(s, fine0, inverted);
    if (self) mark_pair_list_stale(m.self, x, n, s.self, pairs_stale);
#pragma omp single
    prepare_contact(m, in, self ? int(pairs_stale) : -1);  // node-node contact at the step's end
    force_pass(m, ws_, in, f, v, 0.5 * dT, inverted);
  }
  s.step = next;
  s.time = in.time;
  ++stats_.steps;
  stats_.fine_node_steps += static_cast<std::int64_t>(fine_nodes_.size());
  if (inverted >= 0)
    throw SimulationError("element " + std::to_string(inverted + 1) + " inverted at t = " +
                          std::to_string(s.time * units::kSPerTime) + " s: the time step is too large or the loads too strong");
  check_field_finite(m, ws_, x, s.time);
}

}  // namespace metachron

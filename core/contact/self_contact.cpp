#include "core/contact/self_contact.h"

#include <algorithm>
#include <cmath>

#include "core/util/threads.h"

namespace metachron {

bool SelfContact::excluded_pair(int i, int j) const {
  const auto b = excluded.begin() + excluded_start[i], e = excluded.begin() + excluded_start[i + 1];
  return std::binary_search(b, e, j);
}

void build_exclusions(SelfContact& sc, const std::vector<int>& rs, const std::vector<int>& col, int hops) {
  const int n = static_cast<int>(rs.size()) - 1;
  sc.excluded_start.assign(n + 1, 0);
  sc.excluded.clear();
  std::vector<int> frontier, next, seen;
  std::vector<int> mark(n, -1);
  for (int i = 0; i < n; ++i) {
    seen.clear();
    frontier.assign(1, i);
    mark[i] = i;
    for (int h = 0; h < hops; ++h) {
      next.clear();
      for (int a : frontier)
        for (int q = rs[a]; q < rs[a + 1]; ++q) {
          const int b = col[q];
          if (mark[b] == i) continue;
          mark[b] = i;
          next.push_back(b);
          seen.push_back(b);
        }
      frontier.swap(next);
    }
    std::sort(seen.begin(), seen.end());
    sc.excluded.insert(sc.excluded.end(), seen.begin(), seen.end());
    sc.excluded_start[i + 1] = static_cast<int>(sc.excluded.size());
  }
}

namespace {
// Nodes [lo, hi) moved past half the skin (an OR, which vectorizes where a max does not).
bool moved_past_half_skin(const SelfContact& sc, const double* x, const double* x0, int lo, int hi) {
  const double half_skin = 0.5 * sc.skin, limit2 = half_skin * half_skin;
  bool moved = false;
  for (int q = 3 * lo; q < 3 * hi; q += 3) {
    const double dx = x[q] - x0[q], dy = x[q + 1] - x0[q + 1], dz = x[q + 2] - x0[q + 2];
    moved |= dx * dx + dy * dy + dz * dz >= limit2;
  }
  return moved;
}
}  // namespace

bool pair_list_stale(const SelfContact& sc, const double* x, int n, const SelfContactState& st) {
  return st.x_at_build.empty() || moved_past_half_skin(sc, x, st.x_at_build.data(), 0, n);
}

void mark_pair_list_stale(const SelfContact& sc, const double* x, int n, const SelfContactState& st, bool& stale) {
  bool local = st.x_at_build.empty();
  if (!local) {
    const ThreadSlot t = this_thread_slot();
    const int lo = static_cast<int>(static_cast<long long>(n) * t.index / t.count);
    const int hi = static_cast<int>(static_cast<long long>(n) * (t.index + 1) / t.count);
    local = moved_past_half_skin(sc, x, st.x_at_build.data(), lo, hi);
  }
  if (local) {
#pragma omp atomic write
    stale = true;
  }
#pragma omp barrier
}

void update_pair_list(const SelfContact& sc, const double* x, int n, SelfContactState& st, int stale) {
  if (stale < 0 ? !pair_list_stale(sc, x, n, st) : stale == 0) return;
  const double cut = 2 * sc.radius + sc.skin, cut2 = cut * cut;
  // Cell grid of side `cut` over the bounding box: every pair closer than `cut` lies in the same
  // or adjacent cells. Nodes are sorted by cell key (z fastest, so the three cells of a column
  // are one key range); coordinates are clamped to 21 bits, which only merges cells far out
  // (a body 0.6 km across) and never separates neighbours.
  constexpr std::uint64_t kBits = 21, kMax = (std::uint64_t{1} << kBits) - 1;
  double lo[3] = {INFINITY, INFINITY, INFINITY};
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], x[3 * i + d]);
  auto cell_of = [&](int i, int d) -> std::uint64_t {
    const double c = std::floor((x[3 * i + d] - lo[d]) / cut);
    if (!(c > 0)) return 0;  // also NaN: the integrator reports non-finite states
    return c >= static_cast<double>(kMax) ? kMax : static_cast<std::uint64_t>(c);
  };
  auto key = [](std::uint64_t cx, std::uint64_t cy, std::uint64_t cz) {
    return (cx << (2 * kBits)) | (cy << kBits) | cz;
  };
  PairListScratch& w = st.scratch;
  w.by_cell.resize(n);
  for (int i = 0; i < n; ++i) w.by_cell[i] = {key(cell_of(i, 0), cell_of(i, 1), cell_of(i, 2)), i};
  std::sort(w.by_cell.begin(), w.by_cell.end());
  const auto cell_less = [](const std::pair<std::uint64_t, int>& e, std::uint64_t k) { return e.first < k; };
  w.fresh.clear();
  // Node i's exclusions marked once (excluded_by[j] == i) instead of a binary search per near node.
  w.excluded_by.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    const std::uint64_t cx = cell_of(i, 0), cy = cell_of(i, 1), cz = cell_of(i, 2);
    for (int q = sc.excluded_start[i]; q < sc.excluded_start[i + 1]; ++q) w.excluded_by[sc.excluded[q]] = i;
    w.near.clear();
    for (std::uint64_t ax = cx > 0 ? cx - 1 : 0; ax <= std::min(cx + 1, kMax); ++ax)
      for (std::uint64_t ay = cy > 0 ? cy - 1 : 0; ay <= std::min(cy + 1, kMax); ++ay) {
        const std::uint64_t first = key(ax, ay, cz > 0 ? cz - 1 : 0), last = key(ax, ay, std::min(cz + 1, kMax));
        for (auto it = std::lower_bound(w.by_cell.begin(), w.by_cell.end(), first, cell_less);
             it != w.by_cell.end() && it->first <= last; ++it) {
          const int j = it->second;
          if (j <= i) continue;
          const double dx = x[3 * i] - x[3 * j], dy = x[3 * i + 1] - x[3 * j + 1], dz = x[3 * i + 2] - x[3 * j + 2];
          if (dx * dx + dy * dy + dz * dz >= cut2 || w.excluded_by[j] == i) continue;
          w.near.push_back(j);
        }
      }
    // Each node sits in one cell, so no partner is found twice; sorting makes the list (i, j)-ordered.
    std::sort(w.near.begin(), w.near.end());
    for (int j : w.near) w.fresh.push_back({i, j, {}, 0});
  }
  std::vector<ContactPair>& fresh = w.fresh;
  // Carry the histories of pairs that stay on the list (both lists sorted by (i, j)).
  size_t q = 0;
  for (auto& p : fresh) {
    while (q < st.pairs.size() && (st.pairs[q].i < p.i || (st.pairs[q].i == p.i && st.pairs[q].j < p.j))) ++q;
    if (q < st.pairs.size() && st.pairs[q].i == p.i && st.pairs[q].j == p.j) {
      p.history = st.pairs[q].history;
      p.touching = st.pairs[q].touching;
    }
  }
  st.pairs.swap(fresh);
  st.x_at_build.assign(x, x + 3 * n);
  ++st.rebuilds;
}

namespace {
// The smoothed tangential law of PairFrictionSmoothing, added to f (which holds the normal part).
void smoothed_pair_friction(const SelfContact& sc, int i, int j, const double* mass, bool was_touching,
                            const double n[3], const double vr[3], const PairFrictionSmoothing& sm,
                            contact::TangentialHistory& history, double f[3]) {
  const double R_eff = 0.5 * sc.radius, m_eff = mass[i] * mass[j] / (mass[i] + mass[j]);
  // The step's cap (and the stick stiffness it goes with), independent of the iterate.
  contact::ContactForceParts parts;
  contact::TangentialHistory h0 = history;
  double scratch[3];
  const double* xs = sm.x_start;
  const double r3[3] = {xs[3 * i] - xs[3 * j], xs[3 * i + 1] - xs[3 * j + 1], xs[3 * i + 2] - xs[3 * j + 2]};
  const double r = std::sqrt(r3[0] * r3[0] + r3[1] * r3[1] + r3[2] * r3[2]);
  if (was_touching && r > 0) {
    const double n0[3] = {r3[0] / r, r3[1] / r, r3[2] / r};
    const double* vs = sm.v_start;
    const double v0[3] = {vs[3 * i] - vs[3 * j], vs[3 * i + 1] - vs[3 * j + 1], vs[3 * i + 2] - vs[3 * j + 2]};
    contact::contact_force(sc.law, std::max(2 * sc.radius - r, 1e-14), R_eff, m_eff, n0, v0, sm.dt, true, h0, scratch,
                           &parts);
  } else {
    const double rest[3] = {0, 0, 0};
    contact::contact_force(sc.law, 1e-14, R_eff, m_eff, n, rest, sm.dt, true, h0, scratch, &parts);
  }
  const double cap = parts.critical_force;
  const double k = contact::stick_stiffness(sc.law, std::max(parts.contact_radius, 1e-6));
  const double eps = std::max(sm.stick_displacement, k > 0 ? cap / k : 0.0);
  // Travel in the tangent plane: the history turned into it, plus the step's tangential motion.
  const double vn = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2];
  const double xin = history.xi[0] * n[0] + history.xi[1] * n[1] + history.xi[2] * n[2];
  double u[3];
  for (int d = 0; d < 3; ++d) u[d] = history.xi[d] - xin * n[d] + (vr[d] - vn * n[d]) * sm.dt;
  const double s = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  const double per_length = s > 1e-12 * eps ? cap * std::tanh(s / eps) / s : (eps > 0 ? cap / eps : 0.0);
  const double keep = s > 3 * eps ? 3 * eps / s : 1.0;
  for (int d = 0; d < 3; ++d) {
    f[d] -= per_length * u[d];
    history.xi[d] = u[d] * keep;
  }
}
}  // namespace

bool pair_contact_force(const SelfContact& sc, int i, int j, const double* x, const double* v, const double* mass,
                        double dt, bool setup, bool was_touching, contact::TangentialHistory& history, double f[3],
                        const PairFrictionSmoothing* smooth) {
  const double contact_d = 2 * sc.radius, R_eff = 0.5 * sc.radius;
  const double r3[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
  const double r = std::sqrt(r3[0] * r3[0] + r3[1] * r3[1] + r3[2] * r3[2]);
  const double delta = contact_d - r;
  if (r == 0 || !contact::in_contact(sc.law, delta, R_eff, was_touching)) {
    history = {};
    f[0] = f[1] = f[2] = 0;
    return false;
  }
  const double nrm[3] = {r3[0] / r, r3[1] / r, r3[2] / r};
  const double vr[3] = {v[3 * i] - v[3 * j], v[3 * i + 1] - v[3 * j + 1], v[3 * i + 2] - v[3 * j + 2]};
  const double m_eff = mass[i] * mass[j] / (mass[i] + mass[j]);
  if (!smooth) {
    contact::contact_force(sc.law, delta, R_eff, m_eff, nrm, vr, dt, setup, history, f);
    return true;
  }
  // Normal part: the law with the normal relative velocity only and no tangential history.
  const double vn = vr[0] * nrm[0] + vr[1] * nrm[1] + vr[2] * nrm[2];
  const double vnn[3] = {vn * nrm[0], vn * nrm[1], vn * nrm[2]};
  contact::TangentialHistory none;
  contact::contact_force(sc.law, delta, R_eff, m_eff, nrm, vnn, dt, false, none, f);
  smoothed_pair_friction(sc, i, j, mass, was_touching, nrm, vr, *smooth, history, f);
  return true;
}

void self_contact_forces(const SelfContact& sc, const double* x, const double* v, const double* mass, int n,
                         double dt, bool setup, SelfContactState& st, const PairFrictionSmoothing* smooth) {
  // Only the entries of nodes that touched last time are non-zero: clear those, not all 3N.
  if (st.force.size() != static_cast<size_t>(3 * n)) {
    st.force.assign(3 * n, 0.0);
  } else {
    for (int i : st.forced_nodes)
      for (int d = 0; d < 3; ++d) st.force[3 * i + d] = 0.0;
  }
  st.forced_nodes.clear();
  st.touching = 0;
  for (auto& p : st.pairs) {
    double f[3];
    p.touching = pair_contact_force(sc, p.i, p.j, x, v, mass, dt, setup, p.touching != 0, p.history, f, smooth) ? 1 : 0;
    if (!p.touching) continue;
    ++st.touching;
    for (int d = 0; d < 3; ++d) {
      st.force[3 * p.i + d] += f[d];
      st.force[3 * p.j + d] -= f[d];
    }
    st.forced_nodes.push_back(p.i);
    st.forced_nodes.push_back(p.j);
  }
}

}  // namespace metachron

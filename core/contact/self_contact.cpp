#include "core/contact/self_contact.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/model/lattice_springs.h"

namespace metachron {

bool SelfContact::excluded_pair(int i, int j) const {
  const auto b = excluded.begin() + excluded_start[i], e = excluded.begin() + excluded_start[i + 1];
  return std::binary_search(b, e, j);
}

void build_exclusions(SelfContact& sc, const LatticeSprings& springs, int hops) {
  const int n = springs.node_count();
  const auto& rs = springs.row_start();
  const auto& col = springs.col();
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

void update_pair_list(const SelfContact& sc, const double* x, int n, SelfContactState& st) {
  if (!st.x_at_build.empty()) {
    double max2 = 0;
    for (int q = 0; q < 3 * n; q += 3) {
      const double dx = x[q] - st.x_at_build[q], dy = x[q + 1] - st.x_at_build[q + 1],
                   dz = x[q + 2] - st.x_at_build[q + 2];
      max2 = std::max(max2, dx * dx + dy * dy + dz * dz);
    }
    const double half_skin = 0.5 * sc.skin;
    if (max2 < half_skin * half_skin) return;
  }
  const double cut = 2 * sc.radius + sc.skin, cut2 = cut * cut;
  // Cell grid of side `cut` over the bounding box; hash of cell coordinates.
  double lo[3] = {INFINITY, INFINITY, INFINITY};
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], x[3 * i + d]);
  auto cell_of = [&](int i, int d) { return static_cast<long>(std::floor((x[3 * i + d] - lo[d]) / cut)); };
  auto key = [](long cx, long cy, long cz) { return (cx * 73856093L) ^ (cy * 19349663L) ^ (cz * 83492791L); };
  std::unordered_map<long, std::vector<int>> cells;
  cells.reserve(n);
  for (int i = 0; i < n; ++i) cells[key(cell_of(i, 0), cell_of(i, 1), cell_of(i, 2))].push_back(i);
  std::vector<ContactPair> fresh;
  for (int i = 0; i < n; ++i) {
    const long cx = cell_of(i, 0), cy = cell_of(i, 1), cz = cell_of(i, 2);
    for (long ax = cx - 1; ax <= cx + 1; ++ax)
      for (long ay = cy - 1; ay <= cy + 1; ++ay)
        for (long az = cz - 1; az <= cz + 1; ++az) {
          auto it = cells.find(key(ax, ay, az));
          if (it == cells.end()) continue;
          for (int j : it->second) {
            if (j <= i) continue;
            // hash collisions may bring far cells: the distance test settles it
            const double dx = x[3 * i] - x[3 * j], dy = x[3 * i + 1] - x[3 * j + 1], dz = x[3 * i + 2] - x[3 * j + 2];
            if (dx * dx + dy * dy + dz * dz >= cut2 || sc.excluded_pair(i, j)) continue;
            fresh.push_back({i, j, {}, 0});
          }
        }
  }
  std::sort(fresh.begin(), fresh.end(), [](const ContactPair& a, const ContactPair& b) {
    return a.i != b.i ? a.i < b.i : a.j < b.j;
  });
  fresh.erase(std::unique(fresh.begin(), fresh.end(),
                          [](const ContactPair& a, const ContactPair& b) { return a.i == b.i && a.j == b.j; }),
              fresh.end());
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

void self_contact_forces(const SelfContact& sc, const double* x, const double* v, const double* mass, int n,
                         double dt, bool setup, SelfContactState& st) {
  st.force.assign(3 * n, 0.0);
  st.touching = 0;
  const double contact_d = 2 * sc.radius, R_eff = 0.5 * sc.radius;
  for (auto& p : st.pairs) {
    const int i = p.i, j = p.j;
    const double r3[3] = {x[3 * i] - x[3 * j], x[3 * i + 1] - x[3 * j + 1], x[3 * i + 2] - x[3 * j + 2]};
    const double r = std::sqrt(r3[0] * r3[0] + r3[1] * r3[1] + r3[2] * r3[2]);
    const double delta = contact_d - r;
    if (r == 0 || !contact::in_contact(sc.law, delta, R_eff, p.touching != 0)) {
      p.history = {};
      p.touching = 0;
      continue;
    }
    p.touching = 1;
    ++st.touching;
    const double nrm[3] = {r3[0] / r, r3[1] / r, r3[2] / r};
    const double vr[3] = {v[3 * i] - v[3 * j], v[3 * i + 1] - v[3 * j + 1], v[3 * i + 2] - v[3 * j + 2]};
    const double m_eff = mass[i] * mass[j] / (mass[i] + mass[j]);
    double f[3];
    contact::contact_force(sc.law, delta, R_eff, m_eff, nrm, vr, dt, setup, p.history, f);
    for (int d = 0; d < 3; ++d) {
      st.force[3 * i + d] += f[d];
      st.force[3 * j + d] -= f[d];
    }
  }
}

}  // namespace metachron

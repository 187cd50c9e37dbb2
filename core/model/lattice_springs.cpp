#include "core/model/lattice_springs.h"
#include "core/util/errors.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/mesh/hex8.h"

namespace metachron {

std::vector<SpringPair> derive_springs(const HexMesh& mesh, const std::vector<double>& element_mu) {
  std::vector<SpringPair> raw;
  raw.reserve(mesh.elements.size() * 28);
  for (int e = 0; e < mesh.element_count(); ++e) {
    const Hex& h = mesh.elements[e];
    hex8::Nodes xs;
    for (int a = 0; a < 8; ++a) xs[a] = mesh.nodes[h[a]];
    const auto gi = hex8::gauss_integrals(xs);
    for (int a = 0; a < 8; ++a)
      for (int b = a + 1; b < 8; ++b) {
        const double k = -0.5 * element_mu[e] * gi.laplacian[a][b];
        const int i = std::min(h[a], h[b]), j = std::max(h[a], h[b]);
        raw.push_back({i, j, k});
      }
  }
  std::sort(raw.begin(), raw.end(), [](const SpringPair& p, const SpringPair& q) {
    return p.i != q.i ? p.i < q.i : p.j < q.j;
  });
  std::vector<SpringPair> merged;
  merged.reserve(raw.size() / 2);
  for (const auto& p : raw) {
    if (!merged.empty() && merged.back().i == p.i && merged.back().j == p.j)
      merged.back().k += p.k;
    else
      merged.push_back(p);
  }
  return merged;
}

Clustering cluster_uniquetol(const std::vector<double>& values, double tol_rel) {
  Clustering c;
  c.cluster_of.assign(values.size(), -1);
  if (values.empty()) return c;
  double maxabs = 0;
  for (double v : values) maxabs = std::max(maxabs, std::abs(v));
  const double tol = tol_rel * maxabs;
  std::vector<int> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return values[a] < values[b]; });
  double opener = 0;
  for (int idx : order) {
    if (c.representatives.empty() || values[idx] - opener > tol) {
      opener = values[idx];
      c.representatives.push_back(opener);
    }
    c.cluster_of[idx] = static_cast<int>(c.representatives.size()) - 1;
  }
  return c;
}

LatticeSprings::LatticeSprings(int n, const std::vector<SpringPair>& pairs) {
  std::vector<int> count(n + 1, 0);
  for (const auto& p : pairs) {
    if (p.i < 0 || p.j < 0 || p.i >= n || p.j >= n || p.i == p.j)
      throw ModelError("spring between invalid nodes " + std::to_string(p.i + 1) + " and " +
                                  std::to_string(p.j + 1));
    ++count[p.i + 1];
    ++count[p.j + 1];
  }
  row_start_.assign(n + 1, 0);
  for (int a = 0; a < n; ++a) row_start_[a + 1] = row_start_[a] + count[a + 1];
  col_.assign(row_start_[n], 0);
  w_.assign(row_start_[n], 0.0);
  std::vector<int> fill(row_start_.begin(), row_start_.end() - 1);
  for (const auto& p : pairs) {
    col_[fill[p.i]] = p.j; w_[fill[p.i]++] = 2.0 * p.k;
    col_[fill[p.j]] = p.i; w_[fill[p.j]++] = 2.0 * p.k;
  }
  // Sort each row by column for locality.
  for (int a = 0; a < n; ++a) {
    const int b = row_start_[a], e = row_start_[a + 1];
    std::vector<std::pair<int, double>> row;
    for (int q = b; q < e; ++q) row.emplace_back(col_[q], w_[q]);
    std::sort(row.begin(), row.end());
    for (int q = b; q < e; ++q) { col_[q] = row[q - b].first; w_[q] = row[q - b].second; }
  }
}

void LatticeSprings::add_forces(const double* x, double* f, int threads) const {
  const int n = node_count();
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1)
  for (int a = 0; a < n; ++a) store_xyz(f + 3 * a, load_xyz(f + 3 * a) + accumulate(a, x));
}

double LatticeSprings::energy(const double* x) const {
  double e = 0;
  for (int a = 0; a < node_count(); ++a)
    for (int q = row_start_[a]; q < row_start_[a + 1]; ++q) {
      const int b = col_[q];
      if (b <= a) continue;
      const double dx = x[3 * a] - x[3 * b], dy = x[3 * a + 1] - x[3 * b + 1],
                   dz = x[3 * a + 2] - x[3 * b + 2];
      e += 0.5 * w_[q] * (dx * dx + dy * dy + dz * dz);
    }
  return e;
}

}  // namespace metachron

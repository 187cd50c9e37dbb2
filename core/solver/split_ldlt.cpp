#include "core/solver/split_ldlt.h"

#include <algorithm>
#include <cstdlib>

namespace metachron {

std::vector<std::uint8_t> bisect_nodes(const std::vector<Vec3>& position,
                                       const std::vector<int>& nbr_start, const std::vector<int>& nbr) {
  const int n = static_cast<int>(position.size());
  std::vector<std::uint8_t> part(n, 0);
  int best_axis = -1, best_sep = n / 10 + 1;  // a separator must stay under 10 % of the nodes
  double best_cut = 0;
  int best_imbalance = n + 1;
  for (int axis = 0; axis < 3; ++axis) {
    // Distinct coordinates along the axis (to 1e-9 mm); the cut before distinct value t puts the
    // nodes below it in half 0. Node a is in the separator for the cuts in (a, its farthest
    // neighbour along the axis]: a difference array over t counts them for every cut at once.
    std::vector<double> xs(n);
    for (int a = 0; a < n; ++a) xs[a] = position[a][axis];
    std::sort(xs.begin(), xs.end());
    std::vector<double> distinct;
    for (double v : xs)
      if (distinct.empty() || v > distinct.back() + 1e-9) distinct.push_back(v);
    const int m = static_cast<int>(distinct.size());
    if (m < 3) continue;
    auto rank = [&](double v) {
      return static_cast<int>(std::upper_bound(distinct.begin(), distinct.end(), v + 1e-9) - distinct.begin()) - 1;
    };
    std::vector<int> sep(m + 1, 0), below(m + 1, 0);
    for (int a = 0; a < n; ++a) {
      const int ra = rank(position[a][axis]);
      double hi = position[a][axis];
      for (int q = nbr_start[a]; q < nbr_start[a + 1]; ++q) hi = std::max(hi, position[nbr[q]][axis]);
      const int rh = rank(hi);
      if (rh > ra) ++sep[ra + 1], --sep[rh + 1];
      ++below[ra + 1];
    }
    for (int t = 1; t <= m; ++t) sep[t] += sep[t - 1], below[t] += below[t - 1];
    for (int t = 1; t < m; ++t) {  // cut before distinct[t]: below[t] nodes under it
      const int s = sep[t], h0 = below[t] - s, h1 = n - below[t];
      if (h0 < 0.4 * (n - s) || h1 < 0.4 * (n - s)) continue;
      // The fewest separator nodes; among equal ones (the gaps between cilia) the most even halves.
      const int imbalance = std::abs(h0 - h1);
      if (s < best_sep || (s == best_sep && imbalance < best_imbalance))
        best_sep = s, best_imbalance = imbalance, best_axis = axis, best_cut = distinct[t] - 1e-9;
    }
  }
  if (best_axis < 0) return part;
  for (int a = 0; a < n; ++a) {
    if (position[a][best_axis] >= best_cut) {
      part[a] = 1;
      continue;
    }
    for (int q = nbr_start[a]; q < nbr_start[a + 1]; ++q)
      if (position[nbr[q]][best_axis] >= best_cut) part[a] = 2;
  }
  return part;
}

}  // namespace metachron

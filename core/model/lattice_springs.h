#pragma once
// Zero-rest-length lattice springs: the isochoric neo-Hookean part (mu/2)(I1 - 3) of each hex,
// represented exactly by pair springs k_ab = -(mu/2) L_ab (docs/model.md §4.2; LAMMPS convention
// E = K r^2, so the force on a is -2K (x_a - x_b)).
//
// Because every spring has rest length zero, the spring force is linear in the positions:
// f_a = sum_b w_ab (x_b - x_a) with w_ab = 2 K_ab. It is stored as a symmetric CSR adjacency
// (both directions), so a force evaluation is a row-parallel sparse product with no scatter,
// deterministic for any thread count.
#include <vector>

#include "core/mesh/hex_mesh.h"
#include "core/util/simd.h"

namespace metachron {

struct SpringPair {
  int i, j;    // 0-based, i < j
  double k;    // K of E = K r^2 (LAMMPS bond_style harmonic, r0 = 0)
};

// Exact per-pair coefficients from 2x2x2-Gauss integrals, summed over the elements sharing the
// pair; pairs sorted by (i, j). One entry per node pair that shares at least one element.
std::vector<SpringPair> derive_springs(const HexMesh& mesh, const std::vector<double>& element_mu);

// Matlab uniquetol(k, tol_rel) as the reference used it (docs/model.md §4.4): tolerance
// tol_rel * max|k|; sorted ascending, each cluster is opened by its smallest value and holds
// every value within tolerance of that opener; the representative is the opener.
// Returns the representatives (ascending) and each input's 0-based cluster index.
struct Clustering {
  std::vector<double> representatives;
  std::vector<int> cluster_of;
};
Clustering cluster_uniquetol(const std::vector<double>& values, double tol_rel);

class LatticeSprings {
 public:
  LatticeSprings() = default;
  LatticeSprings(int node_count, const std::vector<SpringPair>& pairs);

  // f += spring forces at positions x (3N interleaved). Rows split over `threads`.
  void add_forces(const double* x, double* f, int threads) const;
  // Spring force on one node, the row kernel of the fused force pass: sum_b w (x_b - x_a) over
  // its ~26 neighbours, a node's three components in one SIMD value (core/util/simd.h), in two
  // interleaved partial sums: each one's chain of dependent additions is half as long, which is
  // what bounds this loop.
  [[gnu::always_inline]] Xyz accumulate(int a, const double* x) const {
    const Xyz xa = load_xyz(x + 3 * a);
    Xyz s0 = {0, 0, 0, 0}, s1 = {0, 0, 0, 0};
    const int end = row_start_[a + 1];
    int q = row_start_[a];
    for (; q + 1 < end; q += 2) {
      s0 += w_[q] * (load_xyz(x + 3 * col_[q]) - xa);
      s1 += w_[q + 1] * (load_xyz(x + 3 * col_[q + 1]) - xa);
    }
    if (q < end) s0 += w_[q] * (load_xyz(x + 3 * col_[q]) - xa);
    return s0 + s1;
  }
  // Elastic energy sum K |x_i - x_j|^2.
  double energy(const double* x) const;

  int node_count() const { return static_cast<int>(row_start_.size()) - 1; }
  int pair_count() const { return static_cast<int>(col_.size()) / 2; }
  const std::vector<int>& row_start() const { return row_start_; }
  const std::vector<int>& col() const { return col_; }
  const std::vector<double>& weight() const { return w_; }  // 2K per directed entry

 private:
  std::vector<int> row_start_{0};
  std::vector<int> col_;
  std::vector<double> w_;
};

}  // namespace metachron

#pragma once
// Sparse tangent stiffness of the lattice for the implicit solver: the springs' constant part,
// a mass-proportional diagonal, the volume term's exact Hessian, per-node 3x3 blocks (floor
// contact), and identity rows for constrained degrees of freedom. The pattern (node pairs that
// share an element, as 3x3 blocks) is built once per model, so the symbolic factorization can
// be reused for every assembly.
#include <cstdint>
#include <vector>

#include <Eigen/SparseCore>

#include "core/model/model.h"

namespace metachron {

class TangentMatrix {
 public:
  explicit TangentMatrix(const Model& model);

  // J = mass_coeff * M + K_springs + K_volume(x) + K_field(x, time) + blocks; constrained dofs get
  // identity rows. node_blocks: 9 doubles per node (row-major 3x3, added to the diagonal block),
  // or null. K_field: the non-uniform field's stiffness at `time` (ms), when the model has sources.
  void assemble(const Model& model, const double* x, double mass_coeff, const double* node_blocks,
                int threads, double time = 0);
  const Eigen::SparseMatrix<double>& matrix() const { return J_; }
  // out = J v (J is symmetric), split over threads with the same result for any count.
  void multiply(const double* v, double* out, int threads) const;
  // The assembled 3x3 diagonal block of node i (row-major), as last assembled.
  void diagonal_block(int i, double out[9]) const { block(i, i, out); }
  // The assembled 3x3 block (rows of node a, columns of node b); a and b must share an element.
  void block(int a, int b, double out[9]) const;
  // Nodes that share an element with node b, itself included, sorted.
  const int* neighbours_begin(int b) const { return nbr_.data() + nbr_start_[b]; }
  const int* neighbours_end(int b) const { return nbr_.data() + nbr_start_[b + 1]; }
  // Per dof: the half (0, 1) or separator (2) of a cut through the body (bisect_nodes on the
  // reference positions), for the split factorization; all 0 when the body has no small cut.
  std::vector<std::uint8_t> dof_parts(const Model& model) const;
  // Whether dof q (3 * node + axis) is held fixed (clamped node or axis lock).
  bool fixed(int q) const { return fixed_[q] != 0; }

 private:
  int index(int a, int b, int i, int j) const;  // value index of (3a+i, 3b+j)
  void add_element_columns(const Hex& nodes, int e, const double* He, int b0, int b1, double* val) const;
  std::vector<long long> column_work_;    // running assembly work per node column
  Eigen::SparseMatrix<double> J_;
  std::vector<int> nbr_start_, nbr_;      // per node, sorted neighbours incl. itself
  std::vector<double> spring_values_;     // constant part, same layout as J_'s values
  std::vector<int> element_base_;         // per element, 64 (a, b) block bases
  std::vector<int> fixed_value_index_;    // values to zero for fixed dofs
  std::vector<int> fixed_diag_index_;     // their diagonal entries (set to 1)
  std::vector<std::uint8_t> fixed_;
  std::vector<double> scratch_;           // element Hessians of one batch
};

}  // namespace metachron

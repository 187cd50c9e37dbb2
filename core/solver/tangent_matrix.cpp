#include "core/solver/tangent_matrix.h"

#include <algorithm>
#include <cmath>

#include "core/mesh/hex8.h"
#include "core/mesh/hex8_hessian.h"
#include "core/solver/split_ldlt.h"
#include "core/util/threads.h"

namespace metachron {

TangentMatrix::TangentMatrix(const Model& m) {
  const int n = m.node_count;
  const auto& rs = m.springs.row_start();
  const auto& col = m.springs.col();
  // Neighbours: spring partners (every pair sharing an element is a spring) plus the node.
  nbr_start_.assign(n + 1, 0);
  for (int a = 0; a < n; ++a) {
    std::vector<int> row(col.begin() + rs[a], col.begin() + rs[a + 1]);
    row.push_back(a);
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    nbr_.insert(nbr_.end(), row.begin(), row.end());
    nbr_start_[a + 1] = static_cast<int>(nbr_.size());
  }
  // Column-major, full symmetric storage; column 3b+j holds rows 3a+i for a in nbr(b).
  const int n3 = 3 * n;
  J_.resize(n3, n3);
  std::vector<int> outer(n3 + 1, 0);
  for (int b = 0; b < n; ++b) {
    const int deg = nbr_start_[b + 1] - nbr_start_[b];
    for (int j = 0; j < 3; ++j) outer[3 * b + j + 1] = outer[3 * b + j] + 3 * deg;
  }
  const int nnz = outer[n3];
  J_.resizeNonZeros(nnz);
  std::copy(outer.begin(), outer.end(), J_.outerIndexPtr());
  int* inner = J_.innerIndexPtr();
  for (int b = 0; b < n; ++b)
    for (int j = 0; j < 3; ++j) {
      int q = outer[3 * b + j];
      for (int k = nbr_start_[b]; k < nbr_start_[b + 1]; ++k)
        for (int i = 0; i < 3; ++i) inner[q++] = 3 * nbr_[k] + i;
    }
  // Springs: f_a = sum_b w_ab (x_b - x_a)  ->  K_aa = sum_b w_ab I, K_ab = -w_ab I.
  spring_values_.assign(nnz, 0.0);
  const auto& w = m.springs.weight();
  for (int a = 0; a < n; ++a)
    for (int q = rs[a]; q < rs[a + 1]; ++q) {
      const int b = col[q];
      for (int d = 0; d < 3; ++d) {
        spring_values_[index(a, b, d, d)] -= w[q];
        spring_values_[index(a, a, d, d)] += w[q];
      }
    }
  const auto& els = m.volume.elements();
  element_base_.resize(64 * els.size());
  for (size_t e = 0; e < els.size(); ++e)
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b) element_base_[64 * e + 8 * a + b] = index(els[e].nodes[a], els[e].nodes[b], 0, 0);
  // Assembly work per node column (its share of the copy and of the element scatter), so that
  // the threads' column ranges take equal time.
  column_work_.assign(n + 1, 0);
  for (int b = 0; b < n; ++b) column_work_[b + 1] = 9LL * (nbr_start_[b + 1] - nbr_start_[b]);
  for (const auto& el : els)
    for (int b = 0; b < 8; ++b) column_work_[el.nodes[b] + 1] += 8 * 9 * 4;  // 8 blocks, ~4x a copy each
  for (int b = 0; b < n; ++b) column_work_[b + 1] += column_work_[b];
  fixed_.assign(n3, 0);
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d)
      if (m.lock_mask[i] & (1u << d)) fixed_[3 * i + d] = 1;
  for (int b = 0; b < n; ++b)
    for (int j = 0; j < 3; ++j)
      for (int k = nbr_start_[b]; k < nbr_start_[b + 1]; ++k)
        for (int i = 0; i < 3; ++i) {
          const int r = 3 * nbr_[k] + i, c = 3 * b + j;
          if (!fixed_[r] && !fixed_[c]) continue;
          (r == c ? fixed_diag_index_ : fixed_value_index_).push_back(index(nbr_[k], b, i, j));
        }
}

std::vector<std::uint8_t> TangentMatrix::dof_parts(const Model& m) const {
  const std::vector<std::uint8_t> node = bisect_nodes(m.reference, nbr_start_, nbr_);
  std::vector<std::uint8_t> dof(3 * node.size());
  for (std::size_t i = 0; i < dof.size(); ++i) dof[i] = node[i / 3];
  return dof;
}

void TangentMatrix::multiply(const double* v, double* out, int threads) const {
  // J is symmetric with full storage: out_q = (column q) . v, a gather per column, so the
  // columns split between threads with no shared writes and a fixed summation order.
  const int n3 = static_cast<int>(J_.cols());
  const int* outer = J_.outerIndexPtr();
  const int* inner = J_.innerIndexPtr();
  const double* val = J_.valuePtr();
  const int nt = std::max(1, threads);
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    // Column ranges of equal nonzero counts (outer is the running count).
    const ThreadSlot me = this_thread_slot();
    const int q1 = balanced_split(outer, n3, me.index + 1, me.count);
    for (int q = balanced_split(outer, n3, me.index, me.count); q < q1; ++q) {
      double sum = 0;
      for (int p = outer[q]; p < outer[q + 1]; ++p) sum += val[p] * v[inner[p]];
      out[q] = sum;
    }
  }
}

int TangentMatrix::index(int a, int b, int i, int j) const {
  const auto first = nbr_.begin() + nbr_start_[b], last = nbr_.begin() + nbr_start_[b + 1];
  const int rank = static_cast<int>(std::lower_bound(first, last, a) - first);
  const int deg = nbr_start_[b + 1] - nbr_start_[b];
  return J_.outerIndexPtr()[3 * b] + j * 3 * deg + 3 * rank + i;
}

void TangentMatrix::block(int a, int b, double out[9]) const {
  const double* val = J_.valuePtr();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = val[index(a, b, r, c)];
}

// Element e's 24x24 block He added into the columns of its nodes in [b0, b1): one thread's share.
void TangentMatrix::add_element_columns(const Hex& nodes, int e, const double* He, int b0, int b1,
                                        double* val) const {
  for (int b = 0; b < 8; ++b) {
    const int nb = nodes[b];
    if (nb < b0 || nb >= b1) continue;
    const int stride = 3 * (nbr_start_[nb + 1] - nbr_start_[nb]);
    for (int a = 0; a < 8; ++a) {
      const int base = element_base_[64 * e + 8 * a + b];
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) val[base + j * stride + i] += He[24 * (3 * a + i) + 3 * b + j];
    }
  }
}

void TangentMatrix::assemble(const Model& m, const double* x, double mass_coeff, const double* node_blocks,
                             int threads, double time) {
  double* val = J_.valuePtr();
  const auto& els = m.volume.elements();
  const int ne = static_cast<int>(els.size());
  // Volume term: W = v0 [-mu ln J + lambda/2 ln^2 J], J = V/v0:
  // d2W/dx2 = (lambda + mu - lambda ln J)/(J^2 v0) g g^T + ((lambda ln J - mu)/J) d2V/dx2.
  // Element Hessians are computed in parallel in batches; then each thread adds them into its own
  // range of columns (nodes), visiting the elements in order: every entry is summed in the same
  // order for any thread count (the same matrix to the bit), and no two threads write one entry.
  const int batch = 256;
  scratch_.resize(static_cast<size_t>(batch) * 24 * 24);
  std::vector<double>& H = scratch_;
  const int nt = std::max(1, threads);
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    // Columns of nodes [b0, b1): springs' constant part, then the mass diagonal and node blocks.
    const ThreadSlot me = this_thread_slot();
    const int n = static_cast<int>(column_work_.size()) - 1;
    const int b0 = balanced_split(column_work_.data(), n, me.index, me.count);
    const int b1 = balanced_split(column_work_.data(), n, me.index + 1, me.count);
    const int* outer = J_.outerIndexPtr();
    std::copy(spring_values_.begin() + outer[3 * b0], spring_values_.begin() + outer[3 * b1], val + outer[3 * b0]);
    for (int i = b0; i < b1; ++i) {
      const double mc = mass_coeff * m.mass[i];
      for (int d = 0; d < 3; ++d) val[index(i, i, d, d)] += mc;
      if (node_blocks)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) val[index(i, i, r, c)] += node_blocks[9 * i + 3 * r + c];
    }
    for (int e0 = 0; e0 < ne; e0 += batch) {
      const int e1 = std::min(ne, e0 + batch);
#pragma omp for schedule(static)
      for (int e = e0; e < e1; ++e) {
        const auto& el = els[e];
        double xe[24], g[24];
        for (int a = 0; a < 8; ++a)
          for (int d = 0; d < 3; ++d) xe[3 * a + d] = x[3 * el.nodes[a] + d];
        double* He = H.data() + static_cast<size_t>(e - e0) * 576;
        const double V = hex8::volume_gradient_flat(xe, g);
        hex8::volume_hessian_flat(xe, He);
        const double J = V / el.v0, lj = std::log(std::max(J, 1e-12));
        const double cg = (el.lame_lambda + el.shear_modulus - el.lame_lambda * lj) / (J * J * el.v0);
        const double ch = (el.lame_lambda * lj - el.shear_modulus) / J;
        for (int r = 0; r < 24; ++r)
          for (int c = 0; c < 24; ++c) He[24 * r + c] = cg * g[r] * g[c] + ch * He[24 * r + c];
      }  // implicit barrier: the batch's Hessians are ready
      for (int e = e0; e < e1; ++e) {
        add_element_columns(els[e].nodes, e, H.data() + static_cast<size_t>(e - e0) * 576, b0, b1, val);
      }
#pragma omp barrier
    }
    // The non-uniform field's stiffness (core/field/field_load.h), the same way: slot batches
    // computed in parallel, then each thread adds its own columns in slot order.
    const int nk = m.field_load.element_count();
    const FieldSnapshot field = nk > 0 ? m.sources.at(time) : FieldSnapshot{};
    for (int k0 = 0; k0 < nk; k0 += batch) {
      const int k1 = std::min(nk, k0 + batch);
#pragma omp for schedule(static)
      for (int k = k0; k < k1; ++k)
        m.field_load.element_stiffness(k, field, x, H.data() + static_cast<size_t>(k - k0) * 576);
      for (int k = k0; k < k1; ++k) {
        const int e = m.field_load.element(k);
        add_element_columns(els[e].nodes, e, H.data() + static_cast<size_t>(k - k0) * 576, b0, b1, val);
      }
#pragma omp barrier
    }
  }
  for (int q : fixed_value_index_) val[q] = 0.0;
  for (int q : fixed_diag_index_) val[q] = 1.0;
}

}  // namespace metachron

#pragma once
// Sparse LDL^T (up-looking, as T. Davis's LDL) whose elimination splits into two independent
// halves and a separator, so that two threads share the factorization and the triangular
// solves.
//
// Why: the implicit solver spends ~70 % of a field cycle factorizing its tangent and applying
// the factorization (GMRES preconditioner), and Eigen's SimplicialLDLT is serial. The body is a
// row of cilia on a substrate: cutting the substrate between two middle cilia leaves a plane of
// nodes (the separator) whose removal disconnects the two halves. Ordered [half 0 | half 1 |
// separator] (AMD inside each), L has no entry coupling the halves, so the rows of each half are
// eliminated independently; only the separator's rows, a small dense-ish corner, wait for both.
// The forward solve gathers each half's updates of the separator in a per-half buffer; the
// backward solve does the separator first, then both halves at once.
// With one part (no separator found, or a small test matrix) it is a plain serial LDL^T.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>

#include "core/util/vec3.h"

namespace metachron {

template <class Scalar>
class SplitLDLT {
 public:
  // part[q] of each column: 0 or 1 (the halves), 2 (separator); empty = one part. A must be
  // compressed, its pattern symmetric (full storage); its values are not read.
  void analyze(const Eigen::SparseMatrix<double>& A, const std::vector<std::uint8_t>& part);
  // Numeric factorization of A (the analysed pattern); false on a zero or non-finite pivot.
  bool factorize(const Eigen::SparseMatrix<double>& A, int threads);
  // x = A^-1 b with the last factorization (b and x may not alias).
  void solve(const double* b, double* x, int threads) const;
  bool analysed() const { return analysed_; }
  std::int64_t factor_nonzeros() const { return Lp_.empty() ? 0 : Lp_.back(); }
  int separator_size() const { return n_ - sep_; }

 private:
  void eliminate_rows(int first, int last, std::vector<Scalar>& Y, std::vector<int>& pattern,
                      std::vector<int>& flag, bool& ok);
  int n_ = 0;
  bool analysed_ = false;
  int range_[3] = {0, 0, 0};  // half h owns new columns [range_[h], range_[h+1]); separator [sep_, n_)
  int sep_ = 0;
  std::vector<int> order_;           // new column -> original column
  std::vector<int> Cp_, Ci_, Cmap_;  // upper triangle of P A P^T by columns; Cmap_: A's value index
  std::vector<int> parent_, Lp_, Lnz_, Lhalf_;  // etree, column starts, counts; Lhalf_: end of half rows
  std::vector<int> Li_;
  std::vector<Scalar> Lx_, D_, Cx_;
  // Per-thread workspaces (two halves), and the solve's buffers.
  std::vector<Scalar> Y_[2];
  std::vector<int> pattern_[2], flag_[2];
  mutable std::vector<Scalar> y_, sepbuf_[2];
};

// Splits a mesh's nodes into two halves and a separator by the plane (normal to x, y or z)
// with the fewest separator nodes among the cuts that leave each half at least 40 % of the
// rest (the most even one among equals); every node of the first half with a neighbour across the cut goes to the separator.
// Returns part per node (0, 1, 2), or all 0 when no cut keeps the separator under 10 % of the
// nodes. nbr_start/nbr: each node's neighbours (CSR).
std::vector<std::uint8_t> bisect_nodes(const std::vector<Vec3>& position,
                                       const std::vector<int>& nbr_start, const std::vector<int>& nbr);

// ---- implementation ----

template <class Scalar>
void SplitLDLT<Scalar>::analyze(const Eigen::SparseMatrix<double>& A, const std::vector<std::uint8_t>& part) {
  const int n = static_cast<int>(A.rows());
  n_ = n;
  analysed_ = true;
  // New order: each part's columns by AMD on its own block (the whole matrix when there is no
  // separator: then the parts are not known to be uncoupled).
  int count[3] = {0, 0, 0};
  for (int q = 0; q < n && !part.empty(); ++q) ++count[std::min<int>(part[q], 2)];
  const bool split = count[2] > 0;
  order_.clear();
  for (int p = 0; p < (split ? 3 : 1); ++p) {
    std::vector<int> cols;
    for (int q = 0; q < n; ++q)
      if (!split || part[q] == p) cols.push_back(q);
    if (cols.empty()) continue;
    std::vector<int> local(n, -1);
    for (int k = 0; k < static_cast<int>(cols.size()); ++k) local[cols[k]] = k;
    std::vector<Eigen::Triplet<double>> t;
    for (int k = 0; k < static_cast<int>(cols.size()); ++k)
      for (Eigen::SparseMatrix<double>::InnerIterator it(A, cols[k]); it; ++it)
        if (local[it.row()] >= 0) t.emplace_back(static_cast<int>(local[it.row()]), k, 1.0);
    Eigen::SparseMatrix<double> sub(static_cast<int>(cols.size()), static_cast<int>(cols.size()));
    sub.setFromTriplets(t.begin(), t.end());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> perm;
    Eigen::AMDOrdering<int>()(sub, perm);  // perm.indices()[new] = old (Eigen's P^-1)
    for (int k = 0; k < static_cast<int>(cols.size()); ++k) order_.push_back(cols[perm.indices()[k]]);
  }
  range_[0] = 0;
  range_[1] = split ? count[0] : n;
  range_[2] = sep_ = split ? count[0] + count[1] : n;
  std::vector<int> inv(n);
  for (int k = 0; k < n; ++k) inv[order_[k]] = k;
  // Upper triangle of C = P A P^T by columns (row indices <= column), with A's value index.
  Cp_.assign(n + 1, 0);
  Ci_.clear(), Cmap_.clear();
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  for (int k = 0; k < n; ++k) {
    const int c = order_[k];
    for (int q = outer[c]; q < outer[c + 1]; ++q) {
      const int r = inv[inner[q]];
      if (r <= k) Ci_.push_back(r), Cmap_.push_back(q);
    }
    Cp_[k + 1] = static_cast<int>(Ci_.size());
  }
  Cx_.assign(Ci_.size(), Scalar(0));
  // Symbolic: elimination tree and column counts (Davis's ldl_symbolic); Lhalf_ records where
  // each half column's separator rows begin (rows arrive in increasing order).
  parent_.assign(n, -1);
  Lnz_.assign(n, 0);
  std::vector<int> flag(n, -1);
  Lhalf_.assign(n, 0);
  for (int k = 0; k < n; ++k) {
    if (k == sep_)
      for (int j = 0; j < sep_; ++j) Lhalf_[j] = Lnz_[j];
    flag[k] = k;
    for (int p = Cp_[k]; p < Cp_[k + 1]; ++p)
      for (int i = Ci_[p]; flag[i] != k; i = parent_[i]) {
        if (parent_[i] == -1) parent_[i] = k;
        ++Lnz_[i];
        flag[i] = k;
      }
  }
  if (sep_ == n)
    for (int j = 0; j < n; ++j) Lhalf_[j] = Lnz_[j];
  Lp_.assign(n + 1, 0);
  for (int k = 0; k < n; ++k) Lp_[k + 1] = Lp_[k] + Lnz_[k];
  for (int j = 0; j < n; ++j) Lhalf_[j] += Lp_[j];
  Li_.assign(Lp_[n], 0);
  Lx_.assign(Lp_[n], Scalar(0));
  D_.assign(n, Scalar(0));
  for (int h = 0; h < 2; ++h) {
    Y_[h].assign(n, Scalar(0));
    pattern_[h].assign(n, 0);
    flag_[h].assign(n, -1);
    sepbuf_[h].assign(n - sep_, Scalar(0));
  }
  y_.assign(n, Scalar(0));
}

template <class Scalar>
void SplitLDLT<Scalar>::eliminate_rows(int first, int last, std::vector<Scalar>& Y, std::vector<int>& pattern,
                                       std::vector<int>& flag, bool& ok) {
  const int n = n_;
  for (int k = first; k < last; ++k) {
    // Row k's pattern: the etree reach of A(0:k, k), topologically ordered.
    int top = n;
    flag[k] = k;
    Lnz_[k] = 0;
    for (int p = Cp_[k]; p < Cp_[k + 1]; ++p) {
      int i = Ci_[p];
      Y[i] += Cx_[p];
      int len = 0;
      for (; flag[i] != k; i = parent_[i]) {
        pattern[len++] = i;
        flag[i] = k;
      }
      while (len > 0) pattern[--top] = pattern[--len];
    }
    Scalar d = Y[k];
    Y[k] = 0;
    for (; top < n; ++top) {
      const int i = pattern[top];
      const Scalar yi = Y[i];
      Y[i] = 0;
      const int end = Lp_[i] + Lnz_[i];
      for (int p = Lp_[i]; p < end; ++p) Y[Li_[p]] -= Lx_[p] * yi;
      const Scalar l = yi / D_[i];
      d -= l * yi;
      Li_[end] = k;
      Lx_[end] = l;
      ++Lnz_[i];
    }
    D_[k] = d;
    if (!(d != 0) || !std::isfinite(static_cast<double>(d))) ok = false;
  }
}

template <class Scalar>
bool SplitLDLT<Scalar>::factorize(const Eigen::SparseMatrix<double>& A, int threads) {
  const double* v = A.valuePtr();
  for (std::size_t p = 0; p < Cmap_.size(); ++p) Cx_[p] = static_cast<Scalar>(v[Cmap_[p]]);
  bool ok[2] = {true, true};
  const bool split = range_[1] > range_[0] && range_[2] > range_[1];
#pragma omp parallel for num_threads(2) schedule(static, 1) if (split && threads > 1)
  for (int h = 0; h < 2; ++h) eliminate_rows(range_[h], range_[h + 1], Y_[h], pattern_[h], flag_[h], ok[h]);
  eliminate_rows(sep_, n_, Y_[0], pattern_[0], flag_[0], ok[0]);
  return ok[0] && ok[1];
}

template <class Scalar>
void SplitLDLT<Scalar>::solve(const double* b, double* x, int threads) const {
  const int n = n_;
  std::vector<Scalar>& y = y_;
  for (int k = 0; k < n; ++k) y[k] = static_cast<Scalar>(b[order_[k]]);
  const bool split = range_[1] > range_[0] && range_[2] > range_[1];
  // Forward L y = b: each half's columns update its own rows in place and the separator's
  // rows in its buffer.
#pragma omp parallel for num_threads(2) schedule(static, 1) if (split && threads > 1)
  for (int h = 0; h < 2; ++h) {
    std::vector<Scalar>& buf = sepbuf_[h];
    std::fill(buf.begin(), buf.end(), Scalar(0));
    for (int j = range_[h]; j < range_[h + 1]; ++j) {
      const Scalar yj = y[j];
      if (yj == Scalar(0)) continue;
      for (int p = Lp_[j]; p < Lhalf_[j]; ++p) y[Li_[p]] -= Lx_[p] * yj;
      for (int p = Lhalf_[j]; p < Lp_[j + 1]; ++p) buf[Li_[p] - sep_] -= Lx_[p] * yj;
    }
  }
  for (int s = 0; s < n - sep_; ++s) y[sep_ + s] += sepbuf_[0][s] + sepbuf_[1][s];
  for (int j = sep_; j < n; ++j) {
    const Scalar yj = y[j];
    for (int p = Lp_[j]; p < Lp_[j + 1]; ++p) y[Li_[p]] -= Lx_[p] * yj;
  }
  for (int k = 0; k < n; ++k) y[k] /= D_[k];
  // Backward L^T x = y: separator first, then the halves (they only read the separator).
  for (int j = n - 1; j >= sep_; --j) {
    Scalar s = y[j];
    for (int p = Lp_[j]; p < Lp_[j + 1]; ++p) s -= Lx_[p] * y[Li_[p]];
    y[j] = s;
  }
#pragma omp parallel for num_threads(2) schedule(static, 1) if (split && threads > 1)
  for (int h = 0; h < 2; ++h)
    for (int j = range_[h + 1] - 1; j >= range_[h]; --j) {
      Scalar s = y[j];
      for (int p = Lp_[j]; p < Lp_[j + 1]; ++p) s -= Lx_[p] * y[Li_[p]];
      y[j] = s;
    }
  for (int k = 0; k < n; ++k) x[order_[k]] = static_cast<double>(y[k]);
}

}  // namespace metachron

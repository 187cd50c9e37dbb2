#pragma once
// The implicit solver's kept factorization of the tangent (LDL^T, split into two halves and a
// separator that two threads eliminate at once: split_ldlt.h; symbolic analysis once per job),
// in double or single precision.
//
// Why single precision: the factorization serves as the preconditioner of GMRES, which needs
// only a rough inverse (its target is 1e-2), and each Krylov vector costs one forward and one
// backward triangular solve, which stream the factor from memory: in float the factor is half
// the bytes and the solves 1.4-2x faster (bench/tangent_factor; docs/solvers.md). The solve's rounding error
// (~1e-3 relative on these tangents) is far below what GMRES corrects anyway, and the Newton
// residual is always evaluated in double.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "core/solver/split_ldlt.h"

namespace metachron {

class TangentFactor {
 public:
  // dof_part: per row of the tangent, 0/1 (halves) or 2 (separator), as from bisect_nodes; empty
  // = no split. threads > 1 lets the halves run at once (the same arithmetic either way).
  explicit TangentFactor(bool single_precision, std::vector<std::uint8_t> dof_part = {}, int threads = 1)
      : single_(single_precision), part_(std::move(dof_part)), threads_(threads) {}

  // Factorizes J (analysing its pattern the first time); false if LDL^T breaks down.
  bool factorize(const Eigen::SparseMatrix<double>& J_in) {
    if (!J_in.isCompressed()) compressed_ = J_in, compressed_.makeCompressed();
    const Eigen::SparseMatrix<double>& J = J_in.isCompressed() ? J_in : compressed_;
    if (!analysed_ || rows_ != J.rows() || nonzeros_ != J.nonZeros()) {
      if (!part_.empty() && static_cast<Eigen::Index>(part_.size()) != J.rows()) part_.clear();
      single_ ? f_.analyze(J, part_) : d_.analyze(J, part_);
      rows_ = J.rows(), nonzeros_ = J.nonZeros();
      analysed_ = true;
    }
    return valid_ = single_ ? f_.factorize(J, threads_) : d_.factorize(J, threads_);
  }
  bool valid() const { return valid_; }
  bool analysed() const { return analysed_; }
  std::int64_t factor_nonzeros() const { return single_ ? f_.factor_nonzeros() : d_.factor_nonzeros(); }
  int separator_size() const { return single_ ? f_.separator_size() : d_.separator_size(); }

  // out = J^-1 b with the kept factorization.
  template <class Rhs>
  void solve(const Rhs& b, Eigen::VectorXd& out) {
    rhs_ = b;
    out.resize(rhs_.size());
    single_ ? f_.solve(rhs_.data(), out.data(), threads_) : d_.solve(rhs_.data(), out.data(), threads_);
  }

 private:
  bool single_;
  std::vector<std::uint8_t> part_;
  int threads_;
  bool analysed_ = false, valid_ = false;
  Eigen::Index rows_ = 0, nonzeros_ = 0;
  SplitLDLT<double> d_;
  SplitLDLT<float> f_;
  Eigen::VectorXd rhs_;  // b copied (it may be a block or alias out)
  Eigen::SparseMatrix<double> compressed_;  // J when given in uncompressed (insert) mode
};

}  // namespace metachron

#pragma once
// The implicit solver's kept factorization of the tangent (LDL^T, AMD ordering, symbolic
// analysis once per job), in double or single precision.
//
// Why single precision: the factorization serves as the preconditioner of GMRES, which needs
// only a rough inverse (its target is 1e-2), and each Krylov vector costs one forward and one
// backward triangular solve, which stream the factor from memory: in float the factor is half
// the bytes and the solves 1.4-2x faster (bench/tangent_factor; docs/solvers.md). The solve's rounding error
// (~1e-3 relative on these tangents) is far below what GMRES corrects anyway, and the Newton
// residual is always evaluated in double.
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace metachron {

class TangentFactor {
 public:
  explicit TangentFactor(bool single_precision) : single_(single_precision) {}

  // Factorizes J (analysing its pattern the first time); false if LDL^T breaks down.
  bool factorize(const Eigen::SparseMatrix<double>& J) {
    if (single_) {
      if (Jf_.nonZeros() != J.nonZeros() || Jf_.rows() != J.rows()) {
        Jf_ = J.cast<float>();
      } else {
        const double* src = J.valuePtr();
        float* dst = Jf_.valuePtr();
        for (Eigen::Index k = 0; k < J.nonZeros(); ++k) dst[k] = static_cast<float>(src[k]);
      }
      if (!analysed_) f_.analyzePattern(Jf_);
      f_.factorize(Jf_);
      analysed_ = true;
      return valid_ = f_.info() == Eigen::Success;
    }
    if (!analysed_) d_.analyzePattern(J);
    d_.factorize(J);
    analysed_ = true;
    return valid_ = d_.info() == Eigen::Success;
  }
  bool valid() const { return valid_; }
  bool analysed() const { return analysed_; }

  // out = J^-1 b with the kept factorization.
  template <class Rhs>
  void solve(const Rhs& b, Eigen::VectorXd& out) {
    if (single_) {
      bf_ = b.template cast<float>();
      xf_ = f_.solve(bf_);
      out = xf_.cast<double>();
    } else {
      out = d_.solve(b);
    }
  }

 private:
  bool single_;
  bool analysed_ = false, valid_ = false;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> d_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<float>> f_;
  Eigen::SparseMatrix<float> Jf_;
  Eigen::VectorXf bf_, xf_;
};

}  // namespace metachron

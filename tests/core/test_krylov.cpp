// GMRES of the implicit solver (core/solver/krylov.h): it must reach the asked residual with a
// rough preconditioner, stop at once with an exact one, and say when it ran out of vectors.
// Its preconditioner, the kept factorization (core/solver/tangent_factor.h), in single
// precision: a rough inverse that GMRES still drives to a double-precision answer.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "core/solver/krylov.h"
#include "core/solver/tangent_factor.h"

namespace metachron {
namespace {

// A symmetric positive definite, badly scaled system (like a tangent with stiff and soft dofs).
Eigen::MatrixXd test_matrix(int n) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    A(i, i) = 2.0 + (i % 7 == 0 ? 1e3 : 0.0);
    if (i + 1 < n) A(i, i + 1) = A(i + 1, i) = -1.0;
  }
  return A;
}

TEST(Gmres, ReachesTheToleranceWithARoughPreconditioner) {
  const int n = 200;
  const Eigen::MatrixXd A = test_matrix(n);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  const Eigen::VectorXd diag = A.diagonal();
  Eigen::VectorXd x = b.cwiseQuotient(diag);  // the preconditioned guess, as the solver passes it
  GmresWorkspace ws;
  const GmresResult r = gmres([&](const auto& v, Eigen::VectorXd& out) { out = A * v; },
                              [&](const auto& v, Eigen::VectorXd& out) { out = v.cwiseQuotient(diag); }, b, x,
                              1e-8, 200, ws);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 1);
  EXPECT_LE((b - A * x).norm(), 1.01e-8 * b.norm());
}

TEST(Gmres, ExactPreconditionerNeedsAtMostOneVector) {
  const int n = 50;
  const Eigen::MatrixXd A = test_matrix(n);
  const Eigen::LDLT<Eigen::MatrixXd> P(A);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  GmresWorkspace ws;
  const GmresResult r = gmres([&](const auto& v, Eigen::VectorXd& out) { out = A * v; },
                              [&](const auto& v, Eigen::VectorXd& out) { out = P.solve(v); }, b, x, 1e-10, 10, ws);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 1);
  EXPECT_LE((b - A * x).norm(), 1e-9);
  // Already solved: no vector at all.
  const GmresResult again = gmres([&](const auto& v, Eigen::VectorXd& out) { out = A * v; },
                                  [&](const auto& v, Eigen::VectorXd& out) { out = P.solve(v); }, b, x, 1e-8, 10, ws);
  EXPECT_TRUE(again.converged);
  EXPECT_EQ(again.iterations, 0);
}

TEST(Gmres, ReportsWhenItRunsOutOfVectors) {
  const int n = 200;
  const Eigen::MatrixXd A = test_matrix(n);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), x0 = x;
  GmresWorkspace ws;
  const GmresResult r = gmres([&](const auto& v, Eigen::VectorXd& out) { out = A * v; },
                              [&](const auto& v, Eigen::VectorXd& out) { out = v; }, b, x, 1e-12, 3, ws);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_LT((b - A * x).norm(), (b - A * x0).norm());  // still an improvement (minimal residual)
}

TEST(TangentFactor, SinglePrecisionSolvesToItsRoundingAndGmresRecoversDouble) {
  const int n = 300;
  const Eigen::SparseMatrix<double> A = test_matrix(n).sparseView();  // test_matrix, sparse
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  TangentFactor exact(false), rough(true);
  ASSERT_TRUE(exact.factorize(A));
  ASSERT_TRUE(rough.factorize(A));
  Eigen::VectorXd xd, xs;
  exact.solve(b, xd);
  rough.solve(b, xs);
  EXPECT_LE((A * xd - b).norm(), 1e-12 * b.norm());
  const double single_err = (A * xs - b).norm() / b.norm();
  EXPECT_LE(single_err, 1e-4);   // float rounding, amplified by the conditioning (~1e3)
  EXPECT_GT(single_err, 1e-12);  // it really is single precision
  // The same values factorized again (the solver's refreshes) give the same solve.
  ASSERT_TRUE(rough.factorize(A));
  Eigen::VectorXd xs2;
  rough.solve(b, xs2);
  EXPECT_EQ(xs, xs2);
  // Right-preconditioned GMRES with the single-precision factor reaches a double-precision answer.
  Eigen::VectorXd x = xs;
  GmresWorkspace ws;
  const GmresResult r = gmres([&](const auto& v, Eigen::VectorXd& out) { out = A * v; },
                              [&](const auto& v, Eigen::VectorXd& out) { rough.solve(v, out); }, b, x, 1e-11, 10, ws);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 4);
  EXPECT_LE((A * x - b).norm(), 1.01e-11 * b.norm());
}

TEST(TangentFactor, ReportsABreakdown) {
  // A singular matrix (an unconstrained rigid mode): LDL^T hits a zero pivot.
  Eigen::SparseMatrix<double> A(2, 2);
  A.insert(0, 0) = 1, A.insert(0, 1) = -1, A.insert(1, 0) = -1, A.insert(1, 1) = 1;
  for (bool single : {false, true}) {
    TangentFactor f(single);
    EXPECT_FALSE(f.factorize(A)) << (single ? "single" : "double");
    EXPECT_FALSE(f.valid());
  }
}

}  // namespace
}  // namespace metachron

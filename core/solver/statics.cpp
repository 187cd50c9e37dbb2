#include "core/solver/statics.h"

#include <cmath>
#include <string>

#include <Eigen/SparseCholesky>

#include "core/solver/forces.h"
#include "core/solver/tangent_matrix.h"

namespace metachron {

StaticsResult solve_linear_statics(const Model& m, const std::vector<double>& load, double tol) {
  const int n3 = 3 * m.node_count;
  std::vector<double> x0(n3);
  for (int i = 0; i < m.node_count; ++i)
    for (int d = 0; d < 3; ++d) x0[3 * i + d] = m.reference[i][d];
  // The exact tangent (springs + volume-term Hessian) at the reference, factorized once.
  TangentMatrix K(m);
  K.assemble(m, x0.data(), 0.0, nullptr, m.solver.threads);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K.matrix());
  if (ldlt.info() != Eigen::Success)
    throw SimulationError("linear statics: the tangent stiffness cannot be factorized (free rigid-body motion?)");
  Eigen::VectorXd b(n3);
  for (int q = 0; q < n3; ++q) b[q] = K.fixed(q) ? 0.0 : load[q];
  const Eigen::VectorXd u = ldlt.solve(b);
  StaticsResult r;
  r.displacement.assign(u.data(), u.data() + n3);
  const Eigen::VectorXd res = K.matrix().selfadjointView<Eigen::Lower>() * u - b;
  r.relative_residual = b.norm() > 0 ? res.norm() / b.norm() : 0.0;
  if (!(r.relative_residual < std::max(tol, 1e-8)))
    throw SimulationError("linear statics: solve not accurate (relative residual " +
                          std::to_string(r.relative_residual) + ")");
  return r;
}

}  // namespace metachron

#include "core/solver/statics.h"

#include <cmath>
#include <string>

#include "core/solver/forces.h"

namespace metachron {

StaticsResult solve_linear_statics(const Model& m, const std::vector<double>& load, double tol, int max_it) {
  const int n3 = 3 * m.node_count;
  ForceWorkspace ws(m);
  std::vector<double> x0(n3), xp(n3), xm(n3), fp(n3), fm(n3);
  for (int i = 0; i < m.node_count; ++i)
    for (int d = 0; d < 3; ++d) x0[3 * i + d] = m.reference[i][d];
  std::vector<double> free(n3);
  for (int i = 0; i < n3; ++i) free[i] = (m.lock_mask[i / 3] & (1u << (i % 3))) ? 0.0 : 1.0;
  // Scale the difference step to the direction so that it stays a small strain.
  auto apply_k = [&](const std::vector<double>& p, std::vector<double>& out) {
    double pmax = 0;
    for (double q : p) pmax = std::max(pmax, std::abs(q));
    if (pmax == 0) { out.assign(n3, 0.0); return; }
    const double eps = 1e-6 / pmax;
    for (int i = 0; i < n3; ++i) { xp[i] = x0[i] + eps * p[i]; xm[i] = x0[i] - eps * p[i]; }
    internal_forces(m, ws, xp.data(), fp.data());
    internal_forces(m, ws, xm.data(), fm.data());
    out.resize(n3);
    for (int i = 0; i < n3; ++i) out[i] = -free[i] * (fp[i] - fm[i]) / (2 * eps);
  };
  StaticsResult r;
  std::vector<double>& u = r.displacement;
  u.assign(n3, 0.0);
  std::vector<double> res(n3), p(n3), Ap(n3);
  double bb = 0, rr = 0;
  for (int i = 0; i < n3; ++i) {
    res[i] = free[i] * load[i];
    bb += res[i] * res[i];
    rr += res[i] * res[i];
  }
  if (bb == 0) return r;
  p = res;
  for (r.iterations = 0; r.iterations < max_it; ++r.iterations) {
    r.relative_residual = std::sqrt(rr / bb);
    if (r.relative_residual < tol) return r;
    apply_k(p, Ap);
    double pAp = 0;
    for (int i = 0; i < n3; ++i) pAp += p[i] * Ap[i];
    if (!(pAp > 0)) throw SimulationError("linear statics: stiffness not positive definite on the free nodes");
    const double alpha = rr / pAp;
    double rr_new = 0;
    for (int i = 0; i < n3; ++i) {
      u[i] += alpha * p[i];
      res[i] -= alpha * Ap[i];
      rr_new += res[i] * res[i];
    }
    const double beta = rr_new / rr;
    rr = rr_new;
    for (int i = 0; i < n3; ++i) p[i] = res[i] + beta * p[i];
  }
  throw SimulationError("linear statics: CG did not converge in " + std::to_string(max_it) +
                        " iterations (relative residual " + std::to_string(r.relative_residual) + ")");
}

}  // namespace metachron

#pragma once
// Right-preconditioned GMRES for the implicit solver's Newton systems J d = b. The
// preconditioner is the last sparse factorization of J (possibly from an earlier iterate or
// step), so P^-1 J is the identity plus what changed since: friction going from stick to slip,
// the volume term's Hessian after a rotation. A few Krylov vectors absorb those changes where a
// fresh factorization (~10x the cost of one preconditioner solve here) would otherwise be needed.
#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace metachron {

// Krylov basis and scratch, sized at the first call and reused (no allocation per solve).
struct GmresWorkspace {
  Eigen::MatrixXd V, Z, H;
  Eigen::VectorXd cs, sn, g, z, w, r;
};

struct GmresResult {
  int iterations = 0;
  bool converged = false;
};

// Improves x (the initial guess, typically P^-1 b) until ||b - J x|| <= tol ||b|| or after
// max_iterations Krylov vectors. apply(v, out): out = J v; precondition(v, out): out = P^-1 v.
template <class Apply, class Precondition, class Rhs, class X>
GmresResult gmres(const Apply& apply, const Precondition& precondition, const Rhs& b, X& x, double tol,
                  int max_iterations, GmresWorkspace& ws) {
  GmresResult res;
  const Eigen::Index n = b.size();
  const int m = std::max(1, max_iterations);
  if (ws.V.rows() != n || ws.V.cols() != m + 1) {
    ws.V.resize(n, m + 1);
    ws.Z.resize(n, m);
    ws.H.resize(m + 1, m);
    ws.cs.resize(m), ws.sn.resize(m), ws.g.resize(m + 1);
    ws.z.resize(n), ws.w.resize(n), ws.r.resize(n);
  }
  auto &V = ws.V, &Z = ws.Z, &H = ws.H;
  auto &cs = ws.cs, &sn = ws.sn, &g = ws.g, &z = ws.z, &w = ws.w, &r = ws.r;
  const double target = tol * b.norm();
  apply(x, w);
  r = b - w;
  const double beta = r.norm();
  if (beta <= target || max_iterations <= 0) {
    res.converged = beta <= target;
    return res;
  }
  H.setZero();
  g.setZero();
  V.col(0) = r / beta;
  g[0] = beta;
  int k = 0;
  for (; k < m; ++k) {
    precondition(V.col(k), z);
    Z.col(k) = z;
    apply(z, w);
    for (int i = 0; i <= k; ++i) {  // modified Gram-Schmidt
      H(i, k) = w.dot(V.col(i));
      w -= H(i, k) * V.col(i);
    }
    H(k + 1, k) = w.norm();
    if (H(k + 1, k) > 0) V.col(k + 1) = w / H(k + 1, k);
    for (int i = 0; i < k; ++i) {  // previous Givens rotations
      const double t = cs[i] * H(i, k) + sn[i] * H(i + 1, k);
      H(i + 1, k) = -sn[i] * H(i, k) + cs[i] * H(i + 1, k);
      H(i, k) = t;
    }
    const double d = std::hypot(H(k, k), H(k + 1, k));
    if (!(d > 0)) break;
    cs[k] = H(k, k) / d;
    sn[k] = H(k + 1, k) / d;
    H(k, k) = d;
    H(k + 1, k) = 0;
    g[k + 1] = -sn[k] * g[k];
    g[k] = cs[k] * g[k];
    if (std::abs(g[k + 1]) <= target) {  // also a happy breakdown: g[k+1] = 0
      ++k;
      res.converged = true;
      break;
    }
  }
  if (k > 0) {
    // Back substitution on the k x k triangle (small: no allocation worth avoiding).
    const Eigen::VectorXd y = H.topLeftCorner(k, k).triangularView<Eigen::Upper>().solve(g.head(k));
    x.noalias() += Z.leftCols(k) * y;
  }
  res.iterations = k;
  return res;
}

}  // namespace metachron

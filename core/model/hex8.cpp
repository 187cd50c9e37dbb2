#include "core/model/hex8.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace metachron::hex8 {
namespace {

// Monomial coefficients c1..c6 (c0 and c7 do not enter the volume), times 8.
struct Coeffs {
  double c[7][3];
};

inline void monomials(const double* x, Coeffs& k) {
  for (int d = 0; d < 3; ++d) {
    double p[8];
    for (int a = 0; a < 8; ++a) p[a] = x[3 * a + d];
    // s1: nodes 2,3,6,7 positive; s2: 3,4,7,8; s3: 5..8 (1-based).
    const double s1 = (p[1] + p[2] + p[5] + p[6]) - (p[0] + p[3] + p[4] + p[7]);
    const double s2 = (p[2] + p[3] + p[6] + p[7]) - (p[0] + p[1] + p[4] + p[5]);
    const double s3 = (p[4] + p[5] + p[6] + p[7]) - (p[0] + p[1] + p[2] + p[3]);
    // s1*s2: nodes with equal signs of xi1, xi2: 1,3,5,7 positive.
    const double s12 = (p[0] + p[2] + p[4] + p[6]) - (p[1] + p[3] + p[5] + p[7]);
    // s2*s3: (-,-)->+ : nodes 1,2 (xi2-,xi3-), 7,8 (xi2+,xi3+).
    const double s23 = (p[0] + p[1] + p[6] + p[7]) - (p[2] + p[3] + p[4] + p[5]);
    // s1*s3: nodes 1,4 (xi1-,xi3-), 6,7 (xi1+,xi3+).
    const double s13 = (p[0] + p[3] + p[5] + p[6]) - (p[1] + p[2] + p[4] + p[7]);
    k.c[1][d] = s1 * 0.125;
    k.c[2][d] = s2 * 0.125;
    k.c[3][d] = s3 * 0.125;
    k.c[4][d] = s12 * 0.125;
    k.c[5][d] = s23 * 0.125;
    k.c[6][d] = s13 * 0.125;
  }
}

inline void crs(const double* a, const double* b, double* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
inline double dt3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

double volume_gradient_flat(const double* x, double* g) {
  Coeffs k;
  monomials(x, k);
  const double* c1 = k.c[1];
  const double* c2 = k.c[2];
  const double* c3 = k.c[3];
  const double* c4 = k.c[4];
  const double* c5 = k.c[5];
  const double* c6 = k.c[6];
  double c23[3], c31[3], c12[3], c46[3], c54[3], c65[3], c61[3], c25[3], c42[3], c36[3], c14[3],
      c53[3];
  crs(c2, c3, c23); crs(c3, c1, c31); crs(c1, c2, c12);
  crs(c4, c6, c46); crs(c5, c4, c54); crs(c6, c5, c65);
  crs(c6, c1, c61); crs(c2, c5, c25);
  crs(c4, c2, c42); crs(c3, c6, c36);
  crs(c1, c4, c14); crs(c5, c3, c53);
  constexpr double third = 1.0 / 3.0;
  // dV/dc_k (divided by 8).
  double G[7][3];
  for (int d = 0; d < 3; ++d) {
    G[1][d] = c23[d] + third * c46[d];
    G[2][d] = c31[d] + third * c54[d];
    G[3][d] = c12[d] + third * c65[d];
    G[4][d] = third * (c61[d] + c25[d]);
    G[5][d] = third * (c42[d] + c36[d]);
    G[6][d] = third * (c14[d] + c53[d]);
  }
  const double V = 8.0 * (dt3(c1, c23) + third * (dt3(c4, c61) + dt3(c5, c42) + dt3(c6, c53)));
  // dV/dx_a = sum_k (s_k(a)/8) * 8 G_k = sum_k s_k(a) G_k.
  for (int a = 0; a < 8; ++a) {
    const int s1 = kSign[a][0], s2 = kSign[a][1], s3 = kSign[a][2];
    for (int d = 0; d < 3; ++d) {
      g[3 * a + d] = s1 * G[1][d] + s2 * G[2][d] + s3 * G[3][d] + (s1 * s2) * G[4][d] +
                     (s2 * s3) * G[5][d] + (s1 * s3) * G[6][d];
    }
  }
  return V;
}

double volume_gradient(const Nodes& x, Gradient& g) {
  double xf[24], gf[24];
  for (int a = 0; a < 8; ++a) {
    xf[3 * a] = x[a].x; xf[3 * a + 1] = x[a].y; xf[3 * a + 2] = x[a].z;
  }
  const double V = volume_gradient_flat(xf, gf);
  for (int a = 0; a < 8; ++a) g[a] = {gf[3 * a], gf[3 * a + 1], gf[3 * a + 2]};
  return V;
}

double volume(const Nodes& x) {
  Gradient g;
  return volume_gradient(x, g);
}

GaussIntegrals gauss_integrals(const Nodes& x) {
  GaussIntegrals out;
  out.min_det_j = INFINITY;
  const double q = 1.0 / std::sqrt(3.0);
  const double pts[2] = {-q, q};
  for (int k3 = 0; k3 < 2; ++k3)
    for (int k2 = 0; k2 < 2; ++k2)
      for (int k1 = 0; k1 < 2; ++k1) {  // xi1 fastest, as the reference
        const double xi[3] = {pts[k1], pts[k2], pts[k3]};
        double N[8];
        Eigen::Matrix<double, 8, 3> dN;  // d N_a / d xi
        for (int a = 0; a < 8; ++a) {
          const double f0 = 1 + kSign[a][0] * xi[0], f1 = 1 + kSign[a][1] * xi[1],
                       f2 = 1 + kSign[a][2] * xi[2];
          N[a] = f0 * f1 * f2 / 8;
          dN(a, 0) = kSign[a][0] * f1 * f2 / 8;
          dN(a, 1) = kSign[a][1] * f0 * f2 / 8;
          dN(a, 2) = kSign[a][2] * f0 * f1 / 8;
        }
        Eigen::Matrix3d J = Eigen::Matrix3d::Zero();  // J_ij = d x_i / d xi_j
        for (int a = 0; a < 8; ++a)
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) J(i, j) += x[a][i] * dN(a, j);
        const double det = J.determinant();
        out.min_det_j = std::min(out.min_det_j, det);
        // grad_x N_a = J^{-T} grad_xi N_a
        const Eigen::Matrix<double, 8, 3> B = dN * J.inverse();
        out.volume += det;
        for (int a = 0; a < 8; ++a) {
          out.shape[a] += N[a] * det;
          out.shape_gradient[a] += Vec3(B(a, 0), B(a, 1), B(a, 2)) * det;
          for (int b = 0; b < 8; ++b) out.laplacian[a][b] += B.row(a).dot(B.row(b)) * det;
        }
      }
  return out;
}

double min_corner_jacobian(const Nodes& x) {
  double m = INFINITY;
  for (int a = 0; a < 8; ++a) {
    const double xi[3] = {double(kSign[a][0]), double(kSign[a][1]), double(kSign[a][2])};
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
    for (int b = 0; b < 8; ++b) {
      const double f0 = 1 + kSign[b][0] * xi[0], f1 = 1 + kSign[b][1] * xi[1],
                   f2 = 1 + kSign[b][2] * xi[2];
      const double d[3] = {kSign[b][0] * f1 * f2 / 8, kSign[b][1] * f0 * f2 / 8,
                           kSign[b][2] * f0 * f1 / 8};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) J(i, j) += x[b][i] * d[j];
    }
    m = std::min(m, J.determinant());
  }
  return m;
}

}  // namespace metachron::hex8

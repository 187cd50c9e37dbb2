#include "core/mesh/hex8.h"

#include "core/mesh/hex8_kernel.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace metachron::hex8 {

double volume_gradient_flat(const double* x, double* g) {
  double V;
  kernel::volume_gradient(x, g, V);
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

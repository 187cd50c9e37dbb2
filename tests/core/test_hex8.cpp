// Hex8 geometry: the closed-form volume and gradient against 2x2x2 Gauss quadrature and finite
// differences (docs/model.md §11, T7, T8), and the spring energy identity (T9).
#include <gtest/gtest.h>

#include <random>

#include "core/mesh/hex_mesh.h"
#include "core/mesh/hex8.h"
#include "core/mesh/hex8_hessian.h"
#include "core/model/lattice_springs.h"

#include <Eigen/Dense>

namespace metachron {
namespace {

hex8::Nodes unit_box(double sx, double sy, double sz) {
  hex8::Nodes x;
  for (int a = 0; a < 8; ++a)
    x[a] = {0.5 * (1 + hex8::kSign[a][0]) * sx, 0.5 * (1 + hex8::kSign[a][1]) * sy,
            0.5 * (1 + hex8::kSign[a][2]) * sz};
  return x;
}

hex8::Nodes distorted(unsigned seed, double amount) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  hex8::Nodes x = unit_box(0.5, 0.4, 0.3);
  for (auto& p : x) p += Vec3(u(rng), u(rng), u(rng));
  return x;
}

TEST(Hex8, BoxVolumeAndGradient) {
  const auto x = unit_box(0.5, 0.5, 0.4);
  hex8::Gradient g;
  EXPECT_NEAR(hex8::volume_gradient(x, g), 0.1, 1e-15);
  const auto gi = hex8::gauss_integrals(x);
  for (int a = 0; a < 8; ++a)
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(g[a][d], gi.shape_gradient[a][d], 1e-15);
}

TEST(Hex8, ClosedFormEqualsGaussOnDistortedElements) {
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const auto x = distorted(seed, 0.08);
    const auto gi = hex8::gauss_integrals(x);
    hex8::Gradient g;
    const double V = hex8::volume_gradient(x, g);
    EXPECT_NEAR(V, gi.volume, 1e-12 * std::abs(gi.volume));
    // The gradient of the exact volume is int cof(J) grad_xi N, which Gauss also integrates exactly.
    for (int a = 0; a < 8; ++a)
      for (int d = 0; d < 3; ++d) EXPECT_NEAR(g[a][d], gi.shape_gradient[a][d], 1e-14);
  }
}

TEST(Hex8, GradientMatchesFiniteDifferences) {
  const auto x = distorted(7, 0.1);
  hex8::Gradient g;
  hex8::volume_gradient(x, g);
  const double h = 1e-6;
  for (int a = 0; a < 8; ++a)
    for (int d = 0; d < 3; ++d) {
      auto xp = x, xm = x;
      xp[a][d] += h;
      xm[a][d] -= h;
      const double fd = (hex8::volume(xp) - hex8::volume(xm)) / (2 * h);
      EXPECT_NEAR(g[a][d], fd, 1e-8);
    }
}

TEST(Hex8, VolumeHessianMatchesFiniteDifferencesOfTheGradient) {
  const auto X = distorted(5, 0.1);
  double x[24], H[24 * 24];
  for (int a = 0; a < 8; ++a)
    for (int d = 0; d < 3; ++d) x[3 * a + d] = X[a][d];
  hex8::volume_hessian_flat(x, H);
  const double h = 1e-6;
  for (int q = 0; q < 24; ++q) {
    double xp[24], xm[24], gp[24], gm[24];
    std::copy(x, x + 24, xp);
    std::copy(x, x + 24, xm);
    xp[q] += h;
    xm[q] -= h;
    hex8::volume_gradient_flat(xp, gp);
    hex8::volume_gradient_flat(xm, gm);
    for (int r = 0; r < 24; ++r) {
      EXPECT_NEAR(H[r * 24 + q], (gp[r] - gm[r]) / (2 * h), 1e-8) << r << "," << q;
      EXPECT_NEAR(H[r * 24 + q], H[q * 24 + r], 1e-14);
    }
  }
}

TEST(Hex8, SpringEnergyIdentity) {
  // sum_{a<b} -(mu/2) L_ab |x_a - x_b|^2 = (mu/2) int tr(F^T F) dV0 (docs/model.md §4.3, T9).
  HexMesh mesh;
  const auto X = distorted(3, 0.05);
  for (const auto& p : X) mesh.nodes.push_back(p);
  mesh.elements.push_back({0, 1, 2, 3, 4, 5, 6, 7});
  const double mu = 62.08;
  const auto springs = derive_springs(mesh, {mu});
  ASSERT_EQ(springs.size(), 28u);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Eigen::Matrix3d A;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A(i, j) = (i == j ? 1.0 : 0.0) + u(rng);
  // Affine deformation x = A X: tr(F^T F) = |A|_F^2 everywhere.
  std::vector<Vec3> x(8);
  for (int a = 0; a < 8; ++a) {
    Eigen::Vector3d p(X[a].x, X[a].y, X[a].z);
    Eigen::Vector3d q = A * p;
    x[a] = {q(0), q(1), q(2)};
  }
  double e = 0;
  for (const auto& s : springs) {
    const Vec3 d = x[s.i] - x[s.j];
    e += s.k * dot(d, d);
  }
  const double expected = 0.5 * mu * A.squaredNorm() * hex8::gauss_integrals(X).volume;
  EXPECT_NEAR(e, expected, 1e-12 * std::abs(expected));
}

TEST(Hex8, UniquetolClustersAsMatlab) {
  // Opener-based clusters: 0, 0.0009 join 0 (tol 1e-3 * 1 = 1e-3); 0.0015 opens; 0.0024 joins it.
  const auto c = cluster_uniquetol({0.0024, 0.0, 1.0, 0.0009, 0.0015}, 1e-3);
  ASSERT_EQ(c.representatives.size(), 3u);
  EXPECT_EQ(c.representatives[0], 0.0);
  EXPECT_EQ(c.representatives[1], 0.0015);
  EXPECT_EQ(c.cluster_of[0], 1);
  EXPECT_EQ(c.cluster_of[3], 0);
  EXPECT_EQ(c.cluster_of[2], 2);
}

}  // namespace
}  // namespace metachron

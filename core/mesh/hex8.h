#pragma once
// Trilinear hex8 element: shape-function integrals at the reference configuration and the
// exact element volume with its gradient.
//
// Corner signs (xi1, xi2, xi3) of local nodes 1..8: (-,-,-) (+,-,-) (+,+,-) (-,+,-), then the
// same with xi3 = +1 (docs/model.md §3.1). Writing the map x(xi) in the monomial basis
//   x = c0 + c1 xi1 + c2 xi2 + c3 xi3 + c4 xi1 xi2 + c5 xi2 xi3 + c6 xi1 xi3 + c7 xi1 xi2 xi3,
// c_k = (1/8) sum_a s_k(a) x_a, the integral of det J over the cube has only four surviving
// triple products:
//   V = 8 [c1,c2,c3] + (8/3) ([c1,c4,c6] + [c4,c2,c5] + [c6,c5,c3]),
// which is what the octa improper's cubic form and 2x2x2 Gauss both compute (exactly), at a
// fraction of their cost. Tests check it against Gauss quadrature and finite differences.
#include <array>

#include "core/util/vec3.h"

namespace metachron::hex8 {

inline constexpr int kSign[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                    {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

using Nodes = std::array<Vec3, 8>;
using Gradient = std::array<Vec3, 8>;

// Volume, exact for the trilinear map.
double volume(const Nodes& x);
// Volume and dV/dx_a, exact.
double volume_gradient(const Nodes& x, Gradient& g);
// Same on flat coordinate arrays (the hot path): x holds 24 doubles, node-major xyz.
double volume_gradient_flat(const double* x, double* g);

// 2x2x2 Gauss quadrature (points +-1/sqrt3, weight 1, xi1 fastest), as the reference.
struct GaussIntegrals {
  std::array<std::array<double, 8>, 8> laplacian{};  // L_ab = int grad N_a . grad N_b dV
  std::array<double, 8> shape{};                      // int N_a dV (lumped mass / density)
  Gradient shape_gradient{};                          // int grad N_a dV (= dV/dx_a)
  double volume = 0;                                  // int det J
  double min_det_j = 0;                               // smallest det J at the 8 Gauss points
};
GaussIntegrals gauss_integrals(const Nodes& x);

// det J at the 8 corners (a quick positivity check for meshes).
double min_corner_jacobian(const Nodes& x);

}  // namespace metachron::hex8

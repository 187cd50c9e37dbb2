#include "core/mesh/hex8_hessian.h"

#include "core/mesh/hex8.h"

namespace metachron::hex8 {
namespace {

// Skew matrix S(c) with S(c) b = c x b, added with a factor into a 3x3 block.
inline void add_skew(double* B, const double* c, double f) {
  B[1] += -f * c[2]; B[2] += f * c[1];
  B[3] += f * c[2];  B[5] += -f * c[0];
  B[6] += -f * c[1]; B[7] += f * c[0];
}

}  // namespace

void volume_hessian_flat(const double* x, double* H) {
  // Monomial coefficients c1..c6 (see hex8.h); c_k = (1/8) sum_a s_k(a) x_a.
  double c[7][3] = {};
  auto sign = [](int k, int a) {
    const int s1 = kSign[a][0], s2 = kSign[a][1], s3 = kSign[a][2];
    switch (k) {
      case 1: return s1;
      case 2: return s2;
      case 3: return s3;
      case 4: return s1 * s2;
      case 5: return s2 * s3;
      default: return s1 * s3;  // 6
    }
  };
  for (int k = 1; k <= 6; ++k)
    for (int a = 0; a < 8; ++a)
      for (int d = 0; d < 3; ++d) c[k][d] += 0.125 * sign(k, a) * x[3 * a + d];
  // V = 8 [c1,c2,c3] + 8/3 ([c1,c4,c6] + [c4,c2,c5] + [c6,c5,c3]). For a triple product
  // [p,q,r] = p.(q x r): d2/dp dq = -S(r), d2/dq dr = -S(p), d2/dr dp = -S(q) (and transposes
  // = +S). Hc holds the 6x6 blocks (3x3 each) d2V/dc_k dc_l, k, l = 1..6.
  double Hc[7][7][9] = {};
  auto triple = [&](int p, int q, int r, double f) {
    add_skew(Hc[p][q], c[r], -f); add_skew(Hc[q][p], c[r], f);
    add_skew(Hc[q][r], c[p], -f); add_skew(Hc[r][q], c[p], f);
    add_skew(Hc[r][p], c[q], -f); add_skew(Hc[p][r], c[q], f);
  };
  triple(1, 2, 3, 8.0);
  triple(1, 4, 6, 8.0 / 3.0);
  triple(4, 2, 5, 8.0 / 3.0);
  triple(6, 5, 3, 8.0 / 3.0);
  // H(a,b) = sum_kl (s_k(a)/8) (s_l(b)/8) Hc(k,l), in two stages.
  double P[7][8][9] = {};  // P(k, b) = sum_l s_l(b)/8 Hc(k, l)
  for (int k = 1; k <= 6; ++k)
    for (int b = 0; b < 8; ++b)
      for (int l = 1; l <= 6; ++l) {
        const double s = 0.125 * sign(l, b);
        for (int q = 0; q < 9; ++q) P[k][b][q] += s * Hc[k][l][q];
      }
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b) {
      double blk[9] = {};
      for (int k = 1; k <= 6; ++k) {
        const double s = 0.125 * sign(k, a);
        for (int q = 0; q < 9; ++q) blk[q] += s * P[k][b][q];
      }
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) H[(3 * a + i) * 24 + 3 * b + j] = blk[3 * i + j];
    }
}

}  // namespace metachron::hex8

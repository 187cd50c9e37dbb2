#pragma once
// Internal: the exact hex8 volume and its gradient (hex8.h explains the formula) as one template
// over the number type, so that the scalar path (T = double) and the element pass's batches of
// four elements in SIMD lanes (T = Lanes4) run the very same operations in the same order and
// give the same bits. The build turns floating-point contraction off (CMakeLists.txt:
// -ffp-contract=off), so a wider instruction set changes nothing but the speed.
// The helpers take and return vectors by value; they are inlined into their one caller per
// translation unit, so GCC's note that a vector return changes the ABI without AVX is moot
// (CMakeLists.txt: -Wno-psabi).

namespace metachron::hex8::kernel {

using Lanes4 = double __attribute__((vector_size(32)));

// Local node a's position in binary corner order (bit 0: xi1 = +1, bit 1: xi2, bit 2: xi3).
inline constexpr int kBinary[8] = {0, 1, 3, 2, 4, 5, 7, 6};

// c_k = (1/8) sum_a s_k(a) x_a for all eight k at once: an 8-point Walsh-Hadamard transform
// (three butterfly stages, 24 additions per coordinate instead of six dense sums of eight).
template <class T>
[[gnu::always_inline]] inline void walsh_hadamard(T* p) {
  for (int h = 1; h < 8; h <<= 1)
    for (int b = 0; b < 8; ++b)
      if (!(b & h)) {
        const T u = p[b], w = p[b | h];
        p[b] = u + w;
        p[b | h] = w - u;
      }
}
// Its transpose: g_a = sum_k s_k(a) G_k.
template <class T>
[[gnu::always_inline]] inline void walsh_hadamard_transposed(T* p) {
  for (int h = 4; h >= 1; h >>= 1)
    for (int b = 0; b < 8; ++b)
      if (!(b & h)) {
        const T u = p[b], w = p[b | h];
        p[b] = u - w;
        p[b | h] = u + w;
      }
}

template <class T>
[[gnu::always_inline]] inline void cross(const T* a, const T* b, T* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
template <class T>
[[gnu::always_inline]] inline T dot(const T* a, const T* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// x: 24 values (node-major xyz), g: dV/dx (24), V: the volume.
template <class T>
[[gnu::always_inline]] inline void volume_gradient(const T* x, T* g, T& V) {
  // Monomial coefficients by mask: 1 -> c1 (xi1), 2 -> c2, 4 -> c3, 3 -> c4 (xi1 xi2),
  // 6 -> c5 (xi2 xi3), 5 -> c6 (xi1 xi3); c0 and c7 do not enter the volume.
  T c[8][3];
  for (int d = 0; d < 3; ++d) {
    T p[8];
    for (int a = 0; a < 8; ++a) p[kBinary[a]] = x[3 * a + d];
    walsh_hadamard(p);
    for (int mask = 0; mask < 8; ++mask) c[mask][d] = p[mask] * 0.125;
  }
  const T *c1 = c[1], *c2 = c[2], *c3 = c[4], *c4 = c[3], *c5 = c[6], *c6 = c[5];
  T c23[3], c31[3], c12[3], c46[3], c54[3], c65[3], c61[3], c25[3], c42[3], c36[3], c14[3], c53[3];
  cross(c2, c3, c23); cross(c3, c1, c31); cross(c1, c2, c12);
  cross(c4, c6, c46); cross(c5, c4, c54); cross(c6, c5, c65);
  cross(c6, c1, c61); cross(c2, c5, c25);
  cross(c4, c2, c42); cross(c3, c6, c36);
  cross(c1, c4, c14); cross(c5, c3, c53);
  constexpr double third = 1.0 / 3.0;
  // dV/dc_k (divided by 8), by mask, then dV/dx_a = sum_k s_k(a) G_k by the transposed transform.
  for (int d = 0; d < 3; ++d) {
    T p[8];
    p[0] = p[7] = T{};
    p[1] = c23[d] + third * c46[d];
    p[2] = c31[d] + third * c54[d];
    p[4] = c12[d] + third * c65[d];
    p[3] = third * (c61[d] + c25[d]);
    p[6] = third * (c42[d] + c36[d]);
    p[5] = third * (c14[d] + c53[d]);
    walsh_hadamard_transposed(p);
    for (int a = 0; a < 8; ++a) g[3 * a + d] = p[kBinary[a]];
  }
  V = 8.0 * (dot(c1, c23) + third * (dot(c4, c61) + dot(c5, c42) + dot(c6, c53)));
}

}  // namespace metachron::hex8::kernel


#pragma once
// SIMD helpers for the explicit force pass.
//
// Xyz holds one node's x, y, z in the first three lanes of a 4-double vector (the fourth is
// padding and never read back). Code written with it does, lane by lane, the very operations
// the scalar code does on each component, in the same order; the build's floating-point
// contraction is off (ISO C++ mode), so the vector form gives the same bits and only one
// instruction per node-neighbour term instead of three.
//
// METACHRON_AVX2_CLONE compiles a function twice, for x86-64-v3 (AVX2) and the baseline, and
// picks one at load time: the same bits either way, the wider one where the CPU has it.
// Helpers that take or return Xyz by value are always inlined into their caller, so GCC's note
// that a 32-byte vector changes the ABI without AVX is moot (CMakeLists.txt: -Wno-psabi).

namespace metachron {

using Xyz = double __attribute__((vector_size(32)));

using Xy = double __attribute__((vector_size(16)));

// One 16-byte load of x, y and one of z (GCC builds {p[0], p[1], p[2], 0} from three scalar
// loads and two shuffles otherwise, which bound the spring loop).
[[gnu::always_inline]] inline Xyz load_xyz(const double* p) {
  Xy xy;
  __builtin_memcpy(&xy, p, sizeof xy);
  const Xy z0 = {p[2], 0.0};
  return __builtin_shufflevector(xy, z0, 0, 1, 2, 3);
}
[[gnu::always_inline]] inline void store_xyz(double* p, Xyz v) {
  p[0] = v[0];
  p[1] = v[1];
  p[2] = v[2];
}

}  // namespace metachron

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define METACHRON_AVX2_CLONE __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define METACHRON_AVX2_CLONE
#endif

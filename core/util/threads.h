#pragma once
// The core's OpenMP idioms: which thread of a parallel region this is, and contiguous ranges
// of equal work, so that a thread's share (and with it every sum) does not depend on timing.
#include <algorithm>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace metachron {

struct ThreadSlot {
  int index = 0, count = 1;
};
// This thread's slot in the enclosing parallel region ({0, 1} outside one or without OpenMP).
inline ThreadSlot this_thread_slot() {
#ifdef _OPENMP
  return {omp_get_thread_num(), omp_get_num_threads()};
#else
  return {};
#endif
}

// Start of part k of `parts` over items [0, n) whose running work is prefix[0..n]
// (prefix[0] = 0, non-decreasing): the first item at or past k/parts of the total.
template <class T>
int balanced_split(const T* prefix, int n, int k, int parts) {
  if (k <= 0) return 0;
  if (k >= parts) return n;
  const long long target = static_cast<long long>(prefix[n]) * k / parts;
  return static_cast<int>(std::lower_bound(prefix, prefix + n, target) - prefix);
}

}  // namespace metachron

#pragma once
// Per-element volumetric term (the reference's improper_style octa, docs/model.md §5):
// W_e = v0 [ -mu ln J + (lambda/2) (ln J)^2 ],  J = V_e / v0 (element-averaged volume ratio).
// Nodal force f_a = ((mu - lambda ln J) / J) dV/dx_a. At J = 1 it cancels the springs'
// reference tension: the "-mu ln J" part is what makes zero-rest-length springs stress-free.
//
// Evaluation is two passes: element forces into a per-element buffer (parallel over
// elements), then a gather per node through a node->element-slot incidence list (parallel
// over nodes). No atomics, and the sum order per node is fixed, so results do not depend on
// the thread count.
#include <array>
#include <vector>

#include "core/mesh/hex_mesh.h"
#include "core/util/simd.h"

namespace metachron {

struct VolumeElement {
  Hex nodes;
  double shear_modulus;  // kPa
  double lame_lambda;    // kPa
  double v0;             // reference volume, mm^3
};

class VolumeTerm {
 public:
  VolumeTerm() = default;
  VolumeTerm(int node_count, std::vector<VolumeElement> elements);

  // f += forces; `scratch` is 24 doubles per element (owned by the caller's workspace).
  // Returns the index of an element with J <= 0 (inverted), or -1.
  int add_forces(const double* x, double* f, double* scratch, int threads) const;
  double energy(const double* x) const;

  // The two passes, for use inside an enclosing parallel region (orphaned `omp for`; serial
  // when called outside one). element_forces fills scratch and, if an element is inverted,
  // stores its index in `inverted` (which must be shared by the region); gather adds node i's
  // share.
  void element_forces(const double* x, double* scratch, int& inverted) const;
  // One element's 24 nodal forces into g; false if it is inverted (J <= 0; g is then zero).
  bool element_force(int e, const double* x, double* g) const;
  // Node i's share of the element forces, one SIMD value per node (core/util/simd.h), in two
  // interleaved partial sums as LatticeSprings::accumulate.
  [[gnu::always_inline]] Xyz gather(int i, const double* scratch) const {
    Xyz s0 = {0, 0, 0, 0}, s1 = {0, 0, 0, 0};
    const int end = incidence_start_[i + 1];
    int q = incidence_start_[i];
    for (; q + 1 < end; q += 2) {
      s0 += load_xyz(scratch + 3 * incidence_[q]);
      s1 += load_xyz(scratch + 3 * incidence_[q + 1]);
    }
    if (q < end) s0 += load_xyz(scratch + 3 * incidence_[q]);
    return s0 + s1;
  }
  double volume(const double* x, int element) const;

  int element_count() const { return static_cast<int>(elements_.size()); }
  // The order in which element_forces shares the elements among threads (compile.cpp:
  // set_thread_order); the forces do not depend on it.
  void set_order(std::vector<int> order) { order_ = std::move(order); }
  // Node i's element slots e*8 + a are incidence()[incidence_start()[i] .. incidence_start()[i+1]).
  const std::vector<int>& incidence_start() const { return incidence_start_; }
  const std::vector<int>& incidence() const { return incidence_; }
  const std::vector<VolumeElement>& elements() const { return elements_; }

 private:
  std::vector<VolumeElement> elements_;
  std::vector<int> incidence_start_;  // per node, into incidence_
  std::vector<int> incidence_;        // element slot e*8 + a
  std::vector<int> order_;            // elements in thread order (empty: 0, 1, ...)
};

}  // namespace metachron

#pragma once
// The magnetic load of a field that varies in space (docs/model.md §7.5). With B evaluated at the
// deformed position of each quadrature point, U_e = -sum_g w_g (F_g M) . B(x_g) is no longer linear
// in the node positions, so the nodal forces
//   f_b = sum_g w_g [ (M . grad N_b) B(x_g) + N_b (grad B)(x_g) (F_g M) ]
// carry the gradient (body-force) term and depend on the configuration. Two passes, as the
// volume term: element forces into a buffer (parallel over the magnetic elements), then a
// gather per node in a fixed order, so the result does not depend on the thread count.
#include <array>
#include <vector>

#include "core/field/field_source.h"
#include "core/mesh/hex_mesh.h"
#include "core/util/simd.h"

namespace metachron {

class FieldLoad {
 public:
  FieldLoad() = default;
  // element_magnetization in A/m (zero = not magnetic); mesh in mm (reference).
  FieldLoad(const HexMesh& mesh, const std::vector<Vec3>& element_magnetization);

  int element_count() const { return static_cast<int>(elements_.size()); }
  // Mesh element of slot k, and the slot of mesh element e (-1: not magnetic).
  int element(int k) const { return elements_[k].mesh_element; }
  int slot(int e) const { return slot_[e]; }

  // 24 forces (mN) per slot into scratch; orphaned `omp for` (serial outside a parallel region).
  // A slot whose field is not finite stores its mesh element in `bad`.
  void element_forces(const FieldSnapshot& field, const double* x, double* scratch, int& bad) const;
  bool element_force(int k, const FieldSnapshot& field, const double* x, double* out) const;
  [[gnu::always_inline]] Xyz gather(int i, const double* scratch) const {
    Xyz s = {0, 0, 0, 0};
    for (int q = incidence_start_[i]; q < incidence_start_[i + 1]; ++q) s += load_xyz(scratch + 3 * incidence_[q]);
    return s;
  }
  double energy(const FieldSnapshot& field, const double* x) const;  // mN mm
  // K = -d f / d x of slot k, 24 x 24 row-major (node-major xyz), symmetrised.
  void element_stiffness(int k, const FieldSnapshot& field, const double* x, double* K) const;

 private:
  struct GaussPoint {
    double weight;                 // det J0 (mm^3)
    std::array<double, 8> shape;   // N_a
    std::array<double, 8> pull;    // kPa per T per mm: M . grad N_a, scaled from A/m to kPa/T
  };
  struct Element {
    int mesh_element;
    Hex nodes;
    std::array<GaussPoint, 8> points;
  };
  // Position x_g and the magnetization carried by the deformation, F_g M, at point g.
  static void gather_positions(const Element& el, const double* x, double* xe);  // 24, node-major
  static void point_state(const GaussPoint& p, const double* xe, Vec3& xg, Vec3& fm);
  std::vector<Element> elements_;
  std::vector<int> slot_;
  std::vector<int> incidence_start_, incidence_;  // per node: slot * 8 + a
};

}  // namespace metachron

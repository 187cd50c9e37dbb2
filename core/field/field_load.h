#pragma once
// The magnetic load of a field that varies in space (docs/model.md §7.5). With B evaluated at the
// deformed position of each quadrature point, U_e = -sum_g w_g (F_g M) . B(x_g) is no longer linear
// in the node positions, so the nodal forces
//   f_b = sum_g w_g [ (M . grad N_b) B(x_g) + N_b (grad B)(x_g) (F_g M) ]
// carry the gradient (body-force) term and depend on the configuration. Two passes, as the
// volume term: element forces into a buffer (parallel over the magnetic elements), then a
// gather per node in a fixed order, so the result does not depend on the thread count.
#include <array>
#include <cstdint>
#include <vector>

#include "core/field/field_source.h"
#include "core/mesh/hex_mesh.h"
#include "core/util/simd.h"

namespace metachron {

// The sources' field at each Gauss point, sampled once and carried to nearby positions by its
// gradient (explicit solvers: docs/fields.md, "Cost"). A point's sample is used while the point
// is within `reach` of where it was sampled, positions taken in the frame of the sources' common
// translation since the cache's epoch (a magnet dragged along a path moves that frame: the
// field is the same function of the position relative to it); any other change of the sources'
// pose (a turn, a ramp, a source switched on, sources moving apart) starts a new epoch. The
// error is second order in the reach for B and first order for its gradient. It lives in the
// force workspace: the compiled model stays immutable.
struct FieldCache {
  struct Point {
    Vec3 x;  // where it was sampled, in the epoch's frame
    FieldValue v;
    std::uint64_t epoch = 0;
  };
  bool enabled = false;
  double reach = 0;  // mm (field.source_reach_m)
  std::vector<Point> points;  // slot * 8 + Gauss point
  FieldSnapshot pose;         // the sources at the epoch's start
  Vec3 shift;                 // their common translation since
  std::uint64_t epoch = 0;    // 0: none yet
  bool stale = true;          // the next evaluation starts a new epoch (checkpoints)
  // Once per force evaluation, by one thread, before the element loop.
  void begin(const FieldSnapshot& now);
};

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
  // With a cache (enabled, begun for `field`), B at each point comes from it (FieldCache).
  void element_forces(const FieldSnapshot& field, const double* x, double* scratch, int& bad,
                      FieldCache* cache = nullptr) const;
  bool element_force(int k, const FieldSnapshot& field, const double* x, double* out,
                     FieldCache* cache = nullptr) const;
  int point_count() const { return 8 * element_count(); }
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

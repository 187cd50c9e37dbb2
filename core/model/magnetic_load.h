#pragma once
// Hard-magnetic dead loads (docs/model.md §7.1): U = -int (F M) . B dV0 is linear in the
// positions, so the nodal force is f_a = B (sum_e M_e . int grad N_a dV) — the same direction as the
// uniform applied field B, with a per-node weight fixed at compile time.
#include <vector>

#include "core/mesh/hex_mesh.h"
#include "core/field/field_source.h"
#include "core/scene/scene.h"

namespace metachron {

class MagneticLoad {
 public:
  MagneticLoad() = default;
  // element_magnetization in A/m (zero = not magnetic); mesh in mm.
  MagneticLoad(const HexMesh& mesh, const std::vector<Vec3>& element_magnetization);

  // Weight q_a in mN per tesla: f_a = q_a B.
  const std::vector<double>& weight() const { return q_; }
  void add_forces(const Vec3& field_t, double* f) const;
  std::vector<int> active_nodes() const;

 private:
  std::vector<double> q_;
  std::vector<int> active_;  // nodes with q != 0
};

// The largest rate (rad/ms) at which the uniform field or any source's program turns: the
// constant rate, or the fastest segment or table interval of a program.
double fastest_turn_rate(const FieldProgram& field, const FieldSources& sources);

// Field vector (tesla) of a rotating-field program at time t (ms), and its angle (rad).
double field_angle(const FieldProgram& field, double t);
Vec3 field_vector(const FieldProgram& field, double t);

}  // namespace metachron

#include "core/model/magnetic_load.h"

#include <cmath>

#include "core/model/hex8.h"
#include "core/util/units.h"

namespace metachron {

MagneticLoad::MagneticLoad(const HexMesh& mesh, const std::vector<Vec3>& mag) : q_(mesh.node_count(), 0.0) {
  for (int e = 0; e < mesh.element_count(); ++e) {
    const Vec3& M = mag[e];
    if (M.x == 0 && M.y == 0 && M.z == 0) continue;
    hex8::Nodes xs;
    for (int a = 0; a < 8; ++a) xs[a] = mesh.nodes[mesh.elements[e][a]];
    hex8::Gradient g;
    hex8::volume_gradient(xs, g);  // = int grad N_a dV at the reference (exact)
    for (int a = 0; a < 8; ++a)
      // (A/m) * T = Pa -> kPa; times mm^2 -> mN.
      q_[mesh.elements[e][a]] += units::kStressPerPa * dot(M, g[a]);
  }
  for (int i = 0; i < mesh.node_count(); ++i)
    if (q_[i] != 0) active_.push_back(i);
}

void MagneticLoad::add_forces(const Vec3& B, double* f) const {
  for (int i : active_) {
    f[3 * i] += q_[i] * B.x;
    f[3 * i + 1] += q_[i] * B.y;
    f[3 * i + 2] += q_[i] * B.z;
  }
}

std::vector<int> MagneticLoad::active_nodes() const { return active_; }

double field_angle(const FieldProgram& field, double t) {
  return field.initial_angle_rad + (field.clockwise ? -1.0 : 1.0) * field.rate_rad_per_ms * t;
}

Vec3 field_vector(const FieldProgram& field, double t) {
  const double phi = field_angle(field, t);
  return {field.magnitude_t * std::cos(phi), 0.0, field.magnitude_t * std::sin(phi)};
}

}  // namespace metachron

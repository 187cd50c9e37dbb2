#include "core/model/magnetic_load.h"

#include <algorithm>
#include <cmath>

#include "core/mesh/hex8.h"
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

namespace {
double program_rate(const MotionProgram& p) {
  double r = 0;
  for (const auto& s : p.segments)
    if (s.duration_ms > 0) r = std::max(r, std::abs(s.turn_rad) / s.duration_ms);
  const auto& t = p.table;
  for (size_t k = 1; k < t.angle_rad.size() && k < t.time_ms.size(); ++k)
    r = std::max(r, std::abs(t.angle_rad[k] - t.angle_rad[k - 1]) / (t.time_ms[k] - t.time_ms[k - 1]));
  return r;
}
}  // namespace

double fastest_turn_rate(const FieldProgram& field, const FieldSources& sources) {
  double r = field.program.empty() ? field.rate_rad_per_ms : program_rate(field.program);
  for (const FieldSource& s : sources.sources()) r = std::max(r, program_rate(s.program));
  return r;
}

double field_angle(const FieldProgram& field, double t) {
  const double tau = std::max(0.0, t - field.start_ms);
  if (!field.program.empty())
    return field.initial_angle_rad + (field.clockwise ? -1.0 : 1.0) * motion_at(field.program, {}, tau).angle_rad;
  return field.initial_angle_rad + (field.clockwise ? -1.0 : 1.0) * field.rate_rad_per_ms * tau;
}

Vec3 field_vector(const FieldProgram& field, double t) {
  if (t < field.start_ms) return {};
  const double tau = t - field.start_ms;
  double b = field.magnitude_t * (field.ramp_ms > 0 && tau < field.ramp_ms ? tau / field.ramp_ms : 1.0);
  if (!field.program.empty()) b *= motion_at(field.program, {}, tau).scale;
  const double phi = field_angle(field, t);
  // In-plane direction (cos phi, 0, sin phi), plane rotated about +x by the tilt.
  const double c = std::cos(phi), s = std::sin(phi);
  if (field.tilt_rad == 0) return {b * c, 0.0, b * s};
  return {b * c, -b * s * std::sin(field.tilt_rad), b * s * std::cos(field.tilt_rad)};
}

}  // namespace metachron

#include "core/observe/frame.h"

#include <cmath>

#include "core/model/magnetic_load.h"

namespace metachron {

double body_rotation(const Model& m, const std::vector<double>& x) {
  if (m.body_nodes.empty()) return 0;
  // 2-D Procrustes: with p the centred reference and q the centred current positions (x, z),
  // the rotation R(phi) maximising sum q . R p has tan phi = sum (p x q)_y' / sum p . q, where
  // (p x q)_y' = p_x q_z - p_z q_x is the x-z plane's counter-clockwise (+x -> +z) cross term.
  Vec3 pc, qc;
  for (int i : m.body_nodes) {
    pc += m.reference[i];
    qc += Vec3(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
  }
  const double inv = 1.0 / m.body_nodes.size();
  pc *= inv;
  qc *= inv;
  double cross = 0, dot_sum = 0;
  for (int i : m.body_nodes) {
    const Vec3 p = m.reference[i] - pc;
    const Vec3 q = Vec3(x[3 * i], x[3 * i + 1], x[3 * i + 2]) - qc;
    cross += p.x * q.z - p.z * q.x;
    dot_sum += p.x * q.x + p.z * q.z;
  }
  return std::atan2(cross, dot_sum);
}

namespace {
// Frame::cilia[].mean_contact_force and the substrate's, from State::floor_impulse.
void mean_floor_forces(const Model& m, const State& s, Frame& f) {
  const double interval = s.time - s.floor_impulse_from;
  if (s.floor_impulse.size() != s.x.size() || !(interval > 0)) {
    for (auto& c : f.cilia) c.mean_contact_force = c.contact_force;
    f.substrate.mean_contact_force = f.substrate.contact_force;
    return;
  }
  const double* J = s.floor_impulse.data();
  auto impulse = [&](const std::vector<int>& nodes) {
    Vec3 sum;
    for (int i : nodes) sum += Vec3(J[3 * i], J[3 * i + 1], J[3 * i + 2]);
    return sum * (1.0 / interval);
  };
  for (size_t c = 0; c < m.cilia.size(); ++c) f.cilia[c].mean_contact_force = impulse(m.cilia[c].nodes);
  f.substrate.mean_contact_force = impulse(m.body_nodes);
}
}  // namespace

Frame observe(const Model& m, const State& s, std::int64_t index, bool full_state) {
  Frame f;
  f.index = index;
  f.step = s.step;
  f.time = s.time;
  f.field_angle = field_angle(m.field, s.time);
  f.field_time = s.time - m.field.start_ms;
  f.cilia.resize(m.cilia.size());
  for (size_t c = 0; c < m.cilia.size(); ++c) {
    Vec3 tip;
    for (int i : m.cilia[c].tip_nodes) tip += Vec3(s.x[3 * i], s.x[3 * i + 1], s.x[3 * i + 2]);
    f.cilia[c].tip = tip * (1.0 / m.cilia[c].tip_nodes.size());
  }
  if (m.wall.enabled && s.wall.force.size() == s.x.size()) {
    for (size_t c = 0; c < m.cilia.size(); ++c)
      for (int i : m.cilia[c].nodes) {
        const Vec3 fw(s.wall.force[3 * i], s.wall.force[3 * i + 1], s.wall.force[3 * i + 2]);
        f.cilia[c].contact_force += fw;
        f.cilia[c].contact_tangential += Vec3(fw.x, fw.y, 0);
        f.cilia[c].contact_nodes += s.wall.touching[i];
      }
    for (int i : m.body_nodes) {
      const Vec3 fw(s.wall.force[3 * i], s.wall.force[3 * i + 1], s.wall.force[3 * i + 2]);
      f.substrate.contact_force += fw;
      f.substrate.contact_tangential += Vec3(fw.x, fw.y, 0);
      f.substrate.contact_nodes += s.wall.touching[i];
    }
    mean_floor_forces(m, s, f);
  }
  Vec3 c;
  for (int i = 0; i < m.node_count; ++i) c += Vec3(s.x[3 * i], s.x[3 * i + 1], s.x[3 * i + 2]);
  f.centroid = c * (1.0 / m.node_count);
  f.body_rotation = body_rotation(m, s.x);
  if (full_state) f.positions = s.x;
  return f;
}

}  // namespace metachron

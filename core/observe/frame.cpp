#include "core/observe/frame.h"

#include "core/model/magnetic_load.h"

namespace metachron {

Frame observe(const Model& m, const State& s, std::int64_t index, bool full_state) {
  Frame f;
  f.index = index;
  f.step = s.step;
  f.time = s.time;
  f.field_angle = field_angle(m.field, s.time);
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
  }
  Vec3 c;
  for (int i = 0; i < m.node_count; ++i) c += Vec3(s.x[3 * i], s.x[3 * i + 1], s.x[3 * i + 2]);
  f.centroid = c * (1.0 / m.node_count);
  if (full_state) f.positions = s.x;
  return f;
}

}  // namespace metachron

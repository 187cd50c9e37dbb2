#include "core/field/field_program.h"

#include <algorithm>
#include <cmath>

namespace metachron {

namespace {

Vec3 lerp(const Vec3& a, const Vec3& b, double f) { return a + (b - a) * f; }

MotionState segments_at(const MotionProgram& p, const MotionState& own, double tau) {
  double period = 0, whole_turn = 0;
  for (const auto& s : p.segments) period += s.duration_ms, whole_turn += s.turn_rad;
  MotionState st = own;
  if (p.repeat && period > 0 && tau >= period) {
    const double cycles = std::floor(tau / period);
    st.angle_rad += cycles * whole_turn;
    tau -= cycles * period;
  }
  for (const auto& s : p.segments) {
    const bool inside = tau < s.duration_ms;
    const double f = inside ? tau / s.duration_ms : 1.0;
    st.angle_rad += s.turn_rad * f;
    if (s.sets_scale) st.scale += (s.scale_to - st.scale) * f;
    if (s.moves) st.position = lerp(st.position, s.move_to, f);
    if (inside) return st;
    tau -= s.duration_ms;
  }
  return st;
}

MotionState table_at(const MotionTable& t, const MotionState& own, double tau) {
  const auto& ts = t.time_ms;
  // Interval [k-1, k] holding tau, with f its fraction; held outside the table.
  const auto it = std::upper_bound(ts.begin(), ts.end(), tau);
  const size_t k = std::clamp<size_t>(static_cast<size_t>(it - ts.begin()), 1, ts.size() - 1);
  double f = ts.size() < 2 ? 0.0 : (tau - ts[k - 1]) / (ts[k] - ts[k - 1]);
  f = std::clamp(f, 0.0, 1.0);
  const size_t a = ts.size() < 2 ? 0 : k - 1, b = ts.size() < 2 ? 0 : k;
  MotionState st = own;
  if (!t.angle_rad.empty()) st.angle_rad = t.angle_rad[a] + (t.angle_rad[b] - t.angle_rad[a]) * f;
  if (!t.scale.empty()) st.scale = t.scale[a] + (t.scale[b] - t.scale[a]) * f;
  if (!t.position.empty()) st.position = lerp(t.position[a], t.position[b], f);
  return st;
}

}  // namespace

MotionState motion_at(const MotionProgram& p, const MotionState& own, double tau) {
  if (!p.segments.empty()) return segments_at(p, own, std::max(0.0, tau));
  if (!p.table.time_ms.empty()) return table_at(p.table, own, tau);
  return own;
}

void rotation_matrix(const Vec3& u, double angle, double r[3][3]) {
  const double c = std::cos(angle), s = std::sin(angle), v = 1 - c;
  r[0][0] = c + u.x * u.x * v;
  r[0][1] = u.x * u.y * v - u.z * s;
  r[0][2] = u.x * u.z * v + u.y * s;
  r[1][0] = u.y * u.x * v + u.z * s;
  r[1][1] = c + u.y * u.y * v;
  r[1][2] = u.y * u.z * v - u.x * s;
  r[2][0] = u.z * u.x * v - u.y * s;
  r[2][1] = u.z * u.y * v + u.x * s;
  r[2][2] = c + u.z * u.z * v;
}

}  // namespace metachron

#include "core/observe/summary.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

namespace metachron {

void SummaryBuilder::add(const Frame& f) {
  if (!have_first_) {
    first_ = f;
    first_.positions.clear();
    have_first_ = true;
    excursion_.assign(f.cilia.size(), 0.0);
  }
  for (size_t c = 0; c < f.cilia.size() && c < first_.cilia.size(); ++c)
    excursion_[c] = std::max(excursion_[c], norm(f.cilia[c].tip - first_.cilia[c].tip));
  last_ = f;
  last_.positions.clear();
}

Summary SummaryBuilder::finish(const Model& m) const {
  Summary s;
  s.time_step = m.time_step;
  s.stable_time_step = m.stable_time_step;
  s.nodes = m.node_count;
  s.elements = m.mesh.element_count();
  s.cilia = static_cast<int>(m.cilia.size());
  s.threads = m.solver.threads;
  if (!have_first_) return s;
  s.duration = last_.time - first_.time;
  s.steps = last_.step - first_.step;
  s.frames = last_.index - first_.index + 1;
  s.field_cycles = m.field.rate_rad_per_ms * s.duration / (2 * std::numbers::pi);
  s.centroid_start = first_.centroid;
  s.centroid_end = last_.centroid;
  s.displacement_x = last_.centroid.x - first_.centroid.x;
  // A speed per cycle from a fraction of a cycle would mostly be the stroke's phase, not
  // locomotion: reported only over at least one full field cycle (NaN -> null otherwise).
  s.displacement_per_cycle = s.field_cycles >= 1.0 - 1e-9 ? s.displacement_x / s.field_cycles : NAN;
  for (size_t c = 0; c < first_.cilia.size(); ++c) {
    s.tip_start.push_back(first_.cilia[c].tip);
    s.tip_end.push_back(last_.cilia[c].tip);
  }
  s.tip_excursion = excursion_;
  return s;
}

namespace {
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
std::string vec_m(const Vec3& v) {  // mm -> m for the SI outputs
  std::string s = "[";  // piecewise: avoids GCC 12's false -Wrestrict on "literal" + string
  s += num(v.x * 1e-3);
  s += ", ";
  s += num(v.y * 1e-3);
  s += ", ";
  s += num(v.z * 1e-3);
  s += "]";
  return s;
}
}  // namespace

std::string summary_json(const Summary& s) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"solver\": \"" << s.solver << "\",\n";
  o << "  \"threads\": " << s.threads << ",\n";
  o << "  \"nodes\": " << s.nodes << ",\n  \"elements\": " << s.elements << ",\n  \"cilia\": " << s.cilia << ",\n";
  o << "  \"duration_s\": " << num(s.duration * 1e-3) << ",\n";
  o << "  \"steps\": " << s.steps << ",\n  \"frames\": " << s.frames << ",\n";
  o << "  \"time_step_s\": " << num(s.time_step * 1e-3) << ",\n";
  o << "  \"stable_time_step_s\": " << num(s.stable_time_step * 1e-3) << ",\n";
  o << "  \"wall_seconds\": " << num(s.wall_seconds) << ",\n";
  o << "  \"us_per_node_step\": "
    << num(s.steps > 0 && s.nodes > 0 ? s.wall_seconds * 1e6 / (double(s.steps) * s.nodes) : 0.0) << ",\n";
  o << "  \"field_cycles\": " << num(s.field_cycles) << ",\n";
  o << "  \"centroid_start_m\": " << vec_m(s.centroid_start) << ",\n";
  o << "  \"centroid_end_m\": " << vec_m(s.centroid_end) << ",\n";
  o << "  \"displacement_x_m\": " << num(s.displacement_x * 1e-3) << ",\n";
  o << "  \"displacement_per_cycle_mm\": " << num(s.displacement_per_cycle) << ",\n";
  o << "  \"cilia_results\": [";
  for (size_t c = 0; c < s.tip_start.size(); ++c) {
    o << (c ? ",\n" : "\n") << "    {\"cilium\": " << c + 1 << ", \"tip_start_m\": " << vec_m(s.tip_start[c])
      << ", \"tip_end_m\": " << vec_m(s.tip_end[c]) << ", \"tip_excursion_m\": " << num(s.tip_excursion[c] * 1e-3)
      << "}";
  }
  o << (s.tip_start.empty() ? "]\n" : "\n  ]\n");
  o << "}\n";
  return o.str();
}

}  // namespace metachron

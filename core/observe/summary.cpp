#include "core/observe/summary.h"

#include "core/util/bytes.h"
#include "core/util/units.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <string>

namespace metachron {

namespace {
double wrap_pi(double a) { return std::remainder(a, 2 * std::numbers::pi); }  // [-pi, pi]
}  // namespace

void SummaryBuilder::add(const Frame& f) {
  const size_t nc = f.cilia.size();
  if (!have_first_) {
    first_ = f;
    first_.positions.clear();
    have_first_ = true;
    excursion_.assign(nc, 0.0);
    cilium_nodes_sum_.assign(nc, 0.0);
    abs_friction_sum_.assign(nc, 0.0);
    friction_sum_.assign(nc, Vec3{});
    liftoffs_.assign(nc, 0);
    last_wrapped_ = f.body_rotation;
  }
  for (size_t c = 0; c < nc && c < first_.cilia.size(); ++c) {
    excursion_[c] = std::max(excursion_[c], norm(f.cilia[c].tip - first_.cilia[c].tip));
    const CiliumFrame& cf = f.cilia[c];
    cilium_nodes_sum_[c] += cf.contact_nodes;
    friction_sum_[c] += cf.contact_tangential;
    abs_friction_sum_[c] += norm(cf.contact_tangential);
    contact_nodes_sum_ += cf.contact_nodes;
    if (frames_ > 0 && c < last_.cilia.size() && last_.cilia[c].contact_nodes > 0 && cf.contact_nodes == 0)
      ++liftoffs_[c];
  }
  contact_nodes_sum_ += f.substrate.contact_nodes;
  ++frames_;
  // Unwrap: the rotation changes by less than half a turn between frames.
  rotation_ += wrap_pi(f.body_rotation - last_wrapped_);
  last_wrapped_ = f.body_rotation;
  max_rotation_ = std::max(max_rotation_, std::abs(rotation_));
  if (!have_start_ || std::abs(f.field_time) < start_distance_) {
    have_start_ = true;
    start_distance_ = std::abs(f.field_time);
    start_centroid_ = f.centroid;
  }
  last_ = f;
  last_.positions.clear();
}

namespace {
void save_frame(ByteWriter& w, const Frame& f) {
  w.put(f.index);
  w.put(f.step);
  w.put(f.time);
  w.put(f.field_angle);
  w.put(f.field_time);
  w.put_vector(f.cilia);
  w.put(f.substrate);
  w.put(f.centroid);
  w.put(f.body_rotation);
}
void load_frame(ByteReader& r, Frame& f) {
  r.get(f.index);
  r.get(f.step);
  r.get(f.time);
  r.get(f.field_angle);
  r.get(f.field_time);
  r.get_vector(f.cilia);
  r.get(f.substrate);
  r.get(f.centroid);
  r.get(f.body_rotation);
  f.positions.clear();
}
}  // namespace

void SummaryBuilder::save(ByteWriter& w) const {
  w.put(have_first_);
  save_frame(w, first_);
  save_frame(w, last_);
  w.put_vector(excursion_);
  w.put(have_start_);
  w.put(start_distance_);
  w.put(start_centroid_);
  w.put(rotation_);
  w.put(max_rotation_);
  w.put(last_wrapped_);
  w.put(frames_);
  w.put(contact_nodes_sum_);
  w.put_vector(cilium_nodes_sum_);
  w.put_vector(abs_friction_sum_);
  w.put_vector(friction_sum_);
  w.put_vector(liftoffs_);
}

void SummaryBuilder::load(ByteReader& r) {
  r.get(have_first_);
  load_frame(r, first_);
  load_frame(r, last_);
  r.get_vector(excursion_);
  r.get(have_start_);
  r.get(start_distance_);
  r.get(start_centroid_);
  r.get(rotation_);
  r.get(max_rotation_);
  r.get(last_wrapped_);
  r.get(frames_);
  r.get(contact_nodes_sum_);
  r.get_vector(cilium_nodes_sum_);
  r.get_vector(abs_friction_sum_);
  r.get_vector(friction_sum_);
  r.get_vector(liftoffs_);
}

int lifted_cilia(const Summary& s) {
  return static_cast<int>(std::count_if(s.cilium_liftoffs.begin(), s.cilium_liftoffs.end(),
                                        [](std::int64_t k) { return k > 0; }));
}

namespace {
// The implicit solver follows the explicit one where the tips stay on the floor; where they lift
// off it keeps the gait's aggregates but not the tips' paths (docs/solvers.md, "Why the implicit
// tips leave the explicit path"), so a user reading its tips must be told.
// The design mode is not warned: it is a reduced model of its own, with its calibration's warnings.
void warn_implicit_liftoff(const Model& m, Summary& s) {
  if (m.solver.method != SolverMethod::kImplicit || m.solver.mode == SolverMode::kDesign || s.liftoffs == 0) return;
  s.warnings.push_back("IMPLICIT solver on a gait whose tips lift off (" + std::to_string(s.liftoffs) + " lift-offs of " +
                       std::to_string(lifted_cilia(s)) + " of " + std::to_string(s.cilium_liftoffs.size()) +
                       " cilia seen in the frames): through lift-off its tip paths are not the explicit solver's, "
                       "only the crawl is close (docs/solvers.md); check with solver.method=EXPLICIT and "
                       "solver.multi_rate=true");
}
}  // namespace

Summary SummaryBuilder::finish(const Model& m) const {
  Summary s;
  s.time_step = m.time_step;
  s.stable_time_step = m.stable_time_step;
  s.substeps = m.substeps;
  s.fine_time_step = m.fine_time_step;
  s.nodes = m.node_count;
  s.elements = m.mesh.element_count();
  s.cilia = static_cast<int>(m.cilia.size());
  s.threads = m.solver.threads;
  s.mode = m.solver.mode == SolverMode::kDesign ? "DESIGN" : "FAITHFUL";
  if (!have_first_) return s;
  s.duration = last_.time - first_.time;
  s.steps = last_.step - first_.step;
  // The model's time_step is the explicit solver's; the implicit one adapts its own.
  if (m.solver.method == SolverMethod::kImplicit && s.steps > 0) s.time_step = s.duration / static_cast<double>(s.steps);
  s.frames = last_.index - first_.index + 1;
  // Field-on time: from its start (or the first frame) to the last frame.
  const double on = last_.time - std::max(first_.time, m.field.start_ms);
  // With a program, the turns its angle made (pauses count for nothing).
  const double turned = m.field.program.empty()
                            ? m.field.rate_rad_per_ms * std::max(0.0, on)
                            : std::abs(field_angle(m.field, last_.time) - field_angle(m.field, std::max(first_.time, m.field.start_ms)));
  s.field_cycles = m.field.magnitude_t > 0 ? turned / (2 * std::numbers::pi) : 0;
  s.centroid_start = first_.centroid;
  s.centroid_end = last_.centroid;
  s.centroid_field_start = start_centroid_;
  s.displacement_x = last_.centroid.x - first_.centroid.x;
  // A speed per cycle from a fraction of a cycle would mostly be the stroke's phase, not
  // locomotion: reported only over at least one full field cycle (NaN -> null otherwise).
  s.displacement_per_cycle = s.field_cycles >= 1.0 - kFullCycleShortfall
                                 ? (last_.centroid.x - start_centroid_.x) / s.field_cycles
                                 : NAN;
  s.has_body = !m.body_nodes.empty();
  s.clamped = std::find(m.lock_mask.begin(), m.lock_mask.end(), std::uint8_t{7}) != m.lock_mask.end();
  s.body_rotation = rotation_;
  s.max_abs_body_rotation = max_rotation_;
  s.rolled = s.has_body && max_rotation_ > kRolledAngle;
  s.has_contact = m.wall.enabled;
  const double n = static_cast<double>(std::max<std::int64_t>(1, frames_));
  s.mean_contact_nodes = contact_nodes_sum_ / n;
  for (size_t c = 0; c < cilium_nodes_sum_.size(); ++c) {
    s.mean_cilium_contact_nodes.push_back(cilium_nodes_sum_[c] / n);
    s.mean_friction.push_back(friction_sum_[c] * (1.0 / n));
    s.mean_abs_friction.push_back(abs_friction_sum_[c] / n);
  }
  if (s.has_contact) {
    s.cilium_liftoffs = liftoffs_;
    for (std::int64_t k : liftoffs_) s.liftoffs += k;
  }
  warn_implicit_liftoff(m, s);
  s.warnings.insert(s.warnings.end(), m.solver.mode_warnings.begin(), m.solver.mode_warnings.end());
  for (size_t c = 0; c < first_.cilia.size(); ++c) {
    s.tip_start.push_back(first_.cilia[c].tip);
    s.tip_end.push_back(last_.cilia[c].tip);
  }
  s.tip_excursion = excursion_;
  return s;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

namespace {
std::string num(double v) { return json_number(v); }
std::string json_string(const std::string& text) {
  std::string q = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') q += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) ch = ' ';
    q += ch;
  }
  return q + "\"";
}
std::string vec_m(const Vec3& v) {  // mm -> m for the SI outputs
  std::string s = "[";  // piecewise: avoids GCC 12's false -Wrestrict on "literal" + string
  s += num(v.x * units::kMPerLength);
  s += ", ";
  s += num(v.y * units::kMPerLength);
  s += ", ";
  s += num(v.z * units::kMPerLength);
  s += "]";
  return s;
}
}  // namespace

std::string summary_json(const Summary& s) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"complete\": " << (s.complete ? "true" : "false") << ",\n";
  o << "  \"solver\": \"" << s.solver << "\",\n";
  o << "  \"mode\": \"" << s.mode << "\",\n";
  o << "  \"threads\": " << s.threads << ",\n";
  o << "  \"nodes\": " << s.nodes << ",\n  \"elements\": " << s.elements << ",\n  \"cilia\": " << s.cilia << ",\n";
  o << "  \"duration_s\": " << num(s.duration * units::kSPerTime) << ",\n";
  o << "  \"steps\": " << s.steps << ",\n  \"frames\": " << s.frames << ",\n";
  o << "  \"time_step_s\": " << num(s.time_step * units::kSPerTime) << ",\n";
  o << "  \"stable_time_step_s\": " << num(s.stable_time_step * units::kSPerTime) << ",\n";
  if (s.substeps > 1)
    o << "  \"multi_rate\": {\"substeps\": " << s.substeps << ", \"fine_time_step_s\": " << num(s.fine_time_step * units::kSPerTime)
      << ", \"mean_fine_nodes\": " << num(s.mean_fine_nodes) << ", \"missed_touchdowns\": " << s.missed_touchdowns
      << "},\n";
  o << "  \"wall_seconds\": " << num(s.wall_seconds) << ",\n";
  o << "  \"us_per_node_step\": "
    << num(s.steps > 0 && s.nodes > 0 ? s.wall_seconds * 1e6 / (double(s.steps) * s.nodes) : 0.0) << ",\n";
  o << "  \"field_cycles\": " << num(s.field_cycles) << ",\n";
  o << "  \"centroid_start_m\": " << vec_m(s.centroid_start) << ",\n";
  o << "  \"centroid_end_m\": " << vec_m(s.centroid_end) << ",\n";
  o << "  \"displacement_x_m\": " << num(s.displacement_x * units::kMPerLength) << ",\n";
  o << "  \"centroid_field_start_m\": " << vec_m(s.centroid_field_start) << ",\n";
  o << "  \"displacement_per_cycle_mm\": " << num(s.displacement_per_cycle) << ",\n";
  constexpr double kDeg = 180 / std::numbers::pi;
  if (s.has_body)
    o << "  \"rolling\": {\"body_rotation_deg\": " << num(s.body_rotation * kDeg)
      << ", \"max_abs_body_rotation_deg\": " << num(s.max_abs_body_rotation * kDeg)
      << ", \"turns\": " << num(s.body_rotation / (2 * std::numbers::pi))
      << ", \"rolled\": " << (s.rolled ? "true" : "false") << "},\n";
  else
    o << "  \"rolling\": null,\n";
  if (s.has_contact)
    o << "  \"contact\": {\"mean_contact_nodes\": " << num(s.mean_contact_nodes) << ", \"liftoffs\": " << s.liftoffs
      << "},\n";
  else
    o << "  \"contact\": null,\n";
  o << "  \"cilia_results\": [";
  for (size_t c = 0; c < s.tip_start.size(); ++c) {
    o << (c ? ",\n" : "\n") << "    {\"cilium\": " << c + 1 << ", \"tip_start_m\": " << vec_m(s.tip_start[c])
      << ", \"tip_end_m\": " << vec_m(s.tip_end[c]) << ", \"tip_excursion_m\": " << num(s.tip_excursion[c] * units::kMPerLength);
    if (s.has_contact && c < s.mean_friction.size()) {
      const Vec3 f = s.mean_friction[c] * units::kNPerForce;
      o << ", \"mean_contact_nodes\": " << num(s.mean_cilium_contact_nodes[c])
        << ", \"mean_friction_n\": [" << num(f.x) << ", " << num(f.y) << "]"
        << ", \"mean_abs_friction_n\": " << num(s.mean_abs_friction[c] * units::kNPerForce);
      if (c < s.cilium_liftoffs.size()) o << ", \"liftoffs\": " << s.cilium_liftoffs[c];
    }
    o << "}";
  }
  o << (s.tip_start.empty() ? "],\n" : "\n  ],\n");
  o << "  \"warnings\": [";
  for (size_t k = 0; k < s.warnings.size(); ++k) o << (k ? ", " : "") << json_string(s.warnings[k]);
  o << "]\n";
  o << "}\n";
  return o.str();
}

}  // namespace metachron

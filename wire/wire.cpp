#include "wire/wire.h"
#include "core/util/units.h"

#include <cmath>

namespace metachron::wire {

namespace {

// Lengths, times and forces to SI: one factor for all three (core/util/units.h), as in the CSVs.
constexpr double kSi = units::kMPerLength;
static_assert(units::kMPerLength == units::kSPerTime && units::kSPerTime == units::kNPerForce);

void put(const Vec3& v, v1::Vector* out) {
  out->set_x(v.x * kSi);
  out->set_y(v.y * kSi);
  out->set_z(v.z * kSi);
}

Vec3 get(const v1::Vector& v) {
  return {exact_core_from_si(v.x()), exact_core_from_si(v.y()), exact_core_from_si(v.z())};
}

void put(const CiliumFrame& c, v1::CiliumFrame* out) {
  put(c.tip, out->mutable_tip_m());
  put(c.contact_force, out->mutable_contact_force_n());
  put(c.contact_tangential, out->mutable_contact_tangential_n());
  out->set_contact_nodes(static_cast<std::uint32_t>(std::max(0, c.contact_nodes)));
  put(c.mean_contact_force, out->mutable_mean_contact_force_n());
}

CiliumFrame get(const v1::CiliumFrame& c) {
  CiliumFrame out;
  out.tip = get(c.tip_m());
  out.contact_force = get(c.contact_force_n());
  out.contact_tangential = get(c.contact_tangential_n());
  out.contact_nodes = static_cast<int>(c.contact_nodes());
  out.mean_contact_force = get(c.mean_contact_force_n());
  return out;
}

}  // namespace

namespace {
// The double x with x * factor == value, nearest value / factor: multiplication by a constant
// is monotonic, so the preimages of `value` form a run of consecutive doubles around
// value / factor; walk towards it from the first guess.
double exact_preimage(double value, double factor, double inverse) {
  if (!std::isfinite(value) || value == 0) return value * inverse;
  double x = value * inverse;
  for (int i = 0; i < 8; ++i) {
    const double y = x * factor;
    if (y == value) return x;
    x = std::nextafter(x, y < value ? INFINITY : -INFINITY);
  }
  return value * inverse;
}

// Angles go out in degrees, like every angle the spec takes and the CSVs write.
constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
double exact_rad_from_deg(double deg) { return exact_preimage(deg, kDegPerRad, kRadPerDeg); }
}  // namespace

double exact_core_from_si(double si) { return exact_preimage(si, kSi, units::kLengthPerM); }

void to_proto(const Frame& f, v1::Frame* out) {
  out->set_index(f.index);
  out->set_step(f.step);
  out->set_time_s(f.time * kSi);
  out->set_field_angle_deg(f.field_angle * kDegPerRad);
  out->set_field_time_s(f.field_time * kSi);
  out->set_body_rotation_deg(f.body_rotation * kDegPerRad);
  out->mutable_cilia()->Reserve(static_cast<int>(f.cilia.size()));
  for (const auto& c : f.cilia) put(c, out->add_cilia());
  put(f.substrate, out->mutable_substrate());
  put(f.centroid, out->mutable_centroid_m());
  if (!f.positions.empty()) {
    auto* p = out->mutable_positions_m();
    p->Reserve(static_cast<int>(f.positions.size()));
    for (double q : f.positions) p->AddAlreadyReserved(q * kSi);
  }
}

v1::Frame to_proto(const Frame& f) {
  v1::Frame out;
  to_proto(f, &out);
  return out;
}

Frame from_proto(const v1::Frame& f) {
  Frame out;
  out.index = f.index();
  out.step = f.step();
  out.time = exact_core_from_si(f.time_s());
  out.field_angle = exact_rad_from_deg(f.field_angle_deg());
  out.field_time = exact_core_from_si(f.field_time_s());
  out.body_rotation = exact_rad_from_deg(f.body_rotation_deg());
  out.cilia.reserve(f.cilia_size());
  for (const auto& c : f.cilia()) out.cilia.push_back(get(c));
  out.substrate = get(f.substrate());
  out.centroid = get(f.centroid_m());
  out.positions.reserve(f.positions_m_size());
  for (double q : f.positions_m()) out.positions.push_back(exact_core_from_si(q));
  return out;
}

void to_proto(const Summary& s, v1::JobSummary* out) {
  out->set_duration_s(s.duration * kSi);
  out->set_steps(s.steps);
  out->set_frames(s.frames);
  out->set_time_step_s(s.time_step * kSi);
  out->set_stable_time_step_s(s.stable_time_step * kSi);
  out->set_wall_seconds(s.wall_seconds);
  out->set_field_cycles(s.field_cycles);
  put(s.centroid_start, out->mutable_centroid_start_m());
  put(s.centroid_end, out->mutable_centroid_end_m());
  out->set_displacement_x_m(s.displacement_x * kSi);
  out->set_displacement_per_cycle_mm(s.displacement_per_cycle);
  for (const auto& v : s.tip_start) put(v, out->add_tip_start_m());
  for (const auto& v : s.tip_end) put(v, out->add_tip_end_m());
  for (double e : s.tip_excursion) out->add_tip_excursion_m(e * kSi);
  out->set_solver(s.solver);
  out->set_mode(s.mode);
  out->set_threads(static_cast<std::uint32_t>(std::max(0, s.threads)));
  out->set_nodes(static_cast<std::uint32_t>(std::max(0, s.nodes)));
  out->set_elements(static_cast<std::uint32_t>(std::max(0, s.elements)));
  out->set_cilia(static_cast<std::uint32_t>(std::max(0, s.cilia)));
  put(s.centroid_field_start, out->mutable_centroid_field_start_m());
  out->set_has_body(s.has_body);
  out->set_body_rotation_deg(s.body_rotation * kDegPerRad);
  out->set_max_abs_body_rotation_deg(s.max_abs_body_rotation * kDegPerRad);
  out->set_rolled(s.rolled);
  out->set_has_contact(s.has_contact);
  out->set_mean_contact_nodes(s.mean_contact_nodes);
  for (double n : s.mean_cilium_contact_nodes) out->add_mean_cilium_contact_nodes(n);
  for (const auto& v : s.mean_friction) put(v, out->add_mean_friction_n());
  for (double a : s.mean_abs_friction) out->add_mean_abs_friction_n(a * kSi);
  for (std::int64_t k : s.cilium_liftoffs) out->add_cilium_liftoffs(k);
  for (const auto& w : s.warnings) out->add_warnings(w);
  out->set_summary_json(summary_json(s));
}

std::string job_name(const std::string& id) { return "jobs/" + id; }

std::string parse_job_name(const std::string& name) {
  std::string id = name.starts_with("jobs/") ? name.substr(5) : name;
  if (id.empty() || id.size() > 64) return "";
  for (char c : id)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-')) return "";
  return id;
}

}  // namespace metachron::wire

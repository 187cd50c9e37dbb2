#include "spec/validate.h"

#include "spec/checks.h"
#include "spec/defaults.h"
#include "spec/design_mode.h"
#include "spec/field_sources.h"

#include <cmath>

namespace metachron::spec {

using namespace detail;

namespace {

void validate_material(const v1::Material& m, const std::string& path, Checker& c) {
  if (m.has_shear_modulus_pa()) c.check(path + ".shear_modulus_pa", m.shear_modulus_pa(), positive(1e12));
  if (m.has_lame_lambda_pa()) c.check(path + ".lame_lambda_pa", m.lame_lambda_pa(), positive(1e13));
  if (m.has_density_kg_m3()) c.check(path + ".density_kg_m3", m.density_kg_m3(), positive(1e5));
}

void validate_magnetization(const v1::JobSpec& spec, Checker& c) {
  if (!spec.has_magnetization()) return;
  const auto& m = spec.magnetization();
  c.check("magnetization.magnitude_a_per_m", m.magnitude_a_per_m(), non_negative(1e7));
  using P = v1::Magnetization::PatternCase;
  switch (m.pattern_case()) {
    case P::PATTERN_NOT_SET:
      if (m.magnitude_a_per_m() > 0)
        c.add("magnetization", "no pattern: set one of uniform_angle_deg, wave, per_cilium_deg");
      break;
    case P::kWave:
      c.check("magnetization.wave.wave_vector_rad_per_m", m.wave().wave_vector_rad_per_m(),
              magnitude(1e6));
      break;
    case P::kPerCiliumDeg:
      // Item types and finiteness: validate_numbers; the length needs the mesh (translation).
      if (m.per_cilium_deg().values_size() == 0)
        c.add("magnetization.per_cilium_deg", "empty list: give one angle (deg) per cilium");
      if (m.per_cilium_deg().values_size() > 100000)
        c.add("magnetization.per_cilium_deg",
              std::to_string(m.per_cilium_deg().values_size()) + " angles; at most 100000 (one per cilium)");
      break;
    case P::kUniformAngleDeg:
      break;
  }
}

void validate_field(const v1::JobSpec& spec, Checker& c) {
  if (!spec.has_field()) return;
  const auto& f = spec.field();
  c.check("field.magnitude_t", f.magnitude_t(), non_negative(10));
  c.check("field.rotation_rate_deg_per_s", f.rotation_rate_deg_per_s(), non_negative(1e6));
  c.check("field.initial_angle_deg", f.initial_angle_deg(), magnitude(1e6));
  c.check("field.ramp_time_s", f.ramp_time_s(), non_negative(kMaxDurationS));
  c.check("field.tilt_deg", f.tilt_deg(), magnitude(90));
  c.check("field.start_time_s", f.start_time_s(), non_negative(kMaxDurationS));
  validate_field_program_and_sources(f, c);
  if (f.source_reach_m() != 0) {
    c.check("field.source_reach_m", f.source_reach_m(), non_negative(1e-4));
    if (f.sources_size() == 0)
      c.add("field.source_reach_m", format_number(f.source_reach_m()) +
                                        " without field.sources: the reach is the sources' cache (allowed 0 without sources)");
    else if (spec.solver().method() == v1::Solver::IMPLICIT)
      c.add("field.source_reach_m", format_number(f.source_reach_m()) +
                                        " with solver.method=IMPLICIT: its Newton tangent needs the field itself "
                                        "(allowed 0 with IMPLICIT; 0 .. 1e-4 m with EXPLICIT)");
  }
}

void validate_node_box(const v1::NodeBox& box, const std::string& path, Checker& c) {
  check_bounds(box.min_m(), box.max_m(), path + ".min_m", path + ".max_m", c);
}

constexpr int kMaxMaterialRegions = 64;

void validate_material_regions(const v1::JobSpec& spec, Checker& c) {
  const auto& regions = spec.materials().regions();
  if (regions.empty()) return;
  if (regions.size() > kMaxMaterialRegions) {
    c.add("materials.regions", std::to_string(regions.size()) + " regions; at most " +
                                   std::to_string(kMaxMaterialRegions));
    return;
  }
  const auto& geometry = spec.geometry();
  if (geometry.has_lammps_data() &&
      (geometry.lammps_data().has_use_file_coefficients() ? geometry.lammps_data().use_file_coefficients()
                                                          : defaults::kUseFileCoefficients))
    c.add("materials.regions", "with geometry.lammps_data.use_file_coefficients=true the file's springs carry its "
                               "own moduli (allowed: regions with use_file_coefficients=false, or none)");
  for (int i = 0; i < regions.size(); ++i) {
    const std::string path = "materials.regions[" + std::to_string(i) + "]";
    validate_node_box(regions[i].box(), path + ".box", c);
    validate_material(regions[i].material(), path + ".material", c);
    const auto& m = regions[i].material();
    if (!m.has_shear_modulus_pa() && !m.has_lame_lambda_pa() && !m.has_density_kg_m3())
      c.add(path + ".material", "sets nothing: give shear_modulus_pa, lame_lambda_pa or density_kg_m3");
  }
}

// Each box is a pass over every node when the model is built: a list this long is a mistake,
// and a longer one would hold a worker for minutes (docs/service.md, "Limits").
constexpr int kMaxConstraintBoxes = 1000;

void validate_constraints(const v1::JobSpec& spec, Checker& c) {
  const auto& k = spec.constraints();
  if (k.clamped_size() > kMaxConstraintBoxes)
    c.add("constraints.clamped", std::to_string(k.clamped_size()) + " boxes; at most " +
                                     std::to_string(kMaxConstraintBoxes));
  if (k.locks_size() > kMaxConstraintBoxes)
    c.add("constraints.locks",
          std::to_string(k.locks_size()) + " locks; at most " + std::to_string(kMaxConstraintBoxes));
  if (k.clamped_size() > kMaxConstraintBoxes || k.locks_size() > kMaxConstraintBoxes) return;
  for (int i = 0; i < k.clamped_size(); ++i)
    validate_node_box(k.clamped(i), "constraints.clamped[" + std::to_string(i) + "]", c);
  for (int i = 0; i < k.locks_size(); ++i) {
    const std::string path = "constraints.locks[" + std::to_string(i) + "]";
    validate_node_box(k.locks(i).nodes(), path + ".nodes", c);
    if (!k.locks(i).x() && !k.locks(i).y() && !k.locks(i).z())
      c.add(path, "locks no axis: set at least one of x, y, z to true");
  }
}

constexpr unsigned kMaxReplicas = 64;
// The explicit solvers' lowest mollified slip speed: at 0.03 m/s a floor node of the decks' tips
// (~0.01 mg) under 0.1 mN is damped at 2 mu F_n/(eps_v m) ~ 7e5 /s, 0.4 per 0.63-us floor step.
constexpr double kMinExplicitSlipVelocity = 0.03;

void validate_replicas(const v1::Solver& s, Checker& c) {
  if (s.replicas() > kMaxReplicas)
    c.add("solver.replicas", std::to_string(s.replicas()) + " must be <= " + std::to_string(kMaxReplicas) +
                                 " (allowed 0..64; 0 or 1 = one run)");
  else if (s.replicas() > 1 && s.mode() == v1::Solver::DESIGN)
    c.add("solver.replicas", std::to_string(s.replicas()) +
                                 " with solver.mode=DESIGN: the design mode is deterministic, every replica would be "
                                 "the same run (allowed 0 or 1 with DESIGN)");
  else if (s.replicas() > 1 && !(s.temperature_j() > 0))
    c.add("solver.replicas", std::to_string(s.replicas()) +
                                 " without noise (solver.temperature_j 0): every replica would be the same run "
                                 "(allowed 0 or 1 without noise; up to 64 with solver.temperature_j > 0)");
}

void validate_solver_output(const v1::JobSpec& spec, Checker& c) {
  const auto& s = spec.solver();
  const bool duration_ok = c.require("solver.duration_s", s.duration_s(), positive(kMaxDurationS),
                                     "the simulated time in s");
  const bool dt_ok = c.check("solver.time_step_s", s.time_step_s(), non_negative(kMaxTimeStepS));
  if (duration_ok && dt_ok && s.time_step_s() > 0 && s.duration_s() / s.time_step_s() > kMaxSteps)
    c.add("solver.time_step_s", format_number(s.time_step_s()) + " s over " +
                                    format_number(s.duration_s()) + " s is " +
                                    format_number(s.duration_s() / s.time_step_s()) +
                                    " steps, more than " + format_number(kMaxSteps));
  c.check("solver.drag_time_s", s.drag_time_s(), non_negative(kMaxDurationS));
  c.check("solver.temperature_j", s.temperature_j(), non_negative(1e-3));
  // The decks' thermostat is what detaches the tips from the adhesive floor (docs/validation.md);
  // backward Euler with steps 1e4-1e5 times the contact's time scale damps that noise away, so
  // an IMPLICIT run would silently lose it.
  if (s.method() == v1::Solver::IMPLICIT && s.temperature_j() > 0)
    c.add("solver.temperature_j", format_number(s.temperature_j()) +
                                    " J with solver.method=IMPLICIT: the implicit solver has no "
                                    "thermostat (allowed 0 with IMPLICIT; up to 0.001 with EXPLICIT)");
  // An explicit-scale step (a preset's 0.3 us) makes the implicit solver take ~10^8 steps per
  // cycle: days of wall time for what the automatic step does in a minute.
  if (dt_ok && s.method() == v1::Solver::IMPLICIT && s.time_step_s() > 0 && s.time_step_s() < kMinImplicitStepS)
    c.add("solver.time_step_s", format_number(s.time_step_s()) +
                                    " s with solver.method=IMPLICIT is an explicit solver's step (allowed 0 = "
                                    "automatic, or " + format_number(kMinImplicitStepS) + " .. " +
                                    format_number(kMaxTimeStepS) + " s with IMPLICIT)");
  // The mollified friction's slope at rest is a damping rate 2 mu F_n/(eps_v m) per floor node;
  // the explicit step resolves it only at the noise-like slip speeds (docs/contact.md §4.7).
  if (s.method() != v1::Solver::IMPLICIT && spec.contact().wall().enabled() &&
      spec.contact().wall().tangential_model() == v1::Contact::MOLLIFIED_COULOMB &&
      spec.contact().wall().slip_velocity_m_per_s() < kMinExplicitSlipVelocity)
    c.add("contact.wall.slip_velocity_m_per_s",
          format_number(spec.contact().wall().slip_velocity_m_per_s()) +
              " m/s with solver.method=EXPLICIT: below " + format_number(kMinExplicitSlipVelocity) +
              " m/s the mollified friction's damping at rest is faster than an explicit step resolves "
              "(allowed with EXPLICIT: " + format_number(kMinExplicitSlipVelocity) +
              " .. 10 m/s; any slip speed with solver.method=IMPLICIT)");
  if (s.multi_rate() && s.method() == v1::Solver::IMPLICIT)
    c.add("solver.multi_rate", "true with solver.method=IMPLICIT: sub-stepping is for the explicit solver "
                               "(allowed false with IMPLICIT; true or false with EXPLICIT)");
  validate_replicas(s, c);
  if (s.threads() > static_cast<unsigned>(kMaxThreads))
    c.add("solver.threads", std::to_string(s.threads()) + " must be <= " +
                                std::to_string(kMaxThreads) + " (allowed 1..64; 0 = default)");

  const auto& o = spec.output();
  if (o.full_state_every() > kMaxFrames)
    c.add("output.full_state_every", std::to_string(o.full_state_every()) + " must be <= " +
                                         format_number(kMaxFrames) + " (0 = never)");
  if (o.has_frame_interval_s() &&
      c.check("output.frame_interval_s", o.frame_interval_s(), positive(kMaxDurationS)) &&
      duration_ok && s.duration_s() / o.frame_interval_s() > kMaxFrames)
    c.add("output.frame_interval_s",
          format_number(o.frame_interval_s()) + " s over " + format_number(s.duration_s()) +
              " s is " + format_number(s.duration_s() / o.frame_interval_s()) +
              " frames, more than " + format_number(kMaxFrames));
}

constexpr std::size_t kMaxNameChars = 256;
constexpr std::size_t kMaxPresetChars = 64;  // preset names are a few words (metachron presets)

// Labels end up in logs, listings, every ListJobs page and file names: bounded, and no control
// characters (a newline would forge a log line, a NUL cuts the text in C strings).
void validate_label(const std::string& path, const std::string& text, std::size_t max_chars, Checker& c) {
  const std::string allowed = "allowed: printable characters, at most " + std::to_string(max_chars);
  if (text.size() > max_chars) {
    c.add(path, std::to_string(text.size()) + " characters, at most " + std::to_string(max_chars));
    return;
  }
  for (const unsigned char ch : text)
    if (ch < 0x20 || ch == 0x7f) {
      c.add(path, "contains a control character (code " + std::to_string(ch) + "); " + allowed);
      return;
    }
}

// The spec as its mode runs it (resolve_mode).
void validate_resolved(const v1::JobSpec& spec, std::vector<FieldError>& out) {
  validate_numbers(spec, out);
  Checker c(out);
  validate_label("name", spec.name(), kMaxNameChars, c);
  validate_label("preset", spec.preset(), kMaxPresetChars, c);
  validate_geometry(spec, out);
  validate_material(spec.materials().cilia(), "materials.cilia", c);
  validate_material(spec.materials().substrate(), "materials.substrate", c);
  validate_material_regions(spec, c);
  validate_magnetization(spec, c);
  validate_field(spec, c);
  if (spec.gravity().has_g_m_per_s2())
    c.check("gravity.g_m_per_s2", spec.gravity().g_m_per_s2(), magnitude(1e4));
  validate_contact(spec, out);
  validate_constraints(spec, c);
  validate_solver_output(spec, c);
}

}  // namespace

std::vector<FieldError> validate(const v1::JobSpec& spec) {
  std::vector<FieldError> out;
  validate_mode(spec, out);
  if (is_design_mode(spec))
    validate_resolved(resolve_mode(spec), out);
  else
    validate_resolved(spec, out);
  return out;
}

}  // namespace metachron::spec

#include "spec/translate.h"

#include <algorithm>
#include <numbers>

#include "spec/checks.h"
#include "spec/defaults.h"
#include "spec/design_mode.h"
#include "spec/field_sources.h"
#include "spec/file_masses.h"
#include "spec/translate_internal.h"
#include "spec/validate.h"
#include "core/util/units.h"

namespace metachron::spec {

using namespace detail;

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

std::string mesh_extent(const HexMesh& mesh) {
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (const auto& p : mesh.nodes)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  std::string s = "the mesh spans";
  const char* axis = "xyz";
  for (int k = 0; k < 3; ++k)
    s += std::string(k ? "," : "") + " " + axis[k] + " [" + format_number(lo[k] / units::kLengthPerM) +
         ", " + format_number(hi[k] / units::kLengthPerM) + "]";
  return s + " m";
}

// A box that selects nothing is almost always a unit slip (mm for m): report it.
Box placed_bounds(const HexMesh& mesh, const Vec3& offset) {
  Box b{{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
  for (const auto& p : mesh.nodes)
    for (int k = 0; k < 3; ++k) b.lo[k] = std::min(b.lo[k], p[k] + offset[k]), b.hi[k] = std::max(b.hi[k], p[k] + offset[k]);
  return b;
}

NodeSelector selector(const v1::NodeBox& box, const std::string& path, const HexMesh& mesh,
                      std::vector<FieldError>& errors) {
  NodeSelector s{to_box(box)};
  const double tol = defaults::kSelectToleranceM * units::kLengthPerM;
  const bool any = std::any_of(mesh.nodes.begin(), mesh.nodes.end(),
                               [&](const Vec3& p) { return s.box.contains(p, tol); });
  if (!any) errors.push_back({path, "selects no node (" + mesh_extent(mesh) + ")"});
  return s;
}

Constraints translate_constraints(const v1::JobSpec& spec, const GeometryOut& g,
                                  std::vector<FieldError>& errors) {
  Constraints c;
  c.clamped = g.clamps;
  const auto& k = spec.constraints();
  for (int i = 0; i < k.clamped_size(); ++i)
    c.clamped.push_back(selector(k.clamped(i), "constraints.clamped[" + std::to_string(i) + "]",
                                 g.mesh, errors));
  for (int i = 0; i < k.locks_size(); ++i) {
    const auto& l = k.locks(i);
    c.locks.push_back({selector(l.nodes(), "constraints.locks[" + std::to_string(i) + "].nodes",
                                g.mesh, errors),
                       l.x(), l.y(), l.z()});
  }
  return c;
}

FieldProgram translate_field(const v1::Field& f) {
  FieldProgram p;
  p.magnitude_t = f.magnitude_t();  // tesla in the core too
  p.rate_rad_per_ms = f.rotation_rate_deg_per_s() * kRadPerDeg * units::kRatePerHz;
  p.initial_angle_rad = f.initial_angle_deg() * kRadPerDeg;
  p.clockwise = f.clockwise();
  p.start_ms = f.start_time_s() * units::kTimePerS;
  p.ramp_ms = f.ramp_time_s() * units::kTimePerS;
  p.tilt_rad = f.tilt_deg() * kRadPerDeg;
  return p;
}

SolverSettings translate_solver(const v1::Solver& s) {
  SolverSettings o;
  o.method = s.method() == v1::Solver::IMPLICIT ? SolverMethod::kImplicit : SolverMethod::kExplicit;
  o.time_step = s.time_step_s() * units::kTimePerS;
  o.duration = s.duration_s() * units::kTimePerS;
  o.drag_time = s.drag_time_s() * units::kTimePerS;
  o.temperature = s.temperature_j() * units::kEnergyPerJ;
  o.seed = s.seed();
  o.threads = s.threads() == 0 ? 1 : static_cast<int>(s.threads());
  o.multi_rate = s.multi_rate();
  o.replicas = s.replicas() > 1 ? static_cast<int>(s.replicas()) : 1;
  return o;
}

// geometry.lammps_data.mass_source: the file's masses, or re-derived from the densities.
void apply_mass_source(const v1::LammpsData& g, const std::vector<Material>& material,
                       GeometryOut& out) {
  using MS = v1::LammpsData;
  if (!out.file || g.mass_source() == MS::MASS_SOURCE_UNSPECIFIED || g.mass_source() == MS::FILE)
    return;
  rederive_file_masses(*out.file, material, g.mass_source() == MS::DENSITY_QUANTISED);
}

}  // namespace

namespace {

// The translation of a valid spec as its mode runs it (resolve_mode).
Scene translate_resolved(const v1::JobSpec& spec, const TranslateOptions& options) {
  std::vector<FieldError> errors;
  GeometryOut g = translate_geometry(spec, options, errors);
  if (!g.ok) throw SpecError(std::move(errors));

  Scene scene;
  scene.element_magnetization = translate_magnetization(spec, g, errors);
  scene.element_material = translate_materials(spec, g, errors);
  if (g.file_coefficients) apply_mass_source(spec.geometry().lammps_data(), scene.element_material, g);
  scene.constraints = translate_constraints(spec, g, errors);
  if (!errors.empty()) throw SpecError(std::move(errors));

  const auto& off = spec.geometry().placement_offset_m();
  scene.placement_offset = Vec3{off.x(), off.y(), off.z()} * units::kLengthPerM;
  scene.field = translate_field(spec.field());
  if (spec.field().has_program()) scene.field.program = translate_program(spec.field().program());
  if (spec.field().sources_size() > 0) {
    scene.field_sources = translate_field_sources(spec.field(), placed_bounds(g.mesh, scene.placement_offset), options, errors);
    scene.field_source_reach = spec.field().source_reach_m() * units::kLengthPerM;
    if (!errors.empty()) throw SpecError(std::move(errors));
  }
  if (spec.gravity().enabled()) {
    const double g_z = spec.gravity().has_g_m_per_s2() ? spec.gravity().g_m_per_s2()
                                                       : defaults::kGravityMS2;
    scene.gravity = {0, 0, g_z * units::kAccelPerMS2};
  }
  scene.contact = to_contact_settings(spec);
  scene.solver = translate_solver(spec.solver());
  scene.output.frame_interval =
      spec.output().has_frame_interval_s() ? spec.output().frame_interval_s() * units::kTimePerS : 0;
  scene.output.full_state_every = static_cast<int>(spec.output().full_state_every());
  scene.coefficients = g.file_coefficients ? CoefficientSource::kFile : CoefficientSource::kDerived;
  scene.mesh = std::move(g.mesh);
  if (g.file_coefficients) scene.file = std::move(g.file);
  return scene;
}

}  // namespace

Scene to_scene(const v1::JobSpec& spec, const TranslateOptions& options) {
  std::vector<FieldError> errors = validate(spec);
  if (!errors.empty()) throw SpecError(std::move(errors));
  if (!is_design_mode(spec)) return translate_resolved(spec, options);
  Scene scene = translate_resolved(resolve_mode(spec), options);
  scene.solver.mode = SolverMode::kDesign;
  scene.solver.mode_warnings = design_calibration_warnings(spec);
  return scene;
}

}  // namespace metachron::spec

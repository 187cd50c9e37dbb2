// The decks' numbers and the construction of a preset's JobSpec (presets.h). Where a number
// comes from: docs/model.md §10 (decks side by side), §7.4 (patterns), §7.3 (loads);
// docs/contact.md §9 (contact).
#include <cmath>
#include <numbers>
#include <sstream>

#include "spec/defaults.h"
#include "spec/preset_decks.h"

namespace metachron::spec::detail {

namespace {

constexpr double kCiliumLengthM = 4e-3, kCiliumDiameterM = 0.8e-3;
constexpr double kSubstrateThicknessM = 0.8e-3, kSubstrateWidthM = 4e-3, kMarginM = 2e-3;
constexpr double kSingleMeshM = 0.2e-3;  // the reference cilium: 20 layers of 0.2 mm
constexpr double kCarpetMeshM = 0.4e-3;  // the reference robots: 10 layers of 0.4 mm, octagons
constexpr double kSubstrateDensity = 1070;

// (scenario, name, file, cilia, rho_cilia, |B|, start angle, clockwise, relaxation, actuation,
//  dt, kT, g_z, frame interval)
constexpr Deck kDecks[] = {
    {Scenario::kSingle, "single-cilium", "single_cilium/cilium.lam", 1, 2390, 0.04, 0, false, 0,
     24.0, 5e-7, 1e-9, -9.8, 0.05},
    {Scenario::kMetachronal, "metachronal", "metachronal_antiplectic/carpet_8x1.lam", 8, 4000,
     0.048, -90, false, 0, 12.0, 5e-7, 1e-10, +9.8, 0.1},
    {Scenario::kRolling, "rolling", "metachronal_antiplectic/carpet_8x1.lam", 8, 2000, 0.036, 90,
     true, 0.3, 60.0, 3e-7, 1e-9, -9.8, 0.1},
    {Scenario::kCrawling, "crawling", "crawling/robot_20x1.lam", 20, defaults::kCiliaDensityKgM3, 0.018, 90, true, 0.3,
     48.0, 3e-7, 1e-9, -9.8, 0.1},
};

void set_vec(v1::Vec3* v, double x, double y, double z) {
  v->set_x(x);
  v->set_y(y);
  v->set_z(z);
}

// The nodes of the plane {axis} == value (mesh coordinates), as the decks' exact-equality groups.
v1::NodeBox* plane(v1::NodeBox* box, char axis, double value) {
  auto set = [&](v1::Vec3* v) {
    if (axis == 'y') v->set_y(value);
    else v->set_z(value);
  };
  set(box->mutable_min_m());
  set(box->mutable_max_m());
  return box;
}

// Where the deck's mesh sits after its displace_atoms: the imported form applies the deck's
// displacement; the native mesh (slab from x = 0, y = 0; single cilium on the axis at z = 0)
// is shifted so that its coordinates coincide with the deck's.
void geometry(v1::JobSpec& s, const Deck& d, const std::string& dir) {
  auto* g = s.mutable_geometry();
  const bool imported = !dir.empty();
  if (imported) {
    auto* f = g->mutable_lammps_data();
    f->set_path(dir + "/" + d.reference_file);
    f->set_use_file_coefficients(true);
    // The decks' magnetic elements: centroid z <= 4 mm (the cilia); the single cilium: all.
    if (d.scenario != Scenario::kSingle) f->mutable_magnetic_region_max_m()->set_z(4e-3);
    // Rolling runs the metachronal mesh file with half its cilia density: re-derive the masses
    // with the reference recipe instead of carrying the file's (metachronal) ones.
    if (d.scenario == Scenario::kRolling) f->set_mass_source(v1::LammpsData::DENSITY_QUANTISED);
  } else if (d.scenario == Scenario::kSingle) {
    auto* c = g->mutable_single_cilium();
    c->set_length_m(kCiliumLengthM);
    c->set_diameter_m(kCiliumDiameterM);
    c->set_mesh_size_m(kSingleMeshM);
  } else {
    auto* c = g->mutable_carpet();
    c->set_cilia_count(d.cilia);
    c->set_cilium_length_m(kCiliumLengthM);
    c->set_cilium_diameter_m(kCiliumDiameterM);
    c->set_pitch_m(kPitchM);
    c->set_substrate_thickness_m(kSubstrateThicknessM);
    c->set_substrate_width_m(kSubstrateWidthM);
    c->set_substrate_margin_m(kMarginM);
    c->set_mesh_size_m(kCarpetMeshM);
    // Every deck's carpet hangs from its substrate (tips at z = 0); the metachronal one is
    // clamped at the top instead of resting on the floor (constraints below).
    c->set_orientation(v1::Carpet::INVERTED_ON_FLOOR);
    c->set_rows(1);
  }
  // The file's slab spans x 4..40 (88), y 2..6; the native one x 0..36 (84), y 0..4.
  const double nx = imported ? 0 : 4e-3, ny = imported ? 0 : 2e-3;
  auto* off = g->mutable_placement_offset_m();
  switch (d.scenario) {
    case Scenario::kSingle:  // file: axis (4, 4) mm, root z = 1 mm; native: axis (0, 0), root 0
      if (imported) set_vec(off, 0, 0, 0);
      else set_vec(off, 4e-3, 4e-3, 1e-3);
      break;
    case Scenario::kMetachronal: set_vec(off, 16e-3 + nx, ny, 20e-3); break;
    case Scenario::kRolling: set_vec(off, nx, ny, 2.2e-3); break;
    case Scenario::kCrawling: set_vec(off, nx, ny, 2.3e-3); break;
  }
}

// fix move / setforce of the decks, on the undisplaced mesh coordinates as LAMMPS groups are.
void constraints(v1::JobSpec& s, const Deck& d, bool imported) {
  auto* c = s.mutable_constraints();
  if (d.scenario == Scenario::kSingle) {
    // The file's root plane z = 1 mm (27 nodes); the native single cilium clamps its root
    // plane z = 0 by itself.
    if (imported) c->add_clamped()->mutable_max_m()->set_z(1e-3);
    return;
  }
  // Metachronal: the substrate's top face z == 4.8 mm is held (setforce 0 0 0 with v0 = 0).
  if (d.scenario == Scenario::kMetachronal) plane(c->add_clamped(), 'z', 4.8e-3);
  // The slab's side faces y == 2 and y == 6 mm (native: 0 and 4) get fy = 0: motion in x-z.
  const double y0 = imported ? 2e-3 : 0;
  for (double y : {y0, y0 + kSubstrateWidthM}) {
    auto* lock = c->add_locks();
    plane(lock->mutable_nodes(), 'y', y);
    lock->set_y(true);
  }
}

// pair granular / fix wall/gran dmt ... tangential mindlin_rescale NULL 1.0 1 damping
// mass_velocity (robots, docs/contact.md §9); the reference trajectories match the 2021-2022 LAMMPS
// friction cap and the 23Jun2022 wall coefficients.
template <class Law>
void dmt(Law* l, double e_pa, double nu, double gamma) {
  l->set_enabled(true);
  l->set_normal_model(v1::Contact::DMT);
  l->set_youngs_modulus_pa(e_pa);
  l->set_poisson_ratio(nu);
  l->set_cohesion_j_per_m2(gamma);
  l->set_damping_model(v1::Contact::MASS_VELOCITY);
  l->set_normal_damping(1e4);  // eta_n0 = 10 per ms
  l->set_tangential_model(v1::Contact::MINDLIN_RESCALE);
  l->set_tangential_stiffness(0);  // NULL: 8 G_eff
  l->set_tangential_damping_ratio(1);
  l->set_friction_coefficient(1);
  l->set_legacy_friction_cap(true);
}

void contact(v1::JobSpec& s, const Deck& d) {
  if (d.scenario == Scenario::kSingle) return;  // the deck's contact is commented out
  auto* c = s.mutable_contact();
  c->set_node_diameter_m(defaults::kNodeDiameterM);
  c->set_excluded_bond_hops(defaults::kExcludedBondHops);  // special_bonds lj/coul 0 0 1
  if (d.scenario == Scenario::kMetachronal) {
    // pair gran/hooke/history 8000 8000 0.0 30.0 1 1; no wall.
    auto* l = c->mutable_self();
    l->set_enabled(true);
    l->set_normal_model(v1::Contact::HOOKE);
    l->set_normal_stiffness(8000);
    l->set_damping_model(v1::Contact::MASS_VELOCITY);
    l->set_normal_damping(0);
    l->set_tangential_model(v1::Contact::HOOKE_HISTORY);
    l->set_tangential_stiffness(8000);
    l->set_tangential_damping_per_s(3e4);  // 30 per ms
    l->set_friction_coefficient(1);
    return;
  }
  auto* w = c->mutable_wall();
  dmt(w, 1.5e9, 0.44, 1.5);
  w->set_height_m(2e-3);  // zplane 2.0 (placed coordinates)
  w->set_legacy_wall_stiffness(true);
  dmt(c->mutable_self(), 185e3, 0.49, 0.01);
}

void materials(v1::JobSpec& s, const Deck& d) {
  auto* c = s.mutable_materials()->mutable_cilia();
  c->set_shear_modulus_pa(defaults::kCiliaShearModulusPa);
  c->set_lame_lambda_pa(defaults::kCiliaLameLambdaPa);
  c->set_density_kg_m3(d.cilia_density);
  auto* b = s.mutable_materials()->mutable_substrate();
  b->set_shear_modulus_pa(defaults::kSubstrateShearModulusPa);
  b->set_lame_lambda_pa(defaults::kSubstrateLameLambdaPa);
  b->set_density_kg_m3(kSubstrateDensity);
}

void magnetization(v1::JobSpec& s, const PresetDef& p) {
  auto* m = s.mutable_magnetization();
  m->set_magnitude_a_per_m(kMagnetizationAPerM);
  if (p.scenario == Scenario::kSingle) {
    m->set_uniform_angle_deg(p.theta0_deg);
    return;
  }
  m->mutable_wave()->set_theta0_deg(p.theta0_deg);
  m->mutable_wave()->set_wave_vector_rad_per_m(p.step_deg * std::numbers::pi / 180 / kPitchM);
}

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

}  // namespace

const Deck& deck(Scenario s) {
  for (const auto& d : kDecks)
    if (d.scenario == s) return d;
  return kDecks[0];  // unreachable: every scenario has a deck
}

v1::JobSpec build_preset(const PresetDef& p, const std::string& dir) {
  const Deck& d = deck(p.scenario);
  const bool imported = !dir.empty();
  v1::JobSpec s;
  s.set_name(std::string(p.name) + (imported ? " (reference mesh)" : ""));
  s.set_preset(p.name);
  geometry(s, d, dir);
  materials(s, d);
  magnetization(s, p);
  auto* f = s.mutable_field();
  f->set_magnitude_t(d.field_t);
  f->set_rotation_rate_deg_per_s(kRotationRateDegPerS);
  f->set_initial_angle_deg(d.initial_angle_deg);
  f->set_clockwise(d.clockwise);
  f->set_start_time_s(d.start_s);
  s.mutable_gravity()->set_enabled(true);
  s.mutable_gravity()->set_g_m_per_s2(d.gravity_m_s2);
  contact(s, d);
  constraints(s, d, imported);
  auto* v = s.mutable_solver();
  v->set_method(v1::Solver::EXPLICIT);
  // The deck's step for its own mesh; a native mesh has its own stability limit (automatic).
  v->set_time_step_s(imported ? d.time_step_s : 0);
  v->set_duration_s(d.start_s + d.actuation_s);
  v->set_drag_time_s(kDragTimeS);
  v->set_temperature_j(d.temperature_j);
  v->set_seed(kSeed);
  s.mutable_output()->set_frame_interval_s(d.frame_interval_s);
  return s;
}

std::string describe_preset(const PresetDef& p) {
  const Deck& d = deck(p.scenario);
  const double mb = kMagnetizationAPerM * d.field_t;
  std::ostringstream o;
  switch (p.scenario) {
    case Scenario::kSingle:
      o << "Clamped single cilium (diameter 0.8 x 4 mm, density " << num(d.cilia_density) << "), magnetization "
        << num(p.theta0_deg) << " deg (" << (p.theta0_deg == 90 ? "along the axis" :
                                             p.theta0_deg == 0 ? "across the axis, +x" : "from +x")
        << "). Paper Fig. 2 (tip path).";
      break;
    case Scenario::kMetachronal:
      o << "8-cilium carpet hanging from its clamped substrate (the deck's upside-down model, "
           "gravity +z), density "
        << num(d.cilia_density) << "; "
        << (p.step_deg > 0 ? "symplectic" : "antiplectic") << " wave theta_i = " << num(p.theta0_deg)
        << (p.step_deg > 0 ? " + " : " - ") << num(std::abs(p.step_deg))
        << " deg (i-1), k = " << num(p.step_deg * std::numbers::pi / 180 / kPitchM)
        << " rad/m (wavelength " << num(360 / std::abs(p.step_deg)) << " d); Hooke contact "
           "between cilia. Paper Fig. 3 (the wave travels "
        << (p.step_deg > 0 ? "+x" : "-x") << ").";
      break;
    case Scenario::kRolling:
      o << "Free 8-cilium robot on the floor (cilia density " << num(d.cilia_density)
        << ": the metachronal mesh with "
           "re-derived masses), antiplectic theta_i = 225 - 42.5 deg (i-1); DMT floor and self "
           "contact. Paper: rolling.";
      break;
    case Scenario::kCrawling: {
      const double n = p.step_deg == 0 ? 0 : 180 / std::abs(p.step_deg);
      o << "20-cilium robot crawling on the floor (cilia density " << num(d.cilia_density) << "), theta_i = "
        << num(p.theta0_deg) << (p.step_deg < 0 ? " - " : " + ") << num(std::abs(p.step_deg))
        << " deg (i-1)";
      if (n > 0)
        o << ": files' k = " << (p.step_deg < 0 ? "-" : "+") << "pi/(" << num(n) << "d) = "
          << num(p.step_deg * std::numbers::pi / 180 / kPitchM) << " rad/m (wavelength "
          << num(2 * n) << " d); the paper's label " << p.paper_label << ", k = "
          << (p.step_deg < 0 ? "-" : "+") << "2pi/(" << num(n) << "d) = "
          << num(2 * p.step_deg * std::numbers::pi / 180 / kPitchM) << " rad/m";
      else
        o << ": uniform (k = 0)";
      o << "; DMT floor and self contact.";
      if (std::string(p.name) == "crawl-anti-6d") o << " Paper: the fastest, about 2.5 mm per cycle.";
      break;
    }
  }
  o << " M.B = " << num(mb) << " Pa (" << num(kMagnetizationAPerM / 1e3) << " kA/m x "
    << num(d.field_t * 1e3) << " mT); field from " << num(d.initial_angle_deg) << " deg, "
    << (d.clockwise ? "clockwise" : "counter-clockwise") << ", " << num(kRotationRateDegPerS) << " deg/s (0.00008333 rev/ms, 12.0005 s period)";
  if (d.start_s > 0) o << ", after " << num(d.start_s) << " s of gravity-only relaxation";
  const double cycles = d.actuation_s / 12.0;
  o << "; " << num(d.actuation_s) << " s (" << num(cycles) << (cycles == 1 ? " cycle)." : " cycles).");
  return o.str();
}

}  // namespace metachron::spec::detail

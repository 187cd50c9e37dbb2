// Contact laws in core units (mm, mg, ms: modulus kPa, stiffness N/m = mN/mm, rates 1/ms).
// Unit factors of the model-dependent fields follow the law each model implies (contact_law.h).
#include "spec/defaults.h"
#include "spec/translate.h"
#include "core/util/units.h"

namespace metachron::spec {

namespace {

using C = v1::Contact;
namespace ct = contact;

ct::NormalModel normal(C::NormalModel m) {
  switch (m) {
    case C::HOOKE: return ct::NormalModel::kHooke;
    case C::HERTZ: return ct::NormalModel::kHertz;
    case C::HERTZ_MATERIAL: return ct::NormalModel::kHertzMaterial;
    case C::JKR: return ct::NormalModel::kJkr;
    case C::COHESIVE_ZONE: return ct::NormalModel::kCohesiveZone;
    default: return ct::NormalModel::kDmt;  // DMT and unspecified (the decks')
  }
}
ct::DampingModel damping(C::DampingModel m) {
  switch (m) {
    case C::VELOCITY: return ct::DampingModel::kVelocity;
    case C::VISCOELASTIC: return ct::DampingModel::kViscoelastic;
    case C::TSUJI: return ct::DampingModel::kTsuji;
    default: return ct::DampingModel::kMassVelocity;
  }
}
ct::TangentialModel tangential(C::TangentialModel m) {
  switch (m) {
    case C::LINEAR_NOHISTORY: return ct::TangentialModel::kLinearNoHistory;
    case C::LINEAR_HISTORY:
    case C::HOOKE_HISTORY: return ct::TangentialModel::kLinearHistory;
    case C::MINDLIN: return ct::TangentialModel::kMindlin;
    case C::MINDLIN_FORCE: return ct::TangentialModel::kMindlinForce;
    case C::MINDLIN_RESCALE_FORCE: return ct::TangentialModel::kMindlinRescaleForce;
    case C::MOLLIFIED_COULOMB: return ct::TangentialModel::kMollifiedCoulomb;
    default: return ct::TangentialModel::kMindlinRescale;
  }
}

// eta_n0's unit depends on the damping model: kg/s (velocity), 1/s (mass_velocity),
// 1/(m s) (viscoelastic: times a m_eff), dimensionless (tsuji).
double damping_factor(ct::DampingModel m) {
  switch (m) {
    case ct::DampingModel::kVelocity: return units::kMassPerKg / units::kTimePerS;  // kg/s -> mg/ms
    case ct::DampingModel::kMassVelocity: return units::kRatePerHz;
    case ct::DampingModel::kViscoelastic: return units::kRatePerHz / units::kLengthPerM;
    case ct::DampingModel::kTsuji: return 1.0;
  }
  return 1.0;
}

template <class Law>
ContactChoice choice(const Law& law) {  // metachron::ContactChoice
  ContactChoice c;
  c.enabled = law.enabled();
  c.models = {normal(law.normal_model()), damping(law.damping_model()),
              tangential(law.tangential_model()), false, law.legacy_friction_cap()};
  auto& p = c.material;
  p.youngs_modulus = law.youngs_modulus_pa() * units::kStressPerPa;
  p.poisson_ratio = law.poisson_ratio();
  // Hooke: N/m (force per length, = mN/mm); Hertz: Pa (force per area, -> kPa = mN/mm^2).
  p.normal_stiffness = law.normal_stiffness() *
                       (c.models.normal == ct::NormalModel::kHooke ? 1.0 : units::kStressPerPa);
  p.cohesion = law.cohesion_j_per_m2() * units::kEnergyPerAreaPerJM2;
  p.normal_damping = law.normal_damping() * damping_factor(c.models.damping);
  // Linear models: N/m; Mindlin models: Pa (k_t a xi).
  p.tangential_stiffness =
      law.tangential_stiffness() * (ct::linear_tangential(c.models.tangential) ? 1.0 : units::kStressPerPa);
  p.tangential_damping_ratio = law.tangential_damping_ratio();
  p.friction = law.friction_coefficient();

  if (law.tangential_model() == C::HOOKE_HISTORY) {
    c.classic_hooke_history = true;
    c.hooke.kn = law.normal_stiffness();  // N/m = mN/mm
    // 0 = LAMMPS' NULL: k_t = 2/7 k_n (the core applies it).
    if (law.tangential_stiffness() > 0) c.hooke.kt = law.tangential_stiffness();
    c.hooke.gamma_n = law.normal_damping() * units::kRatePerHz;
    c.hooke.gamma_t = law.tangential_damping_per_s() * units::kRatePerHz;
    c.hooke.xmu = law.friction_coefficient();
    c.hooke.dampflag = true;
  }
  return c;
}

}  // namespace

ContactSettings to_contact_settings(const v1::JobSpec& spec) {
  ContactSettings s;
  const auto& k = spec.contact();
  s.wall = choice(k.wall());
  s.wall.height = k.wall().height_m() * units::kLengthPerM;
  s.wall.legacy_wall_stiffness = k.wall().legacy_wall_stiffness();
  s.wall.material.cohesive_length = k.wall().cohesive_zone_length_m() * units::kLengthPerM;
  s.wall.material.agitation_load = k.wall().agitation_load_n() * units::kForcePerN;
  s.wall.material.slip_velocity = k.wall().slip_velocity_m_per_s() * units::kLengthPerM / units::kTimePerS;
  s.self = choice(k.self());
  s.node_diameter =
      (k.has_node_diameter_m() ? k.node_diameter_m() : defaults::kNodeDiameterM) * units::kLengthPerM;
  s.excluded_bond_hops =
      k.has_excluded_bond_hops() ? static_cast<int>(k.excluded_bond_hops()) : defaults::kExcludedBondHops;
  return s;
}

}  // namespace metachron::spec

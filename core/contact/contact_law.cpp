// Compiling material parameters into a ContactLaw (docs/contact.md §2.1-§2.3; the decks' laws §9).
#include <cmath>
#include <numbers>

#include "core/contact/contact_law.h"

namespace metachron::contact {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kFourThirds = 4.0 / 3.0;

bool is_material_model(NormalModel m) {
  return m == NormalModel::kHertzMaterial || m == NormalModel::kDmt || m == NormalModel::kJkr ||
         m == NormalModel::kCohesiveZone;
}
bool is_adhesive(NormalModel m) {
  return m == NormalModel::kDmt || m == NormalModel::kJkr || m == NormalModel::kCohesiveZone;
}

// pair_granular's mix_stiffnessE / mix_stiffnessG (docs/contact.md §2.2).
double mix_youngs(double E1, double E2, double nu1, double nu2) {
  return 1.0 / ((1.0 - nu1 * nu1) / E1 + (1.0 - nu2 * nu2) / E2);
}
double mix_shear(double E1, double E2, double nu1, double nu2) {
  return 1.0 / (2.0 * (2.0 - nu1) * (1.0 + nu1) / E1 + 2.0 * (2.0 - nu2) * (1.0 + nu2) / E2);
}
// Geometric mean; returns an equal pair unchanged so one material reproduces its own numbers
// bit for bit (sqrt(x*x) can differ from x in the last place).
double mix_geom(double x, double y) { return x == y ? x : std::sqrt(x * y); }

// Damping coefficient as pair_granular.cpp stores it: tsuji replaces the restitution
// coefficient by Tsuji's polynomial fit (docs/contact.md §3.4).
double damping_coefficient(const MaterialParams& p, DampingModel damping) {
  if (damping != DampingModel::kTsuji) return p.normal_damping;
  const double e = p.normal_damping;
  // Powers formed as LAMMPS' square/cube/powint do, so the coefficient matches to the bit.
  const double e2 = e * e, e3 = e2 * e, e4 = e2 * e2, e5 = e * e4, e6 = e2 * e4;
  return 1.2728 - 4.2783 * e + 11.087 * e2 - 22.348 * e3 + 27.467 * e4 - 18.022 * e5 +
         4.8218 * e6;
}

bool uses_history(TangentialModel t) {
  return t != TangentialModel::kLinearNoHistory && t != TangentialModel::kMollifiedCoulomb;
}
bool is_mindlin(TangentialModel t) { return !linear_tangential(t) && t != TangentialModel::kMollifiedCoulomb; }

// NULL tangential stiffness of one material with itself: 8 G_eff (docs/contact.md §2.2).
double derived_pair_k_t(const MaterialParams& p) {
  return 8.0 * mix_shear(p.youngs_modulus, p.youngs_modulus, p.poisson_ratio, p.poisson_ratio);
}

}  // namespace

// For a != b this is the documented mixing, not LAMMPS 23Jun2022's implicit init_one() mixing
// (which drops the 4/3 of k_n and takes the geometric mean of the per-type NULL k_t); the decks
// never mix (one pair_coeff * * line).
ContactLaw make_pair_law(const ContactModels& models, const MaterialParams& a,
                         const MaterialParams& b) {
  ContactLaw law;
  law.models = models;
  if (is_material_model(models.normal))
    law.k_n = kFourThirds *
              mix_youngs(a.youngs_modulus, b.youngs_modulus, a.poisson_ratio, b.poisson_ratio);
  else
    law.k_n = mix_geom(a.normal_stiffness, b.normal_stiffness);
  law.jkr_modulus = 0.75 * law.k_n;
  if (is_adhesive(models.normal)) law.cohesion = mix_geom(a.cohesion, b.cohesion);
  if (models.normal == NormalModel::kCohesiveZone) law.cohesive_length = mix_geom(a.cohesive_length, b.cohesive_length);
  law.slip_velocity = mix_geom(a.slip_velocity, b.slip_velocity);
  law.eta_n0 = mix_geom(damping_coefficient(a, models.damping),
                        damping_coefficient(b, models.damping));

  if (uses_history(models.tangential)) {
    const bool a_null = a.tangential_stiffness == 0 && is_mindlin(models.tangential);
    const bool b_null = b.tangential_stiffness == 0 && is_mindlin(models.tangential);
    if (a_null && b_null) {
      law.k_t = 8.0 * mix_shear(a.youngs_modulus, b.youngs_modulus, a.poisson_ratio,
                                b.poisson_ratio);
    } else {
      // One explicit, one derived: each material's own value, then the geometric mean.
      law.k_t = mix_geom(a_null ? derived_pair_k_t(a) : a.tangential_stiffness,
                         b_null ? derived_pair_k_t(b) : b.tangential_stiffness);
    }
  }
  law.tangential_damping_ratio = mix_geom(a.tangential_damping_ratio, b.tangential_damping_ratio);
  law.friction = mix_geom(a.friction, b.friction);
  return law;
}

ContactLaw make_wall_law(const ContactModels& models, const MaterialParams& wall,
                         bool legacy_wall_stiffness) {
  ContactLaw law;
  law.models = models;
  law.inclusive_touch = true;  // fix wall/gran: r^2 <= R^2 (docs/contact.md §3.5)
  const double E = wall.youngs_modulus;
  const double nu = wall.poisson_ratio;
  if (is_material_model(models.normal)) {
    // 23Jun2022 quirk (1 - nu instead of 1 - nu^2) vs the documented infinite-particle limit.
    law.k_n = legacy_wall_stiffness ? kFourThirds * (E / (2.0 * (1.0 - nu)))
                                    : kFourThirds * (E / (2.0 * (1.0 - nu * nu)));
  } else {
    law.k_n = wall.normal_stiffness;
  }
  law.jkr_modulus = 0.75 * law.k_n;
  if (is_adhesive(models.normal)) law.cohesion = wall.cohesion;
  if (models.normal == NormalModel::kCohesiveZone) {
    law.cohesive_length = wall.cohesive_length;
    law.agitation_load = wall.agitation_load;
  }
  law.eta_n0 = damping_coefficient(wall, models.damping);
  if (uses_history(models.tangential)) {
    if (wall.tangential_stiffness == 0 && is_mindlin(models.tangential)) {
      // 23Jun2022 quirk E/4 (2-nu)(1+nu) (dimensionally a modulus, but it is what ran) vs 8 G_eff.
      law.k_t = legacy_wall_stiffness ? E / 4.0 * (2.0 - nu) * (1.0 + nu)
                                      : 8.0 * (E / (4.0 * (2.0 - nu) * (1.0 + nu)));
    } else {
      law.k_t = wall.tangential_stiffness;
    }
  }
  law.tangential_damping_ratio = wall.tangential_damping_ratio;
  law.friction = wall.friction;
  law.slip_velocity = wall.slip_velocity;
  return law;
}

ContactLaw make_hooke_history_law(const HookeHistoryParams& p) {
  ContactLaw law;
  // Normal Hooke with mass_velocity damping (F_n = Kn delta - m_eff gamma_n v_n), history shear.
  law.models = {NormalModel::kHooke, DampingModel::kMassVelocity, TangentialModel::kLinearHistory,
                p.limit_damping};
  law.classic_hooke_history = true;
  law.k_n = p.kn;
  law.eta_n0 = p.gamma_n;
  law.k_t = p.kt ? *p.kt : p.kn * 2.0 / 7.0;                       // LAMMPS NULL
  law.hooke_gamma_t = p.gamma_t ? *p.gamma_t : 0.5 * p.gamma_n;    // LAMMPS NULL
  if (!p.dampflag) law.hooke_gamma_t = 0.0;
  law.friction = p.xmu;
  return law;
}

double pulloff_force(const ContactLaw& law, double R_eff) {
  return law.classic_hooke_history ? 0.0 : adhesion_pulloff(law.models.normal, law.cohesion, R_eff);
}

double jkr_pulloff_overlap(const ContactLaw& law, double R_eff) {
  if (law.classic_hooke_history || law.models.normal != NormalModel::kJkr || R_eff <= 0)
    return 0.0;
  // Contact radius at which F_ne = -3 pi gamma R, and the overlap it belongs to
  // (pair_granular.cpp's pulloff_distance): a^3 = 9 pi gamma R^2/(4 E), delta = a^2/R - 2 sqrt(pi gamma a/E).
  const double E = law.jkr_modulus;
  const double gamma = law.cohesion;
  const double a = std::cbrt(9.0 * kPi * gamma * R_eff * R_eff / (4.0 * E));
  return a * a / R_eff - 2.0 * std::sqrt(kPi * gamma * a / E);
}

bool in_contact(const ContactLaw& law, double delta, double R_eff, bool was_touching) {
  if (!law.classic_hooke_history && law.models.normal == NormalModel::kJkr && was_touching)
    return delta > jkr_pulloff_overlap(law, R_eff);
  // The cohesive zone acts across a gap up to delta_c, touching before or not (no hysteresis).
  if (const double reach = contact_reach(law); reach > 0) return delta > -reach;
  return law.inclusive_touch ? delta >= 0.0 : delta > 0.0;
}

}  // namespace metachron::contact

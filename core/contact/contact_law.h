#pragma once
// Granular contact laws (docs/contact.md; the decks' laws: docs/contact.md §9).
//
// The decomposition is LAMMPS' own (pair_style granular, 23Jun2022): a normal model, a damping
// model and a tangential model. They are composed once into a plain ContactLaw (mixed
// coefficients, no pointers, no virtual calls) and then evaluated per contact by contact_force().
// The classic `pair_style gran/hooke/history` is a separate constructor that goes through the
// same entry point, because its history handling differs in detail (docs/contact.md §5).
//
// Units are the reference's LAMMPS lj units: mm, mg, ms; force mN, modulus kPa,
// surface energy and stiffness N/m (= mN/mm). Rotations are inert (omega == 0, docs/contact.md
// §1.1), so every angular-velocity term is dropped and no torque is reported.
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace metachron::contact {

// kCohesiveZone: DMT inside the contact; outside it the adhesion falls smoothly to zero over a
// separation length instead of jumping (docs/contact.md §3.6; the design mode's wall).
enum class NormalModel { kHooke, kHertz, kHertzMaterial, kDmt, kJkr, kCohesiveZone };
enum class DampingModel { kVelocity, kMassVelocity, kViscoelastic, kTsuji };
enum class TangentialModel {
  kLinearNoHistory,
  kLinearHistory,
  kMindlin,
  kMindlinRescale,
  kMindlinForce,         // LAMMPS "mindlin/force": the history holds the elastic tangential force
  kMindlinRescaleForce,  // LAMMPS "mindlin_rescale/force"
  // The floor only (the design mode's wall): Coulomb friction mollified in the slip velocity,
  // no history, no spring (docs/contact.md §4.7).
  kMollifiedCoulomb,
};

// Which sub-models a law composes. Defaults are the robot decks' (docs/contact.md §9); note that
// LAMMPS itself defaults the damping to viscoelastic when the keyword is omitted
// (docs/contact.md §2.1).
struct ContactModels {
  NormalModel normal = NormalModel::kDmt;
  DampingModel damping = DampingModel::kMassVelocity;
  TangentialModel tangential = TangentialModel::kMindlinRescale;
  bool limit_damping = false;  // LAMMPS `limit_damping`: clamp an attractive total normal force to 0
  // The Coulomb cap of DMT/JKR as the 2021-2022 LAMMPS builds compute it: their F_pulloff in
  // the cap reads a cohesion variable that only the JKR branch assigns, which is zero in
  // practice for DMT, so F_n0 = |F_ne| instead of |F_ne + 2 F_pulloff|. The reference
  // trajectories (crawling_anti_6d/det) match this and not the documented cap
  // (docs/contact.md §4.2).
  bool legacy_friction_cap = false;
};

// One material's coefficients as a `pair_coeff` / `fix wall/gran` line gives them
// (docs/contact.md §2.1).
struct MaterialParams {
  double youngs_modulus = 0;   // E, kPa (hertz/material, dmt, jkr)
  double poisson_ratio = 0;    // nu (material models and the NULL tangential stiffness)
  double normal_stiffness = 0; // k_n given directly (hooke: mN/mm, hertz: mN/mm^2)
  double cohesion = 0;         // gamma, surface energy N/m (dmt, jkr, cohesive zone)
  double cohesive_length = 0;  // delta_c, mm: the gap over which the cohesive zone's adhesion falls
  double agitation_load = 0;   // F_ag, mN: the cohesive zone's load-independent part of each node's cap
  double normal_damping = 0;   // eta_n0; for tsuji: the coefficient of restitution in (0, 1]
  double tangential_stiffness = 0;      // k_t; 0 = NULL (derived, mindlin* + material model only)
  double tangential_damping_ratio = 0;  // x_gamma_t: gamma_t = x_gamma_t * (normal damping prefactor)
  double friction = 0;                  // mu_s
  double slip_velocity = 0;             // eps_v, mm/ms: mollified Coulomb's full-slip speed
};

// The classic pair style `gran/hooke/history Kn Kt gamma_n gamma_t xmu dampflag`
// (docs/contact.md §5).
// Empty optionals are LAMMPS' NULL: Kt = 2/7 Kn, gamma_t = gamma_n / 2.
struct HookeHistoryParams {
  double kn = 0;                   // mN/mm
  std::optional<double> kt;        // mN/mm
  double gamma_n = 0;              // 1/ms (multiplied by m_eff)
  std::optional<double> gamma_t;   // 1/ms (multiplied by m_eff)
  double xmu = 0;                  // Coulomb coefficient
  bool dampflag = true;   // false: gamma_t = 0
  bool limit_damping = false;
};

// Compiled law: everything that does not depend on the contact geometry, computed once.
struct ContactLaw {
  ContactModels models;
  bool classic_hooke_history = false;  // gran/hooke/history semantics (see contact_force.cpp)
  bool inclusive_touch = false;        // wall: contact if r^2 <= R^2 (docs/contact.md §3.5), pair: <
  double k_n = 0;          // hooke: k_n; hertz: k_n per contact radius; material: (4/3) E_eff
  double jkr_modulus = 0;  // E_eff = (3/4) k_n, the modulus in the JKR relations
  double cohesion = 0;     // gamma
  double cohesive_length = 0;  // delta_c (cohesive zone), mm
  double agitation_load = 0;   // F_ag (cohesive zone), mN: added to F_n0 with the zone's window
  double eta_n0 = 0;       // normal damping coefficient (tsuji: polynomial of restitution)
  double k_t = 0;          // linear_history: k_T; mindlin*: k_T per contact radius a
  double tangential_damping_ratio = 0;  // x_gamma_t
  double hooke_gamma_t = 0;             // classic hooke: gamma_t, multiplied by m_eff
  double friction = 0;                  // mu_s (xmu)
  double slip_velocity = 0;             // eps_v (mollified Coulomb), mm/ms
};

// Per-contact history (docs/contact.md §4.3): xi is the tangential displacement, or the tangential
// elastic force for the "/force" variants; a_prev is the contact radius of the last step
// (mindlin_rescale*). All zeros = a fresh contact. Zero it when the contact opens.
struct TangentialHistory {
  double xi[3] = {0, 0, 0};
  double a_prev = 0;
};

// What one evaluation produced, for observables (friction force per cilium, slip counts).
struct ContactForceParts {
  double normal_elastic = 0;   // F_ne (attraction < 0)
  double normal_damping = 0;   // F_damp = -eta * v_n
  double normal_total = 0;     // F_ntot after limit_damping, along n
  double tangential[3] = {0, 0, 0};  // F_t
  double critical_force = 0;   // F_scrit = mu * F_n0, the Coulomb cap
  double contact_radius = 0;   // a
  bool slipped = false;        // the cap was active this step
};

// --- compile (contact_law.cpp) ----------------------------------------------------------------

// Problems with one material + model choice, each "field: value, allowed range"; empty if fine.
// Field names follow the job spec (service.md): the caller prefixes "contact.wall." etc.
std::vector<std::string> validate_all(const MaterialParams& p, const ContactModels& models);
// The first problem, or "" when the parameters are usable.
std::string validate(const MaterialParams& p, NormalModel normal, DampingModel damping,
                     TangentialModel tangential, bool limit_damping = false);
std::vector<std::string> validate_all(const HookeHistoryParams& p);

// Particle-particle law. Equal materials give exactly LAMMPS' pair_coeff coefficients
// (docs/contact.md §2.2); different materials are mixed as pair_granular.rst documents
// (E_eff, G_eff harmonic; everything else geometric). Preconditions: validate() passed for both.
ContactLaw make_pair_law(const ContactModels& models, const MaterialParams& a,
                         const MaterialParams& b);
// Flat wall (infinite radius and mass) with its own coefficients only, as fix wall/gran takes them.
// legacy_wall_stiffness = the 23Jun2022 fix wall/gran formulas (docs/contact.md §2.3):
//   k_n = (4/3) E/(2(1-nu)),  k_t(NULL) = E/4 (2-nu)(1+nu);
// otherwise the documented infinite-particle limit (docs/contact.md §2.3):
//   k_n = (4/3) E/(2(1-nu^2)), k_t(NULL) = 8 E/(4(2-nu)(1+nu)).
ContactLaw make_wall_law(const ContactModels& models, const MaterialParams& wall,
                         bool legacy_wall_stiffness);
ContactLaw make_hooke_history_law(const HookeHistoryParams& p);

// The adhesive pull-off force of a normal model: DMT 4 pi gamma R, JKR 3 pi gamma R, otherwise 0
// (docs/contact.md §3.2, §3.3). The one place it is written; inline, as the force pass uses it.
inline double adhesion_pulloff(NormalModel normal, double cohesion, double R_eff) {
  switch (normal) {
    case NormalModel::kDmt:
    case NormalModel::kCohesiveZone: return 4.0 * std::numbers::pi * cohesion * R_eff;
    case NormalModel::kJkr: return 3.0 * std::numbers::pi * cohesion * R_eff;
    default: return 0.0;
  }
}
// The law's pull-off force (0 for the classic Hooke law, which has no adhesion).
double pulloff_force(const ContactLaw& law, double R_eff);

// Whether the tangential model's spring is linear (linear_history; linear_nohistory, which has
// none) rather than Mindlin's, whose stiffness grows with the contact radius: decides the
// units of the spec's tangential_stiffness (N/m against Pa) and the stick stiffness below.
inline bool linear_tangential(TangentialModel t) {
  return t == TangentialModel::kLinearHistory || t == TangentialModel::kLinearNoHistory;
}
// The stick (tangential spring) stiffness at contact radius a: k_t for linear_history, k_t a for
// the Mindlin models, 0 for linear_nohistory (no spring: the tangential force is damping only)
// (docs/contact.md §4.1).
inline double stick_stiffness(const ContactLaw& law, double a) {
  if (law.models.tangential == TangentialModel::kLinearNoHistory) return 0.0;
  return law.models.tangential == TangentialModel::kLinearHistory ? law.k_t : law.k_t * a;
}
// The cohesive zone's window: 1 at zero gap, 0 at the separation length delta_c and beyond,
// smoothstep between (value and slope continuous at both ends): the fraction of the pull-off
// force still acting across a gap g = -delta >= 0 (docs/contact.md §3.6).
inline double cohesive_window(double gap, double cohesive_length) {
  if (gap <= 0) return 1.0;
  if (gap >= cohesive_length) return 0.0;
  const double s = gap / cohesive_length;
  return 1.0 - s * s * (3.0 - 2.0 * s);
}
// How far below zero overlap a law still acts: delta_c for the cohesive zone, 0 otherwise
// (JKR's hysteresis aside, jkr_pulloff_overlap).
inline double contact_reach(const ContactLaw& law) {
  return !law.classic_hooke_history && law.models.normal == NormalModel::kCohesiveZone ? law.cohesive_length : 0.0;
}
// JKR only: the (negative) overlap down to which a touching pair stays in contact; 0 otherwise.
double jkr_pulloff_overlap(const ContactLaw& law, double R_eff);
// Contact test in terms of the overlap delta = R_i + R_j - r (pair: strict, wall: inclusive).
// JKR keeps a pair that was touching in contact beyond zero overlap (pair_granular.cpp).
bool in_contact(const ContactLaw& law, double delta, double R_eff, bool was_touching);

// --- evaluate (contact_force.cpp) -------------------------------------------------------------

// Force on "this" body from one contact: f_out = F_ntot n + F_t (docs/contact.md §3, §4).
//   delta    overlap (> 0; JKR may pass a negative one while in_contact() holds)
//   R_eff    R_i R_j/(R_i+R_j); the wall: R_i
//   m_eff    m_i m_j/(m_i+m_j); the wall: m_i
//   n        unit normal from the other body to this one
//   v_rel    v_this - v_other
//   setup_step  the first force call of a run: histories are not advanced (mindlin_rescale's
//               shrink still applies, docs/contact.md §4.3)
// No allocation, no virtual call; h is updated in place.
void contact_force(const ContactLaw& law, double delta, double R_eff, double m_eff,
                   const double n[3], const double v_rel[3], double dt, bool setup_step,
                   TangentialHistory& h, double f_out[3], ContactForceParts* parts = nullptr,
                   double fixed_cap = -1.0);  // >= 0: use this Coulomb cap F_scrit instead

}  // namespace metachron::contact

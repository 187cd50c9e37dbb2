// Contact laws: which parameters each normal/damping/tangential model needs (docs/contact.md §2.1;
// LAMMPS rejects the same combinations, e.g. a default Mindlin stiffness without a material model).
#include "spec/checks.h"
#include "spec/validate.h"

namespace metachron::spec::detail {

namespace {

using C = v1::Contact;

bool material_model(C::NormalModel m) {
  return m == C::HERTZ_MATERIAL || m == C::DMT || m == C::JKR || m == C::COHESIVE_ZONE ||
         m == C::NORMAL_MODEL_UNSPECIFIED;
}

// WallContact and PairContact carry the same law fields; one template checks both.
template <class Law>
void validate_law(const Law& law, const std::string& p, Checker& c) {
  if (!law.enabled()) return;  // parameters of a disabled law are ignored
  const auto normal = law.normal_model();
  if (material_model(normal)) {
    c.require(p + ".youngs_modulus_pa", law.youngs_modulus_pa(), positive(1e13),
              "Young's modulus in Pa (needed by HERTZ_MATERIAL, DMT, JKR)");
    c.check(p + ".poisson_ratio", law.poisson_ratio(), {-1, 0.5, true, true});
  } else {
    c.require(p + ".normal_stiffness", law.normal_stiffness(), positive(1e13),
              "k_n (N/m for HOOKE, Pa for HERTZ)");
  }
  if (c.check(p + ".cohesion_j_per_m2", law.cohesion_j_per_m2(), non_negative(1e3)) &&
      law.cohesion_j_per_m2() > 0 && normal != C::DMT && normal != C::JKR && normal != C::COHESIVE_ZONE &&
      normal != C::NORMAL_MODEL_UNSPECIFIED)
    c.add(p + ".cohesion_j_per_m2", "is used only by the DMT, JKR and COHESIVE_ZONE normal models");

  if (law.damping_model() == C::TSUJI)
    c.check(p + ".normal_damping", law.normal_damping(), positive(1));  // restitution coefficient
  else
    c.check(p + ".normal_damping", law.normal_damping(), non_negative(1e9));

  const auto tangential = law.tangential_model();
  const bool explicit_k = tangential == C::LINEAR_HISTORY;  // HOOKE_HISTORY: 0 = 2/7 k_n
  const bool mindlin = tangential == C::MINDLIN || tangential == C::MINDLIN_RESCALE ||
                       tangential == C::MINDLIN_FORCE || tangential == C::MINDLIN_RESCALE_FORCE ||
                       tangential == C::TANGENTIAL_MODEL_UNSPECIFIED;
  if (c.check(p + ".tangential_stiffness", law.tangential_stiffness(), non_negative(1e13)) &&
      law.tangential_stiffness() == 0) {
    if (explicit_k)
      c.add(p + ".tangential_stiffness", "missing: k_t in N/m is required by " +
                                             C::TangentialModel_Name(tangential));
    else if (mindlin && !material_model(normal))
      c.add(p + ".tangential_stiffness",
            "0 (default: 8 G_eff from E and nu) needs a material normal model (HERTZ_MATERIAL, "
            "DMT or JKR); set k_t in Pa");
  }
  c.check(p + ".tangential_damping_ratio", law.tangential_damping_ratio(), non_negative(1e3));
  c.check(p + ".friction_coefficient", law.friction_coefficient(), non_negative(1e3));
  if (c.check(p + ".tangential_damping_per_s", law.tangential_damping_per_s(), non_negative(1e9)) &&
      law.tangential_damping_per_s() > 0 && tangential != C::HOOKE_HISTORY)
    c.add(p + ".tangential_damping_per_s", "is used only by tangential_model HOOKE_HISTORY");
  if (tangential == C::HOOKE_HISTORY && normal != C::HOOKE)
    c.add(p + ".tangential_model", "HOOKE_HISTORY (pair gran/hooke/history) needs normal_model HOOKE");
  if (tangential == C::HOOKE_HISTORY && law.damping_model() != C::MASS_VELOCITY &&
      law.damping_model() != C::DAMPING_MODEL_UNSPECIFIED)
    c.add(p + ".damping_model", "HOOKE_HISTORY damps as m_eff gamma_n v_n: use MASS_VELOCITY");
}

}  // namespace

void validate_contact(const v1::JobSpec& spec, std::vector<FieldError>& out) {
  if (!spec.has_contact()) return;
  Checker c(out);
  const auto& k = spec.contact();
  validate_law(k.wall(), "contact.wall", c);
  if (k.wall().enabled()) c.check("contact.wall.height_m", k.wall().height_m(), magnitude(10));
  if (k.wall().enabled() && k.wall().normal_model() == C::COHESIVE_ZONE)
    c.require("contact.wall.cohesive_zone_length_m", k.wall().cohesive_zone_length_m(), positive(1e-3),
              "the gap in m over which COHESIVE_ZONE's adhesion falls to 0");
  else if (k.wall().cohesive_zone_length_m() != 0)
    c.add("contact.wall.cohesive_zone_length_m", "is used only by normal_model COHESIVE_ZONE");
  if (k.wall().enabled() && k.wall().normal_model() == C::COHESIVE_ZONE)
    c.check("contact.wall.agitation_load_n", k.wall().agitation_load_n(), non_negative(0.01));
  else if (k.wall().agitation_load_n() != 0)
    c.add("contact.wall.agitation_load_n", "is used only by normal_model COHESIVE_ZONE");
  if (k.wall().enabled() && k.wall().tangential_model() == C::MOLLIFIED_COULOMB)
    c.require("contact.wall.slip_velocity_m_per_s", k.wall().slip_velocity_m_per_s(), positive(10),
              "the slip speed in m/s at which MOLLIFIED_COULOMB's full friction acts");
  else if (k.wall().slip_velocity_m_per_s() != 0)
    c.add("contact.wall.slip_velocity_m_per_s", "is used only by tangential_model MOLLIFIED_COULOMB");
  if (k.self().enabled() && k.self().tangential_model() == C::MOLLIFIED_COULOMB)
    c.add("contact.self.tangential_model", "MOLLIFIED_COULOMB is a floor law (contact.wall); allowed for "
                                           "contact.self: the LAMMPS models LINEAR_NOHISTORY .. HOOKE_HISTORY");
  if (k.self().enabled() && k.self().normal_model() == C::COHESIVE_ZONE)
    c.add("contact.self.normal_model", "COHESIVE_ZONE is a floor law (contact.wall); allowed for contact.self: "
                                       "HOOKE, HERTZ, HERTZ_MATERIAL, DMT, JKR");
  validate_law(k.self(), "contact.self", c);
  if (k.has_node_diameter_m()) c.check("contact.node_diameter_m", k.node_diameter_m(), positive(0.01));
  if (k.has_excluded_bond_hops() && k.excluded_bond_hops() > 4)
    c.add("contact.excluded_bond_hops", std::to_string(k.excluded_bond_hops()) + " must be <= 4 (allowed 0..4)");
}

}  // namespace metachron::spec::detail

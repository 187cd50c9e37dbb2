// Parameter checks for the contact laws, done once before a job runs. Each message names the
// job-spec field (service.md: contact.wall / contact.self) and the allowed range; the caller adds
// the path prefix. The checks are those LAMMPS' coeff parsers make (docs/contact.md §2.1) plus the
// ranges the formulas need to stay finite and physical.
#include <cmath>
#include <cstdio>

#include "core/contact/contact_law.h"
#include "core/util/units.h"

namespace metachron::contact {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

const char* normal_name(NormalModel m) {
  switch (m) {
    case NormalModel::kHooke: return "hooke";
    case NormalModel::kHertz: return "hertz";
    case NormalModel::kHertzMaterial: return "hertz/material";
    case NormalModel::kDmt: return "dmt";
    case NormalModel::kJkr: return "jkr";
    case NormalModel::kCohesiveZone: return "cohesive_zone";
  }
  return nullptr;
}
const char* damping_name(DampingModel m) {
  switch (m) {
    case DampingModel::kVelocity: return "velocity";
    case DampingModel::kMassVelocity: return "mass_velocity";
    case DampingModel::kViscoelastic: return "viscoelastic";
    case DampingModel::kTsuji: return "tsuji";
  }
  return nullptr;
}
const char* tangential_name(TangentialModel m) {
  switch (m) {
    case TangentialModel::kLinearNoHistory: return "linear_nohistory";
    case TangentialModel::kLinearHistory: return "linear_history";
    case TangentialModel::kMindlin: return "mindlin";
    case TangentialModel::kMindlinRescale: return "mindlin_rescale";
    case TangentialModel::kMindlinForce: return "mindlin/force";
    case TangentialModel::kMindlinRescaleForce: return "mindlin_rescale/force";
    case TangentialModel::kMollifiedCoulomb: return "mollified_coulomb";
  }
  return nullptr;
}

// "field: value not in range[ suffix]"
void out_of_range(std::vector<std::string>& errors, const char* field, double value,
                  const char* range, const std::string& suffix = "") {
  std::string msg = std::string(field) + ": " + number(value) + " not in " + range;
  if (!suffix.empty()) msg += " " + suffix;
  errors.push_back(std::move(msg));
}
void require_non_negative(std::vector<std::string>& errors, const char* field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) out_of_range(errors, field, value, "[0, inf)");
}
void require_positive(std::vector<std::string>& errors, const char* field, double value,
                      const std::string& suffix = "") {
  if (!(value > 0.0) || !std::isfinite(value))
    out_of_range(errors, field, value, "(0, inf)", suffix);
}

bool is_material_model(NormalModel m) {
  return m == NormalModel::kHertzMaterial || m == NormalModel::kDmt || m == NormalModel::kJkr ||
         m == NormalModel::kCohesiveZone;
}

}  // namespace

std::vector<std::string> validate_all(const MaterialParams& p, const ContactModels& models) {
  std::vector<std::string> errors;
  const char* normal = normal_name(models.normal);
  const char* damping = damping_name(models.damping);
  const char* tangential = tangential_name(models.tangential);
  // An out-of-range enum (e.g. cast from a wire value) stops the checks: nothing else is defined.
  if (!normal)
    errors.push_back("normal_model: " + std::to_string(static_cast<int>(models.normal)) +
                     " is not one of hooke, hertz, hertz/material, dmt, jkr, cohesive_zone");
  if (!damping)
    errors.push_back("damping_model: " + std::to_string(static_cast<int>(models.damping)) +
                     " is not one of velocity, mass_velocity, viscoelastic, tsuji");
  if (!tangential)
    errors.push_back("tangential_model: " + std::to_string(static_cast<int>(models.tangential)) +
                     " is not one of linear_nohistory, linear_history, mindlin, mindlin_rescale, "
                     "mindlin/force, mindlin_rescale/force, mollified_coulomb");
  if (!errors.empty()) return errors;

  const bool material = is_material_model(models.normal);
  if (material) {
    // The API speaks Pa; the core holds kPa (units.h), so report the value the user wrote.
    const double e_pa = p.youngs_modulus / units::kStressPerPa;
    require_positive(errors, "youngs_modulus_pa", e_pa,
                     std::string("for normal_model ") + normal);
    // nu -> -1 makes 1+nu vanish (NULL k_t infinite); nu -> 0.5 is incompressible.
    if (!(p.poisson_ratio > -1.0 && p.poisson_ratio < 0.5))
      out_of_range(errors, "poisson_ratio", p.poisson_ratio, "(-1, 0.5)");
  } else {
    require_positive(errors, "normal_stiffness", p.normal_stiffness,
                     std::string("(normal_model ") + normal + " takes k_n directly)");
  }

  if (models.normal == NormalModel::kJkr)
    require_positive(errors, "cohesion_j_per_m2", p.cohesion, "for normal_model jkr");
  else if (models.normal == NormalModel::kDmt)
    require_non_negative(errors, "cohesion_j_per_m2", p.cohesion);
  if (models.normal == NormalModel::kCohesiveZone) {
    require_non_negative(errors, "cohesion_j_per_m2", p.cohesion);
    // The API speaks m; the core holds mm.
    require_positive(errors, "cohesive_zone_length_m", p.cohesive_length / units::kLengthPerM,
                     "for normal_model cohesive_zone (the gap over which its adhesion falls to 0)");
    require_non_negative(errors, "agitation_load_n", p.agitation_load / units::kForcePerN);
  }

  if (models.damping == DampingModel::kTsuji) {
    if (!(p.normal_damping > 0.0 && p.normal_damping <= 1.0))
      out_of_range(errors, "normal_damping", p.normal_damping, "(0, 1]",
                   "(coefficient of restitution for damping_model tsuji)");
  } else {
    require_non_negative(errors, "normal_damping", p.normal_damping);
  }

  switch (models.tangential) {
    case TangentialModel::kLinearNoHistory:
      break;  // k_t unused
    case TangentialModel::kMollifiedCoulomb:  // no spring: k_t unused
      require_positive(errors, "slip_velocity_m_per_s", p.slip_velocity,
                       "for tangential_model mollified_coulomb (the slip speed of full friction)");
      break;
    case TangentialModel::kLinearHistory:
      require_positive(errors, "tangential_stiffness", p.tangential_stiffness,
                       "for tangential_model linear_history (it has no derived value)");
      break;
    default:  // mindlin*
      if (p.tangential_stiffness == 0.0) {
        if (!material)
          errors.push_back(std::string("tangential_stiffness: 0 (derived) needs a normal_model "
                                       "with material properties (hertz/material, dmt, jkr); "
                                       "normal_model ") +
                           normal + " needs a value in (0, inf) for tangential_model " +
                           tangential);
      } else {
        require_positive(errors, "tangential_stiffness", p.tangential_stiffness,
                         "(or 0 for the derived value)");
      }
  }
  require_non_negative(errors, "tangential_damping_ratio", p.tangential_damping_ratio);
  require_non_negative(errors, "friction_coefficient", p.friction);

  if (models.limit_damping &&
      (models.normal == NormalModel::kDmt || models.normal == NormalModel::kJkr ||
       models.normal == NormalModel::kCohesiveZone))
    errors.push_back(std::string("limit_damping: not allowed with normal_model ") + normal +
                     " (an adhesive model needs attractive normal forces)");
  return errors;
}

std::string validate(const MaterialParams& p, NormalModel normal, DampingModel damping,
                     TangentialModel tangential, bool limit_damping) {
  const auto errors = validate_all(p, ContactModels{normal, damping, tangential, limit_damping});
  return errors.empty() ? std::string() : errors.front();
}

std::vector<std::string> validate_all(const HookeHistoryParams& p) {
  std::vector<std::string> errors;
  require_positive(errors, "normal_stiffness", p.kn);
  if (p.kt) require_non_negative(errors, "tangential_stiffness", *p.kt);
  require_non_negative(errors, "normal_damping", p.gamma_n);
  if (p.gamma_t) require_non_negative(errors, "tangential_damping", *p.gamma_t);
  // LAMMPS' own bound for xmu (pair_gran_hooke_history.cpp settings()).
  if (!(p.xmu >= 0.0 && p.xmu <= 10000.0))
    out_of_range(errors, "friction_coefficient", p.xmu, "[0, 10000]");
  return errors;
}

}  // namespace metachron::contact

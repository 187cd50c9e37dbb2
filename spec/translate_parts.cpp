// Per-element magnetization and materials of a translated geometry.
#include <cmath>
#include <numbers>

#include "spec/defaults.h"
#include "spec/translate_internal.h"
#include "core/util/units.h"

namespace metachron::spec::detail {

namespace {
constexpr double kRadPerDeg = std::numbers::pi / 180.0;
}

std::vector<Vec3> translate_magnetization(const v1::JobSpec& spec, const GeometryOut& g,
                                          std::vector<FieldError>& errors) {
  std::vector<Vec3> m(g.mesh.element_count());
  const auto& mag = spec.magnetization();
  if (!spec.has_magnetization() || !(mag.magnitude_a_per_m() > 0)) return m;
  const int nc = g.mesh.cilium_count();
  if (nc == 0) {
    errors.push_back({"magnetization.magnitude_a_per_m",
                      "the geometry has no magnetic elements to magnetize" +
                          std::string(spec.geometry().has_lammps_data()
                                          ? " (no element centroid lies in geometry.lammps_data."
                                            "magnetic_region_min_m..max_m)"
                                          : "")});
    return m;
  }

  std::vector<double> angle(nc, 0.0);  // rad, per cilium
  using P = v1::Magnetization::PatternCase;
  switch (mag.pattern_case()) {
    case P::kUniformAngleDeg:
      angle.assign(nc, mag.uniform_angle_deg() * kRadPerDeg);
      break;
    case P::kWave: {
      // theta_i = theta0 + k (i - 1) d; wave_position holds (i - 1) d in mm, k is per metre.
      const double k_per_mm = mag.wave().wave_vector_rad_per_m() / units::kLengthPerM;
      for (int i = 0; i < nc; ++i)
        angle[i] = mag.wave().theta0_deg() * kRadPerDeg + k_per_mm * g.wave_position[i];
      break;
    }
    case P::kPerCiliumDeg: {
      const auto& list = mag.per_cilium_deg();
      if (list.values_size() != nc) {
        errors.push_back({"magnetization.per_cilium_deg",
                          std::to_string(list.values_size()) + " values given, geometry has " +
                              std::to_string(nc) + (nc == 1 ? " cilium" : " cilia")});
        return m;
      }
      for (int i = 0; i < nc; ++i) angle[i] = list.values(i).number_value() * kRadPerDeg;
      break;
    }
    case P::PATTERN_NOT_SET:
      return m;  // reported by validate()
  }
  const double M = mag.magnitude_a_per_m();
  for (int e = 0; e < g.mesh.element_count(); ++e)
    if (const int c = g.mesh.element_part[e]; c >= 0)
      m[e] = {M * std::cos(angle[c]), 0.0, M * std::sin(angle[c])};
  return m;
}

namespace {
Material material(const v1::Material& m, double mu_pa, double lambda_pa, double rho) {
  return {(m.has_shear_modulus_pa() ? m.shear_modulus_pa() : mu_pa) * units::kStressPerPa,
          (m.has_lame_lambda_pa() ? m.lame_lambda_pa() : lambda_pa) * units::kStressPerPa,
          (m.has_density_kg_m3() ? m.density_kg_m3() : rho) * units::kDensityPerKgM3};
}
}  // namespace

namespace {
// A region's fields over an element's material: only those the region sets.
void apply_region(const v1::Material& r, Material& m) {
  if (r.has_shear_modulus_pa()) m.shear_modulus = r.shear_modulus_pa() * units::kStressPerPa;
  if (r.has_lame_lambda_pa()) m.lame_lambda = r.lame_lambda_pa() * units::kStressPerPa;
  if (r.has_density_kg_m3()) m.density = r.density_kg_m3() * units::kDensityPerKgM3;
}
}  // namespace

std::vector<Material> translate_materials(const v1::JobSpec& spec, const GeometryOut& g,
                                          std::vector<FieldError>& errors) {
  using namespace defaults;
  const Material cilia = material(spec.materials().cilia(), kCiliaShearModulusPa,
                                  kCiliaLameLambdaPa, kCiliaDensityKgM3);
  const Material substrate = material(spec.materials().substrate(), kSubstrateShearModulusPa,
                                      kSubstrateLameLambdaPa, kSubstrateDensityKgM3);
  std::vector<Material> out(g.mesh.element_count());
  for (int e = 0; e < g.mesh.element_count(); ++e) {
    out[e] = g.mesh.element_part[e] >= 0 ? cilia : substrate;
    if (g.file_coefficients) {
      // Reference parity: the file's per-element moduli (its masses are used as they are, so
      // the density is informational).
      out[e].shear_modulus = g.file->element_coeff[e].shear_modulus;
      out[e].lame_lambda = g.file->element_coeff[e].lame_lambda;
    }
  }
  // Regions in order, so that a later one wins where boxes overlap (validated against file
  // coefficients, which they cannot change).
  const auto& regions = spec.materials().regions();
  const double tol = defaults::kSelectToleranceM * units::kLengthPerM;
  for (int i = 0; i < regions.size(); ++i) {
    const Box box = to_box(regions[i].box());
    int selected = 0;
    for (int e = 0; e < g.mesh.element_count(); ++e)
      if (box.contains(g.mesh.centroid(e), tol)) {
        apply_region(regions[i].material(), out[e]);
        ++selected;
      }
    if (selected == 0)
      errors.push_back({"materials.regions[" + std::to_string(i) + "].box",
                        "selects no element (an element is in it when its centroid is)"});
  }
  return out;
}

}  // namespace metachron::spec::detail

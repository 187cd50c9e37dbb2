#include "reference.h"

#include <cmath>
#include <numbers>

#include "core/util/units.h"

namespace metachron::testing {

Scene deck_scene(const DeckOptions& o) {
  Scene s;
  LammpsData d = read_lammps_data(o.lam);
  s.mesh = d.mesh;
  std::vector<bool> mag(s.mesh.element_count());
  for (int e = 0; e < s.mesh.element_count(); ++e) mag[e] = s.mesh.centroid(e).z <= o.magnetic_zmax;
  assign_cilia(s.mesh, mag);
  s.element_material.resize(s.mesh.element_count());
  s.element_magnetization.resize(s.mesh.element_count());
  for (int e = 0; e < s.mesh.element_count(); ++e) {
    const auto& c = d.element_coeff[e];
    const bool cil = s.mesh.element_part[e] >= 0;
    s.element_material[e] = {c.shear_modulus, c.lame_lambda, cil ? 3.0 : 1.07};
    if (cil) {
      const int i = s.mesh.element_part[e];
      const double a = (o.angles_deg.size() == 1 ? o.angles_deg[0] : o.angles_deg.at(i)) * std::numbers::pi / 180;
      s.element_magnetization[e] = Vec3(std::cos(a), 0, std::sin(a)) * o.magnetization;
    }
  }
  s.coefficients = o.file_coefficients ? CoefficientSource::kFile : CoefficientSource::kDerived;
  s.file = std::move(d);
  s.placement_offset = o.offset;
  s.field = {o.field_t, o.rate_deg_s * std::numbers::pi / 180 * 1e-3, o.phi0_deg * std::numbers::pi / 180, o.clockwise};
  s.gravity = {0, 0, o.g * units::kAccelPerMS2};
  if (o.clamp_zmax > -INFINITY) {
    NodeSelector sel;
    sel.box.hi.z = o.clamp_zmax;
    s.constraints.clamped.push_back(sel);
  }
  if (o.lock_sides_y)
    for (double y : {2.0, 6.0}) {
      AxisLock l;
      l.nodes.box.lo.y = l.nodes.box.hi.y = y;
      l.y = true;
      s.constraints.locks.push_back(l);
    }
  return s;
}

}  // namespace metachron::testing

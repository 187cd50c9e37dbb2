#include "spec/geometry_params.h"

#include "core/util/units.h"

namespace metachron::spec::detail {

using units::kLengthPerM;

CarpetParams carpet_params(const v1::Carpet& g) {
  CarpetParams p;
  p.cilia_count = static_cast<int>(g.cilia_count());
  p.rows = g.rows() == 0 ? 1 : static_cast<int>(g.rows());
  p.cilium_length = g.cilium_length_m() * kLengthPerM;
  p.cilium_diameter = g.cilium_diameter_m() * kLengthPerM;
  p.pitch = g.pitch_m() * kLengthPerM;
  p.substrate_thickness = g.substrate_thickness_m() * kLengthPerM;
  p.substrate_width = g.substrate_width_m() * kLengthPerM;
  p.substrate_margin = g.substrate_margin_m() * kLengthPerM;
  p.mesh_size = g.mesh_size_m() * kLengthPerM;
  p.orientation = g.orientation() == v1::Carpet::INVERTED_ON_FLOOR ? CarpetParams::kInvertedOnFloor
                                                                   : CarpetParams::kUprightClamped;
  return p;
}

SingleCiliumParams single_cilium_params(const v1::SingleCilium& g) {
  SingleCiliumParams p;
  p.length = g.length_m() * kLengthPerM;
  p.diameter = g.diameter_m() * kLengthPerM;
  p.mesh_size = g.mesh_size_m() * kLengthPerM;
  return p;
}

}  // namespace metachron::spec::detail

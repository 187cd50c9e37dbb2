#pragma once
// What the user chose for contact (part of the Scene), in core units: one law for the floor
// (a plane z = height, treated as a body of infinite radius and mass) and one for node-node
// contact inside the body.
#include "core/contact/contact_law.h"

namespace metachron {

struct ContactChoice {
  bool enabled = false;
  bool classic_hooke_history = false;  // use `hooke` (pair gran/hooke/history) instead of the parts
  contact::ContactModels models;
  contact::MaterialParams material;
  contact::HookeHistoryParams hooke;
  double height = 0;                   // wall only: floor plane z, mm (in placed coordinates)
  bool legacy_wall_stiffness = false;  // wall only: the 23Jun2022 fix wall/gran formulas
};

struct ContactSettings {
  ContactChoice wall, self;
  double node_diameter = 0.3;   // mm: every lattice node is a sphere of this diameter
  int excluded_bond_hops = 2;   // node pairs this many bonds apart or fewer never touch (0 0 1)
};

}  // namespace metachron

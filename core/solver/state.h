#pragma once
// The mutable simulation state (MuJoCo's mjData). Flat, interleaved xyz arrays of 3N doubles.
#include <cstdint>
#include <vector>

#include "core/contact/self_contact.h"
#include "core/contact/wall_contact.h"

namespace metachron {

struct State {
  double time = 0;            // ms
  std::int64_t step = 0;
  std::vector<double> x;      // positions, mm
  std::vector<double> v;      // velocities, mm/ms (end of step)
  std::vector<double> f;      // total force of the last evaluation, mN
  bool forces_valid = false;  // f matches (x, time); set by the integrator's setup
  WallContactState wall;      // floor contact histories and last forces (when enabled)
  SelfContactState self;      // node-node candidate pairs with their histories (when enabled)
};

}  // namespace metachron

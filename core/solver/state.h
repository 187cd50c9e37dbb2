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
  // The floor's force on each node integrated over the steps since floor_impulse_from (3N,
  // mN·ms; with the floor on): the frames' interval-mean floor force (observe). The run loop
  // starts it afresh at each frame, and checkpoints are taken at frames, so they need not carry it.
  std::vector<double> floor_impulse;
  double floor_impulse_from = 0;  // ms
};

// Where the integrators add the floor's impulse: null while the state does not keep it.
inline double* floor_impulse(State& s) {
  return s.floor_impulse.size() == s.x.size() ? s.floor_impulse.data() : nullptr;
}

}  // namespace metachron

#pragma once
// Floor contact: every node is a sphere of radius R against the plane z = height
// (fix wall/gran ... zplane height NULL: lower wall only). Per-node and local, so it runs inside
// the fused node pass; the tangential history lives in the State, one slot per node.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/contact/contact_law.h"

namespace metachron {

struct WallContact {
  bool enabled = false;
  contact::ContactLaw law;
  double height = 0;   // mm
  double radius = 0;   // node radius, mm
};

// Per-node contact state and the last evaluation's result (for observables).
struct WallContactState {
  std::vector<contact::TangentialHistory> history;  // N
  std::vector<double> force;                        // 3N, mN, last evaluation
  std::vector<std::uint8_t> touching;               // N
};

// Force of the floor on node i (added to f3), updating its history (contact.md §2.3).
inline void wall_force(const WallContact& w, double z, const double* v, double m, double dt, bool setup,
                       contact::TangentialHistory& h, double* f3, std::uint8_t& touching) {
  // zplane lo/hi with hi = NULL: dz = z - lo; the normal points from the plane to the node, and
  // a node whose centre sank below the plane is pushed further down, as in LAMMPS.
  const double dz = z - w.height;
  const double r = std::abs(dz);
  const double delta = w.radius - r;
  if (!contact::in_contact(w.law, delta, w.radius, touching != 0) || r == 0) {
    h = {};
    touching = 0;
    f3[0] = f3[1] = f3[2] = 0;
    return;
  }
  touching = 1;
  const double n[3] = {0, 0, dz > 0 ? 1.0 : -1.0};
  contact::contact_force(w.law, delta, w.radius, m, n, v, dt, setup, h, f3);
}

// The implicit solver's form: the contact set and the Coulomb cap are fixed for the step (the
// node touches iff `in_set`; below the plane's contact distance it keeps the adhesive plateau
// F(0+) until the step ends), so that the force is smooth in the node's position within a
// Newton solve. The cap of the step is the explicit law's cap at the step-start state.
inline void wall_force_fixed_set(const WallContact& w, double z, const double* v, double m, double dt, bool in_set,
                                 double cap, contact::TangentialHistory& h, double* f3) {
  if (!in_set) {
    h = {};
    f3[0] = f3[1] = f3[2] = 0;
    return;
  }
  const double delta = std::max(w.radius - std::abs(z - w.height), 1e-14);
  const double n[3] = {0, 0, z - w.height >= 0 ? 1.0 : -1.0};
  contact::contact_force(w.law, delta, w.radius, m, n, v, dt, false, h, f3, nullptr, cap);
}

}  // namespace metachron

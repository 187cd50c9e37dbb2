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

// Force of the floor on node i (added to f3), updating its history (docs/contact.md §6).
inline void wall_force(const WallContact& w, double z, const double* v, double m, double dt, bool setup,
                       contact::TangentialHistory& h, double* f3, std::uint8_t& touching) {
  // zplane lo/hi with hi = NULL: dz = z - lo; the normal points from the plane to the node, and
  // a node whose centre sank below the plane is pushed further down, as in LAMMPS.
  const double dz = z - w.height;
  const double r = std::abs(dz);
  const double delta = w.radius - r;
  // A node that does not touch touches again only on overlap (contact::in_contact), or within
  // the cohesive zone's reach; this test first spares the call for the many nodes far from it.
  const double reach = contact::contact_reach(w.law);
  if ((!touching && delta < -reach) || !contact::in_contact(w.law, delta, w.radius, touching != 0) || r == 0) {
    h = {};
    touching = 0;
    f3[0] = f3[1] = f3[2] = 0;
    return;
  }
  // Across the cohesive zone's gap the node is attracted but does not touch (the observables'
  // contact counts are of touching nodes).
  touching = reach > 0 ? std::uint8_t(delta >= 0) : std::uint8_t(1);
  const double n[3] = {0, 0, dz > 0 ? 1.0 : -1.0};
  contact::contact_force(w.law, delta, w.radius, m, n, v, dt, setup, h, f3);
}

// The implicit solver's floor is one-sided: the overlap grows as a node's centre goes down, past
// the plane too. LAMMPS' zplane (wall_force) measures |z - height| and pushes a node whose centre
// is below the plane further down; the explicit steps never carry a node that far (0.15 mm in
// under a microsecond), but one implicit step of the landing does, and with |z - height| such a
// node is not in contact at all and falls through the floor.
inline double floor_overlap(const WallContact& w, double z) { return w.radius - (z - w.height); }

// The overlap the implicit solver evaluates the floor law at, for a node of its contact set at
// height z: the decks' laws keep the adhesive plateau F(0+) until the step ends (the overlap
// held just above 0); the cohesive zone's force is smooth across zero overlap and is taken as
// it is, gap included.
inline double set_overlap(const WallContact& w, double z) {
  const double raw = floor_overlap(w, z);
  return contact::contact_reach(w.law) > 0 ? raw : std::max(raw, 1e-14);
}

// The implicit solver's form of the floor force. The contact set and the Coulomb cap are fixed
// for the step: the node touches iff `in_set` (below the plane's contact distance it keeps the
// adhesive plateau F(0+) until the step ends), the cap is the law's at the step-start state.
// The friction is smoothed. With the decks' wall the law's stick spring
// (k_T a ~ 5e3 mN/mm) reaches the Coulomb cap (~1e-2 mN) after ~1e-6 mm of travel: friction is
// a sign function of the tangential displacement, which Newton's method cannot follow. Here the
// tangential force is the smooth saturation
//   F_t = -cap tanh(|u|/eps) u/|u|,   u = xi_n + dx_t (the history plus the step's travel),
// whose stick stiffness cap/eps is never above the law's (eps >= cap/(k_T a)). The history is
// the displacement, kept within |u| <= 3 eps (tanh 3 = 0.995: the slip force) so that a
// reversal unloads over the same few eps as in the law. The normal force is the law's exactly.
// What changes against the law: the elastic travel before slip (eps instead of cap/(k_T a)),
// the force approaching the cap smoothly instead of with a kink, and no tangential damping
// (eta_t v_t, ~1e-5 of the cap at these velocities). The mollified Coulomb law (the design
// wall) needs none of this: it is evaluated as it is, on the step's velocity.
inline void wall_force_smoothed(const WallContact& w, double z, const double* v, double m, double dt, bool in_set,
                                double cap, double eps, contact::TangentialHistory& h, double* f3) {
  if (!in_set) {
    h = {};
    f3[0] = f3[1] = f3[2] = 0;
    return;
  }
  const double delta = set_overlap(w, z);
  const double n[3] = {0, 0, 1};  // one-sided (floor_overlap)
  if (w.law.models.tangential == contact::TangentialModel::kMollifiedCoulomb) {
    // Already smooth in the step's slip velocity: the law itself, with the step's (lagged) cap.
    contact::contact_force(w.law, delta, w.radius, m, n, v, dt, false, h, f3, nullptr, cap);
    return;
  }
  const double vn[3] = {0, 0, v[2]};
  contact::TangentialHistory scratch;
  contact::contact_force(w.law, delta, w.radius, m, n, vn, dt, false, scratch, f3, nullptr, 0.0);  // normal part
  const double u[2] = {h.xi[0] + v[0] * dt, h.xi[1] + v[1] * dt};
  const double s = std::hypot(u[0], u[1]);
  const double per_length = s > 1e-12 * eps ? cap * std::tanh(s / eps) / s : cap / eps;
  f3[0] = -per_length * u[0];
  f3[1] = -per_length * u[1];
  const double keep = s > 3 * eps ? 3 * eps / s : 1.0;
  h.xi[0] = u[0] * keep;
  h.xi[1] = u[1] * keep;
  h.xi[2] = 0;
}

}  // namespace metachron

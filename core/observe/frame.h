#pragma once
// What observers read out of a state: the frames the service streams and the CLI writes.
#include <cstdint>
#include <string>
#include <vector>

#include "core/model/model.h"
#include "core/solver/state.h"

namespace metachron {

struct CiliumFrame {
  Vec3 tip;                 // centroid of the tip face, mm
  Vec3 contact_force;       // summed floor contact force on the cilium's nodes, mN
  Vec3 contact_tangential;  // its tangential (x-y) part, mN
  int contact_nodes = 0;    // nodes touching the floor
  // The summed floor force averaged over the steps since the previous frame (mN): the frame's
  // impulse over its interval. Under the decks' noise the instantaneous force is dominated by
  // the kicks of the step it is sampled at; this mean is what the gait feels. At a run's first
  // frame (no interval yet) the instantaneous force.
  Vec3 mean_contact_force;
};

struct Frame {
  std::int64_t index = 0;
  std::int64_t step = 0;
  double time = 0;           // ms
  double field_angle = 0;    // rad
  double field_time = 0;     // ms since the field switched on (negative before: relaxation)
  std::vector<CiliumFrame> cilia;
  CiliumFrame substrate;     // contact on the substrate/body nodes (tip unused)
  Vec3 centroid;             // all nodes, mm
  // Rotation of the body (the nodes of no cilium: the substrate) about y from its reference
  // pose, rad in (-pi, pi], by a least-squares fit in the x-z plane; measured like the field
  // angle (from +x towards +z), so a body turning with a clockwise field has a negative angle.
  // 0 when there is no body (a single cilium). SummaryBuilder unwraps it across frames.
  double body_rotation = 0;
  std::vector<double> positions;  // 3N, only on full-state frames
};

Frame observe(const Model& model, const State& state, std::int64_t index, bool full_state);

// Frame::body_rotation of positions x (3N, mm).
double body_rotation(const Model& model, const std::vector<double>& x);

}  // namespace metachron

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
};

struct Frame {
  std::int64_t index = 0;
  std::int64_t step = 0;
  double time = 0;           // ms
  double field_angle = 0;    // rad
  std::vector<CiliumFrame> cilia;
  CiliumFrame substrate;     // contact on the substrate/body nodes (tip unused)
  Vec3 centroid;             // all nodes, mm
  std::vector<double> positions;  // 3N, only on full-state frames
};

Frame observe(const Model& model, const State& state, std::int64_t index, bool full_state);

}  // namespace metachron

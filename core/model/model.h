#pragma once
// The compiled, immutable model (MuJoCo's mjModel): everything computed once per job.
// Solvers read it; nothing writes it after compile().
#include <cstdint>
#include <vector>

#include "core/contact/self_contact.h"
#include "core/contact/wall_contact.h"
#include "core/field/field_load.h"
#include "core/field/field_source.h"
#include "core/model/lattice_springs.h"
#include "core/model/magnetic_load.h"
#include "core/model/volume_term.h"
#include "core/scene/scene.h"

namespace metachron {

struct CiliumInfo {
  std::vector<int> nodes;       // all nodes of the cilium
  std::vector<int> tip_nodes;   // tip face: nodes farthest from the root along the cilium axis
  std::vector<int> root_nodes;  // nodes shared with the substrate (or clamped)
};

struct Model {
  int node_count = 0;
  std::vector<Vec3> reference;      // reference coordinates + placement offset (mm)
  std::vector<double> mass;         // per node (mg)
  std::vector<double> inv_mass;     // 0 for clamped nodes
  LatticeSprings springs;
  VolumeTerm volume;
  MagneticLoad magnetic;
  FieldProgram field;
  FieldSources sources;               // non-uniform field sources (empty: the uniform field alone)
  FieldLoad field_load;               // their load on the magnetic elements (empty without sources)
  double source_reach = 0;            // mm: the explicit solvers' FieldCache reach (0: sampled every step)
  WallContact wall;
  SelfContact self;
  std::vector<double> gravity_force;  // 3N, mN (m_a * g)
  std::vector<int> clamped;           // node indices
  std::vector<std::uint8_t> lock_mask;  // per node: bit 0 x, bit 1 y, bit 2 z force zeroed (clamped: 7)
  std::vector<int> locked;            // nodes with a non-zero lock_mask, for the hot loop
  std::vector<CiliumInfo> cilia;
  std::vector<int> body_nodes;        // nodes of no cilium (substrate / body)
  // The order in which the threads of a step share the nodes (and the volume term its elements,
  // VolumeTerm::set_order): along x, the robots' long axis, so that a thread mostly reads the
  // positions and element forces it wrote itself (the files' own numbering sends ~1/5 of the
  // reads to the other core's cache). Each node's force is the same in any order.
  std::vector<int> node_order;
  HexMesh mesh;                       // for observers / export (reference coordinates, no offset)
  SolverSettings solver;
  OutputSettings output;
  double time_step = 0;               // ms, resolved (automatic or given)
  double stable_time_step = 0;        // ms, 2/omega_max estimate of the linearised model
  // Multi-rate explicit step (solver.multi_rate; docs/solvers.md): the nodes in a band of
  // fine_band above the floor take `substeps` sub-steps of fine_time_step per time_step, which
  // is then set by the lattice and node-node contact alone. substeps == 1: one rate.
  int substeps = 1;
  double fine_time_step = 0;          // ms, time_step / substeps
  double fine_band = 0;               // mm
};

}  // namespace metachron

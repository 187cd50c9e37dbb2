#pragma once
// Hexahedral (hex8) mesh: reference node coordinates, 8-node elements, and which part of the
// robot each element belongs to (a cilium index, or the substrate/body).
#include <array>
#include <vector>

#include "core/util/vec3.h"

namespace metachron {

inline constexpr int kSubstratePart = -1;

// Local node order: nodes 1-4 on one face, 5-8 directly across, right-handed so that the
// trilinear map has a positive Jacobian (both reference layouts satisfy this: docs/model.md §2.1).
using Hex = std::array<int, 8>;  // 0-based node indices

struct HexMesh {
  std::vector<Vec3> nodes;       // mm
  std::vector<Hex> elements;
  std::vector<int> element_part; // per element: cilium index 0.. (by increasing x) or kSubstratePart
  std::vector<int> node_id;      // external (file) id per node, 1-based; empty = index + 1

  int node_count() const { return static_cast<int>(nodes.size()); }
  int element_count() const { return static_cast<int>(elements.size()); }
  int cilium_count() const;
  int external_id(int node) const { return node_id.empty() ? node + 1 : node_id[node]; }
  Vec3 centroid(int element) const;
};

// Marks the connected groups (sharing a node) of flagged elements as cilia 0, 1, ...
// numbered by increasing centroid x; unflagged elements become substrate.
void assign_cilia(HexMesh& mesh, const std::vector<bool>& is_cilium_element);

// Throws ModelError (core/util/errors.h) naming the first bad element (index out of range, repeated
// node, or non-positive Jacobian at a corner).
void check_mesh(const HexMesh& mesh);

}  // namespace metachron

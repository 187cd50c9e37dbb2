#pragma once
// Contact between nodes of the body: a Verlet list with skin over a cell grid (linear in the
// node count), excluding node pairs a few bond hops apart (special_bonds 0 0 1), with per-pair
// tangential history kept in the State and carried across list rebuilds.
#include <cstdint>
#include <vector>

#include "core/contact/contact_law.h"

namespace metachron {

class LatticeSprings;

struct SelfContact {
  bool enabled = false;
  contact::ContactLaw law;
  double radius = 0;  // node radius, mm
  double skin = 0;    // mm: list holds pairs closer than 2 radius + skin
  // Per node, the sorted nodes within excluded_bond_hops bond hops (CSR).
  std::vector<int> excluded_start, excluded;
  bool excluded_pair(int i, int j) const;
};

// Builds the exclusion lists from the spring graph (the bonds of the reference layout).
void build_exclusions(SelfContact& sc, const LatticeSprings& springs, int hops);

struct ContactPair {
  int i, j;  // i < j
  contact::TangentialHistory history;
  std::uint8_t touching = 0;
};

struct SelfContactState {
  std::vector<ContactPair> pairs;      // candidate pairs, sorted by (i, j)
  std::vector<double> x_at_build;      // positions at the last rebuild
  std::vector<double> force;           // 3N, mN, last evaluation
  std::int64_t rebuilds = 0;
  int touching = 0;                    // pairs in contact at the last evaluation
};

// Rebuilds the candidate list when some node moved more than skin/2 since the last build.
void update_pair_list(const SelfContact& sc, const double* x, int node_count, SelfContactState& st);

// Pair forces into st.force (overwritten); serial, cost proportional to the candidates.
void self_contact_forces(const SelfContact& sc, const double* x, const double* v, const double* mass,
                         int node_count, double dt, bool setup, SelfContactState& st);

}  // namespace metachron

#pragma once
// Contact between nodes of the body: a Verlet list with skin over a cell grid (linear in the
// node count), excluding node pairs a few bond hops apart (special_bonds 0 0 1), with per-pair
// tangential history kept in the State and carried across list rebuilds.
#include <cstdint>
#include <utility>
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

// Buffers of the list rebuild, kept so that a rebuild allocates nothing once they have grown.
// They are scratch, not state: copying a SelfContactState (snapshots, the implicit solver's
// step start) leaves the target's buffers as they are instead of copying n-sized garbage.
struct PairListScratch {
  std::vector<std::pair<std::uint64_t, int>> by_cell;  // (cell key, node), sorted
  std::vector<int> near;                                // one node's new partners
  std::vector<int> excluded_by;                         // per node: the node whose exclusions it is in
  std::vector<ContactPair> fresh;                       // the list being built
  PairListScratch() = default;
  PairListScratch(const PairListScratch&) {}
  PairListScratch& operator=(const PairListScratch&) { return *this; }
};

struct SelfContactState {
  std::vector<ContactPair> pairs;      // candidate pairs, sorted by (i, j)
  std::vector<double> x_at_build;      // positions at the last rebuild
  std::vector<double> force;           // 3N, mN, last evaluation
  std::vector<int> forced_nodes;       // nodes with a non-zero entry in force (repeats allowed)
  std::int64_t rebuilds = 0;
  int touching = 0;                    // pairs in contact at the last evaluation
  PairListScratch scratch;
};

// Whether some node moved more than skin/2 since the last build (or there is no list yet).
bool pair_list_stale(const SelfContact& sc, const double* x, int node_count, const SelfContactState& st);
// The same test split over the threads of an enclosing parallel region (every thread calls it;
// serially it is the plain test): `stale`, shared and false on entry, is set when some node
// moved. Ends with a barrier.
void mark_pair_list_stale(const SelfContact& sc, const double* x, int node_count, const SelfContactState& st,
                          bool& stale);

// Rebuilds the candidate list when it is stale (`stale` < 0: find out here; 0/1: as found by
// pair_list_stale).
void update_pair_list(const SelfContact& sc, const double* x, int node_count, SelfContactState& st,
                      int stale = -1);

// Pair forces into st.force (overwritten); serial, cost proportional to the candidates.
void self_contact_forces(const SelfContact& sc, const double* x, const double* v, const double* mass,
                         int node_count, double dt, bool setup, SelfContactState& st);

}  // namespace metachron

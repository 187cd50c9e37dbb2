#pragma once
// Contact between nodes of the body: a Verlet list with skin over a cell grid (linear in the
// node count), excluding node pairs a few bond hops apart (special_bonds 0 0 1), with per-pair
// tangential history kept in the State and carried across list rebuilds.
#include <cstdint>
#include <utility>
#include <vector>

#include "core/contact/contact_law.h"

namespace metachron {

struct SelfContact {
  bool enabled = false;
  contact::ContactLaw law;
  double radius = 0;  // node radius, mm
  double skin = 0;    // mm: list holds pairs closer than 2 radius + skin
  // Per node, the sorted nodes within excluded_bond_hops bond hops (CSR).
  std::vector<int> excluded_start, excluded;
  bool excluded_pair(int i, int j) const;
};

// Builds the exclusion lists from the bond graph (the springs of the reference layout) given as
// CSR adjacency: the neighbours of node a are col[row_start[a]] .. col[row_start[a + 1] - 1].
void build_exclusions(SelfContact& sc, const std::vector<int>& row_start, const std::vector<int>& col, int hops);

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

// Implicit solver (docs/solvers.md): node-node friction as the floor's smoothed Coulomb law,
// F_t = -cap tanh(|u|/eps) u/|u| with u the history plus the step's tangential travel, and the
// cap fixed for the step: the law's at the step start (positions x_start, velocities v_start)
// for a pair touching then, the law's at first touch (overlap 0+, at rest) for one that comes
// into contact within the step. eps = max(stick_displacement, cap / the law's stick stiffness).
struct PairFrictionSmoothing {
  const double* x_start = nullptr;
  const double* v_start = nullptr;
  double dt = 0;                    // the step (ms)
  double stick_displacement = 1e-4;  // mm
};

// The force on node i from its contact with node j (f; the force on j is -f), from positions
// x and velocities v (3N): false and f = 0 when they do not touch (with the law's hysteresis
// from was_touching). history is the pair's tangential history, advanced over dt.
// With `smooth`, the tangential part is the smoothed law above.
bool pair_contact_force(const SelfContact& sc, int i, int j, const double* x, const double* v, const double* mass,
                        double dt, bool setup, bool was_touching, contact::TangentialHistory& history, double f[3],
                        const PairFrictionSmoothing* smooth = nullptr);

// Pair forces into st.force (overwritten); serial, cost proportional to the candidates.
void self_contact_forces(const SelfContact& sc, const double* x, const double* v, const double* mass,
                         int node_count, double dt, bool setup, SelfContactState& st,
                         const PairFrictionSmoothing* smooth = nullptr);

}  // namespace metachron

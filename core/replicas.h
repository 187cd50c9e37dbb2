#pragma once
// Noise replicas: one compiled model run several times with consecutive noise seeds
// (solver.seed, solver.seed + 1, ...), side by side, one thread each. With the decks' noise one
// run is one sample of the gait (docs/validation.md: a 12-s cycle's crawl scatters by ~0.24 mm
// from seed to seed), so a design question needs several; replicas share the compile and fill
// the cores that a single run's second thread uses poorly (docs/solvers.md, "Replicas").
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/model/model.h"
#include "core/observe/summary.h"

namespace metachron {

// The seeds of the model's replicas: solver.seed + r for r < solver.replicas (at least one).
std::vector<std::uint64_t> replica_seeds(const SolverSettings& solver);

// A copy of `base` that runs one replica: its seed, one thread, no further replicas. Everything
// compiled (springs, volume term, loads, the stable step) is the base's.
Model replica_model(const Model& base, std::uint64_t seed);

// Calls body(r) for r = 0 .. count-1 on up to `parallel` threads at once; after all have ended,
// rethrows the first exception any of them threw (by replica order).
void for_each_replica(int count, int parallel, const std::function<void(int)>& body);

// The figures replicas.json gathers from one replica's run; NaN where the run has none (a crawl
// below one field cycle, a rotation without a body, contact without a floor).
struct ReplicaFigures {
  bool complete = true;
  double displacement_per_cycle = NAN;  // mm per field cycle
  double body_rotation_deg = NAN;
  double rolled = NAN;                  // 1 rolled, 0 not
  double mean_contact_nodes = NAN;
  double liftoffs = NAN;
  double wall_seconds = NAN;
};
ReplicaFigures replica_figures(const Summary& s);

// replicas.json: each replica's seed and run folder, and per figure every replica's value with
// the mean, sample standard deviation and standard error over the replicas that have it.
// `complete` only when every replica's run is.
std::string replicas_json(const std::vector<std::uint64_t>& seeds, const std::vector<std::string>& folders,
                          const std::vector<ReplicaFigures>& runs);

}  // namespace metachron

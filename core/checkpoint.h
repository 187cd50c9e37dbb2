#pragma once
// Checkpoints of a run (docs/architecture.md, "Checkpoints"): everything run() needs to go on from a
// frame as if it had never stopped — the state (positions, velocities, last forces, contact
// histories, step counter, which is also the noise counter), the summary accumulated so far and
// the integrator's own state — plus what the caller records with it (its result files' sizes,
// the spec's fingerprint). Written atomically (temporary file, fsync, rename), checksummed;
// a damaged or truncated file is a CheckpointError, never a wrong resume.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/observe/summary.h"
#include "core/solver/state.h"

namespace metachron {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Checkpoint {
  State state;
  std::int64_t frame_index = 0;        // the last frame emitted before it was taken
  SummaryBuilder summary;
  std::string integrator;              // Integrator::save_state
  double interval = 0;                 // ms of simulated time between checkpoints
  double wall_seconds = 0;             // wall time of all sittings so far
  // The caller's: what the run is (resuming another spec is refused) and how long each of its
  // result files was when the checkpoint was taken (a resume truncates them to that).
  std::string fingerprint;
  std::string base_dir;                // where the spec's relative paths resolve
  std::vector<std::pair<std::string, std::uint64_t>> files;
};

void write_checkpoint(const std::string& path, const Checkpoint& c);
Checkpoint read_checkpoint(const std::string& path);

// The serialized forms, for tests and for checkpoints held in memory.
std::string checkpoint_bytes(const Checkpoint& c);
Checkpoint checkpoint_from_bytes(const std::string& bytes);

}  // namespace metachron

#pragma once
// What SubmitJob checks before a job is queued: the spec (validation with field paths and the
// checks that need the mesh, spec/translate.h) and the daemon's own limits. Everything
// wrong is reported at once: INVALID_ARGUMENT for a bad spec, RESOURCE_EXHAUSTED for a spec
// that is fine but larger than this daemon accepts. Both name the field paths.
#include <cstddef>
#include <cstdint>
#include <string>

#include "metachron/v1/jobspec.pb.h"

namespace metachron::server {

struct Limits {
  std::int64_t max_nodes = 200000;                        // mesh nodes per job
  double max_duration_s = 3600;                           // solver.duration_s
  std::int64_t max_frames = 100000;                       // frames per job
  int max_queued = 64;                                    // jobs waiting for a worker
  std::size_t max_content_bytes = std::size_t{16} << 20;  // geometry.lammps_data.content
  std::size_t max_frame_bytes = std::size_t{4} << 20;     // one serialized frame (full state)
  int max_threads_per_job = 64;
  // What one job may consume: the stored frames (an estimate from the frame count and size),
  // the explicit steps, and the wall time of an attempt. 0 = no limit.
  std::int64_t max_job_bytes = std::int64_t{20} << 30;
  std::int64_t max_steps = 200'000'000;
  double max_job_wall_s = 86400;
};

struct AdmissionOptions {
  Limits limits;
  int default_threads = 1;       // solver.threads = 0
  std::string allowed_data_dir;  // empty: lammps_data.path is refused (content only)
  std::string data_dir;          // where frames go: a job must fit in its free space
};

struct Admitted {
  int threads = 1;  // what the job runs with
  std::int64_t nodes = 0;
  std::int64_t frames_estimate = 0;  // frames it will produce (exact once compiled)
  std::int64_t bytes_estimate = 0;   // what its stored frames will take
};

// Bytes of stored frames: per frame ~100 bytes per cilium (tip, floor force, contact count)
// and a header, a full-state frame 27 bytes per node more (3 doubles, as serialized).
std::int64_t estimated_job_bytes(std::int64_t frames, std::int64_t full_state_every, std::int64_t cilia,
                                 std::int64_t nodes);

// Throws ApiError (kInvalidArgument / kResourceExhausted) with one line per problem.
Admitted admit(const v1::JobSpec& spec, const AdmissionOptions& options);


// The request id rule (<= 128 printable ASCII characters); "" when fine, else the reason.
std::string check_request_id(const std::string& request_id);

}  // namespace metachron::server

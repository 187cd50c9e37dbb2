#include "server/admission.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/simulation.h"
#include "spec/prepare.h"
#include "spec/validate.h"
#include "server/errors.h"

namespace metachron::server {

namespace {

using spec::FieldError;

std::string mib(std::size_t bytes) {  // "3.5 MiB", "264 GiB"
  char b[32];
  if (double(bytes) >= double(1ull << 30))
    std::snprintf(b, sizeof b, "%.3g GiB", double(bytes) / double(1ull << 30));
  else
    std::snprintf(b, sizeof b, "%.3g MiB", double(bytes) / double(1 << 20));
  return b;
}

// One line per problem; gRPC carries the message in a trailer, so keep it bounded.
std::string join(const char* what, const std::vector<FieldError>& errors) {
  std::string out = what;
  std::size_t shown = 0;
  for (const auto& e : errors) {
    if (out.size() > 3000) break;
    out += shown ? "; " : ": ";
    out += e.to_string();
    ++shown;
  }
  if (shown < errors.size()) out += "; ... and " + std::to_string(errors.size() - shown) + " more";
  return out;
}

std::vector<FieldViolation> violations(const std::vector<FieldError>& errors) {
  std::vector<FieldViolation> out;
  for (const auto& e : errors) out.push_back({e.path, e.message});
  return out;
}

// ApiError with the joined message and each problem as a field.
ApiError refused(ErrorCode code, const char* what, const std::vector<FieldError>& errors) {
  return ApiError(code, join(what, errors), violations(errors));
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace

std::int64_t estimated_job_bytes(std::int64_t frames, std::int64_t full_state_every, std::int64_t cilia,
                                 std::int64_t nodes) {
  const double per_frame = 160.0 + 100.0 * double(cilia + 1);
  const double full = full_state_every > 0 ? std::ceil(double(frames) / double(full_state_every)) : 0;
  const double bytes = double(frames) * per_frame + full * 27.0 * double(nodes);
  return bytes < 9e18 ? static_cast<std::int64_t>(bytes) : INT64_MAX;
}

std::string check_request_id(const std::string& id) {
  if (id.size() > 128) return "at most 128 characters, got " + std::to_string(id.size());
  for (unsigned char c : id)
    if (c < 0x21 || c > 0x7e) return "printable ASCII without spaces only";
  return "";
}

Admitted admit(const v1::JobSpec& spec, const AdmissionOptions& o) {
  const Limits& lim = o.limits;
  std::vector<FieldError> too_big;
  // Checked before anything reads the content: a huge blob is refused, not parsed.
  const auto& lam = spec.geometry().lammps_data();
  if (spec.geometry().has_lammps_data() && lam.content().size() > lim.max_content_bytes)
    throw refused(ErrorCode::kResourceExhausted, "job exceeds this daemon's limits",
                  {{"geometry.lammps_data.content", mib(lam.content().size()) + " given; this daemon accepts at most " +
                                                        mib(lim.max_content_bytes) + " (--max-content-bytes)"}});
  // The spec on its own first (cheap, no mesh), so that a nonsensical value is reported with its
  // allowed range rather than as a daemon limit.
  if (auto errors = spec::validate(spec); !errors.empty())
    throw refused(ErrorCode::kInvalidArgument, "invalid job spec", errors);

  if (spec.solver().replicas() > 1)
    throw refused(ErrorCode::kInvalidArgument, "invalid job spec",
                  {{"solver.replicas", std::to_string(spec.solver().replicas()) +
                                           ": the daemon runs one noise seed per job (allowed 0 or 1 here; submit one "
                                           "job per solver.seed, or run the replicas with `metachron run`)"}});
  if (spec.solver().duration_s() > lim.max_duration_s)
    too_big.push_back({"solver.duration_s", num(spec.solver().duration_s()) + " s; this daemon runs at most " +
                                                num(lim.max_duration_s) + " s per job (--max-duration-s)"});
  const double interval = spec.output().has_frame_interval_s() ? spec.output().frame_interval_s() : 0;
  const std::int64_t frames = frame_count(spec.solver().duration_s(), interval);
  if (frames > lim.max_frames)
    too_big.push_back({"output.frame_interval_s", "gives " + std::to_string(frames) +
                                                      " frames; this daemon stores at most " +
                                                      std::to_string(lim.max_frames) + " per job (--max-frames)"});
  const auto& sol = spec.solver();
  if (lim.max_steps > 0 && sol.method() != v1::Solver::IMPLICIT && sol.time_step_s() > 0) {  // fixed explicit steps
    const double steps = std::ceil(sol.duration_s() / sol.time_step_s() - 1e-9);
    if (steps > double(lim.max_steps))
      too_big.push_back({"solver.time_step_s", "gives " + num(steps) + " steps; this daemon runs at most " +
                                                   std::to_string(lim.max_steps) +
                                                   " per job (--max-steps; 0 = the automatic step)"});
  }
  if (!too_big.empty())
    throw refused(ErrorCode::kResourceExhausted, "job exceeds this daemon's limits", too_big);

  if (spec.geometry().has_lammps_data() && !lam.path().empty() && o.allowed_data_dir.empty())
    throw refused(ErrorCode::kInvalidArgument, "invalid job spec",
                  {{"geometry.lammps_data.path", "this daemon reads no files (it was started without "
                                                 "--allowed-data-dir); send the file's bytes in geometry.lammps_data.content"}});

  Scene scene;
  try {
    scene = spec::to_scene(spec, spec::confined_to(o.allowed_data_dir));
  } catch (const spec::SpecError& e) {
    throw refused(ErrorCode::kInvalidArgument, "invalid job spec", e.errors());
  } catch (const std::exception& e) {  // e.g. bad_alloc on a mesh that validation let through
    throw refused(ErrorCode::kInvalidArgument, "invalid job spec", {{"geometry", e.what()}});
  }

  Admitted a;
  a.nodes = scene.mesh.node_count();
  a.frames_estimate = frames;
  if (a.nodes > lim.max_nodes)
    too_big.push_back({"geometry", "the mesh has " + std::to_string(a.nodes) + " nodes; this daemon accepts at most " +
                                       std::to_string(lim.max_nodes) + " (--max-nodes)"});
  // A full-state frame carries 3 doubles per node; it must fit in one message.
  const std::size_t full_bytes = std::size_t(a.nodes) * 27 + 65536;
  if (spec.output().full_state_every() > 0 && full_bytes > lim.max_frame_bytes)
    too_big.push_back({"output.full_state_every",
                       "full-state frames of " + std::to_string(a.nodes) + " nodes would be about " + mib(full_bytes) +
                           ", above this daemon's " + mib(lim.max_frame_bytes) + " frame limit; use 0"});
  a.bytes_estimate =
      estimated_job_bytes(frames, spec.output().full_state_every(), scene.mesh.cilium_count(), a.nodes);
  const std::string storage_field =
      spec.output().full_state_every() > 0 ? "output.full_state_every" : "output.frame_interval_s";
  if (lim.max_job_bytes > 0 && a.bytes_estimate > lim.max_job_bytes)
    too_big.push_back({storage_field, std::to_string(frames) + " frames" +
                                          (spec.output().full_state_every() > 0 ? " with full states" : "") +
                                          " would store about " + mib(std::size_t(a.bytes_estimate)) +
                                          "; this daemon stores at most " + mib(std::size_t(lim.max_job_bytes)) +
                                          " per job (--max-job-bytes)"});
  if (!o.data_dir.empty()) {
    std::error_code ec;
    const auto space = std::filesystem::space(o.data_dir, ec);
    if (!ec && a.bytes_estimate > 0 && std::uintmax_t(a.bytes_estimate) > space.available)
      too_big.push_back({storage_field, "the job would store about " + mib(std::size_t(a.bytes_estimate)) +
                                            "; the data directory has " + mib(std::size_t(space.available)) +
                                            " free"});
  }
  if (!too_big.empty())
    throw refused(ErrorCode::kResourceExhausted, "job exceeds this daemon's limits", too_big);

  const int asked = static_cast<int>(spec.solver().threads());
  a.threads = asked > 0 ? std::min(asked, lim.max_threads_per_job) : o.default_threads;
  return a;
}

}  // namespace metachron::server

#pragma once
// Job specs on disk and on the command line: the protobuf JSON form of metachron.v1.JobSpec
// (docs/service.md "One schema"), and `--set path=value` overrides on protobuf field paths.
// Every failure throws SpecError with the field path concerned.
#include <string>

#include "spec/spec_error.h"
#include "metachron/v1/jobspec.pb.h"

namespace metachron::spec {

using v1::JobSpec;

// Parses protobuf JSON. Unknown fields are errors naming the field (with a "did you mean"
// hint); so are values of the wrong type and unknown enum names. A -0 becomes 0.
JobSpec parse_spec_json(const std::string& json);

// Reads and parses a spec file. Paths inside the spec stay as written; translation resolves
// relative ones against spec_base_dir(path) (see TranslateOptions).
JobSpec load_spec_file(const std::string& path);

// The directory relative paths in the spec file at `spec_path` are resolved against.
std::string spec_base_dir(const std::string& spec_path);

// Pretty protobuf JSON with the proto (snake_case) field names of the contract.
std::string to_json(const JobSpec& spec);
void save_spec_file(const JobSpec& spec, const std::string& path);
// `text` into `path` through a temporary file and a rename (a reader sees the old file or the
// new one, never half of it); throws naming the path.
void write_file_atomically(const std::string& path, const std::string& text);

// What a checkpoint is of (core/checkpoint.h): the spec's bytes without the thread count, which
// changes the wall time, not the results, serialized deterministically with every -0.0 made 0.0
// (so that a spec and the one read back from its JSON agree). Resuming under another
// fingerprint is refused.
std::string fingerprint(const JobSpec& spec);

// How a checkpoint taken for the spec with fingerprint `print` may go on as a run of `spec`:
// kSame, the same spec; kOtherDuration, the same but for solver.duration_s — the run extended
// (or ended earlier). Nothing but the loop's end depends on the duration, so such a run passes
// through the same states: an extension from the shorter run's checkpoint is the longer run,
// as long as it lies before the new end (docs/architecture.md, "Checkpoints"); the callers
// check that.
enum class Continuation { kNone, kSame, kOtherDuration };
Continuation continuation(const JobSpec& spec, const std::string& print);

// Applies one "path=value" assignment (the CLI's --set):
//   scalars        field.magnitude_t=0.04, solver.seed=7, name=sweep-3
//   enums by name  solver.method=IMPLICIT            bools  field.clockwise=true (or 1/0)
//   repeated       magnetization.per_cilium_deg=90,60,30  (comma list replaces the list; empty clears)
//   vectors        geometry.placement_offset_m=0,0,0.0023
//   list items     constraints.clamped[0].max_m.z=0.001  (index == size appends)
// Nested messages are created on demand; setting a member of a oneof clears its siblings.
// Field names may also be given in their JSON (lowerCamel) form.
void apply_override(JobSpec& spec, const std::string& assignment);
void apply_override(JobSpec& spec, const std::string& path, const std::string& value);

}  // namespace metachron::spec

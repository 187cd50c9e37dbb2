#pragma once
// Validation of a JobSpec on its own (no mesh needed): every problem, each with its field path
// and the allowed range, in schema order. Checks that need the mesh (list lengths against the
// cilia count, node selections that select nothing, file parse errors) run in to_scene()
// (translate.h) and are reported the same way.
#include <cstddef>
#include <vector>

#include "spec/spec_error.h"
#include "metachron/v1/jobspec.pb.h"

namespace metachron::spec {

// Limits a spec may not exceed; the daemon may impose tighter ones of its own.
inline constexpr std::size_t kMaxContentBytes = std::size_t{64} << 20;  // lammps_data.content
inline constexpr std::size_t kMaxPathChars = 4096;                    // lammps_data.path (PATH_MAX)
inline constexpr double kMaxDurationS = 1e4;
inline constexpr double kMaxTimeStepS = 1e-3;
inline constexpr double kMaxFrames = 1e7;
inline constexpr double kMaxSteps = 1e12;
inline constexpr double kMinImplicitStepS = 1e-5;  // smallest fixed solver.time_step_s with IMPLICIT
inline constexpr int kMaxThreads = 64;

std::vector<FieldError> validate(const v1::JobSpec& spec);

namespace detail {
// Pieces of validate(), by section (validate_*.cpp).
void validate_numbers(const v1::JobSpec& spec, std::vector<FieldError>& out);
void validate_geometry(const v1::JobSpec& spec, std::vector<FieldError>& out);
void validate_contact(const v1::JobSpec& spec, std::vector<FieldError>& out);
}  // namespace detail

}  // namespace metachron::spec

#pragma once
// The design mode (solver.mode DESIGN; docs/solvers.md, "The design mode"): a deterministic
// reduced model for design loops. It is the spec with the implicit solver, no noise and the
// design wall in place of the decks' floor laws: a cohesive zone (adhesion falling C1 to zero
// over a zone length, no jump at lift-off) and mollified Coulomb friction (no stick spring, no
// history), so that large steps can follow lift-off and landing. Its constants are the ones
// calibrated against the faithful (noisy, explicit) 12-s runs; docs/validation.md gives the
// error against the faithful mode for every preset with noisy runs.
#include <string>
#include <vector>

#include "spec/spec_error.h"
#include "metachron/v1/jobspec.pb.h"

namespace metachron::spec {

namespace design {
inline constexpr double kCohesionJPerM2 = 0.015;    // the design wall's adhesion energy
inline constexpr double kZoneLengthM = 1e-5;        // its cohesive zone's length
inline constexpr double kSlipVelocityMPerS = 0.05;  // its friction's mollifier: noise-like, docs/contact.md §4.7
// The conditions of the calibration: the crawling presets at the decks' field and 12.0005-s
// period, on the decks' wall (modulus, friction coefficient 1).
inline constexpr double kCalibratedPeriodS = 12.0005;
inline constexpr double kPeriodTolerance = 0.02;      // relative
inline constexpr double kCalibratedFrictionCoefficient = 1;
}  // namespace design

bool is_design_mode(const v1::JobSpec& spec);

// The spec the mode runs: a FAITHFUL spec unchanged; a DESIGN spec with the solver and floor
// laws of the design mode (proto: Solver.Mode). validate() and to_scene() read this.
v1::JobSpec resolve_mode(const v1::JobSpec& spec);

// A mode value the schema does not know (e.g. from a binary request), naming solver.mode; what
// the mode refuses of the resolved spec is validate()'s.
void validate_mode(const v1::JobSpec& spec, std::vector<FieldError>& out);

// Where a DESIGN spec leaves the conditions of its calibration, one sentence each (the
// summary's warnings); empty for FAITHFUL.
std::vector<std::string> design_calibration_warnings(const v1::JobSpec& spec);

}  // namespace metachron::spec

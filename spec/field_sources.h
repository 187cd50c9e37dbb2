#pragma once
// Internal: the field's program in time and its non-uniform sources (docs/fields.md) — their
// range checks (validate()) and their translation into core units (to_scene()), including the
// tabulated field's file and the checks against where the body starts.
#include <vector>

#include "core/scene/scene.h"
#include "spec/checks.h"
#include "spec/translate.h"

namespace metachron::spec::detail {

void validate_field_program_and_sources(const v1::Field& field, Checker& c);

// The uniform field's program (empty when the spec sets none).
MotionProgram translate_program(const v1::TimeProgram& p);

// The sources in core units; `body` is the body's bounding box at the start (mm, placed). A
// problem (an unreadable table, a source inside the body, a grid that does not cover it) goes
// to `errors` naming its field.
std::vector<FieldSource> translate_field_sources(const v1::Field& field, const Box& body,
                                                 const TranslateOptions& options,
                                                 std::vector<FieldError>& errors);

}  // namespace metachron::spec::detail

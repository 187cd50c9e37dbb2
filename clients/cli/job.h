#pragma once
// What every spec-taking subcommand does first: read SPEC.json, apply --set and --threads,
// translate to a Scene.
#include <string>

#include "clients/cli/cli.h"
#include "core/model/model.h"
#include "core/scene/scene.h"
#include "spec/prepare.h"
#include "spec/spec_io.h"
#include "spec/translate.h"

namespace metachron::cli {

struct Job {
  std::string spec_path;
  spec::JobSpec spec;                 // overrides applied
  spec::TranslateOptions options;     // relative paths against the spec file's directory
};

// A preset's spec (spec/presets.h); reference_dir (made absolute) selects the decks'
// meshes. Throws spec::SpecError for an unknown name.
// A preset's spec: on native meshes, or with reference_dir (or `decks`: the directory found by
// spec::find_reference_dir, said on stderr) on the decks' own data files.
spec::JobSpec preset_spec(const std::string& name, const std::optional<std::string>& reference_dir, bool decks = false);

// Exactly one SPEC argument (or --preset NAME); throws UsageError / spec::SpecError.
Job load_job(const Args& args, const std::string& command);

// to_scene() with the spec file's directory as the base of relative paths.
Scene build_scene(const Job& job);

// spec::prepare() (spec/prepare.h) with the job's options, its ModelError turned into BadInput
// ("cannot build the model: ...").
spec::Prepared prepare_job(const Job& job);

// --out is required by `command`.
std::string require_out(const Args& args, const std::string& command);

}  // namespace metachron::cli

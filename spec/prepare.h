#pragma once
// The one path from a job spec to a model, shared by the CLI (`run`, `export-lammps`, `results
// --vtk`), the daemon's runner and the benchmarks: to_scene() (validation and translation;
// SpecError with every field path), then compile() (ModelError when the scene cannot become a
// model). Admission runs the first half only (the mesh and its checks, to answer at
// submission), with the same options; the runner does not keep admission's Scene but prepares
// again, since a queued job may wait for hours or across a restart and a Scene holds the mesh.
#include <string>

#include "core/model/model.h"
#include "spec/translate.h"

namespace metachron::spec {

struct Prepared {
  Scene scene;  // what the model was compiled from (export needs its file coefficients)
  Model model;
};

Prepared prepare(const v1::JobSpec& spec, const TranslateOptions& options = {});

// The daemon's options: relative data-file paths resolve against `allowed_dir`, and a path that
// leaves it is refused. (A daemon without such a directory refuses every data-file path at
// admission, before translation.)
TranslateOptions confined_to(const std::string& allowed_dir);

}  // namespace metachron::spec

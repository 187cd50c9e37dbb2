#pragma once
// Export of a compiled model for LAMMPS (the reference layout): data file + per-node magnetic
// force files (reference convention: field of magnitude kReferenceFieldT along +x; the deck
// rotates and scales them) + gravity file + a deck snippet with the scale and field program.
#include <string>

#include "core/model/model.h"

namespace metachron {

inline constexpr double kReferenceFieldT = 0.040;  // the reference files' B_a = 40 "mT"

struct ExportedFiles {
  std::string data_file, forcex, forcey, forcez, gravity, deck;
};

// `scene` is the scene the model was compiled from (for file coefficients and ids).
ExportedFiles export_lammps(const Scene& scene, const Model& model, const std::string& dir);

}  // namespace metachron

#pragma once
// Internal pieces of to_scene() (translate*.cpp). Each appends its problems to `errors` and
// returns what it could build, so that one call reports everything.
#include <optional>
#include <string>
#include <vector>

#include "core/mesh/hex_mesh.h"
#include "core/mesh/lammps_data.h"
#include "core/scene/scene.h"
#include "spec/translate.h"

namespace metachron::spec::detail {

struct GeometryOut {
  bool ok = false;                    // false: `mesh` is unusable, skip mesh-dependent steps
  HexMesh mesh;                       // mm, element_part = cilium index or kSubstratePart
  std::optional<LammpsData> file;     // imported file (its coefficients when file_coefficients)
  bool file_coefficients = false;
  std::vector<double> wave_position;  // per cilium: (i - 1) d in mm, the wave's phase distance
  std::vector<NodeSelector> clamps;   // clamps implied by the geometry (native meshes)
  std::string source_path;            // spec path naming the mesh source, for messages
};

GeometryOut translate_geometry(const v1::JobSpec& spec, const TranslateOptions& options,
                               std::vector<FieldError>& errors);

// Per-element magnetization (A/m) for the cilia of `g`.
std::vector<Vec3> translate_magnetization(const v1::JobSpec& spec, const GeometryOut& g,
                                          std::vector<FieldError>& errors);

// Per-element material (core units) from `materials` with defaults, or the file's moduli.
// The cilia's and the substrate's materials per element, then materials.regions over them; a
// region that selects no element is an error in `errors`.
std::vector<Material> translate_materials(const v1::JobSpec& spec, const GeometryOut& g,
                                          std::vector<FieldError>& errors);

// Reads a file the spec names (at `field`), resolved against the options' base directory and
// kept inside their allowed root; nullopt after adding the problem to `errors`.
std::optional<std::string> read_spec_file(const std::string& spec_path, const std::string& field,
                                          const TranslateOptions& options, std::string& resolved,
                                          std::vector<FieldError>& errors);

// A spec NodeBox in mm (absent bounds unbounded).
Box to_box(const v1::NodeBox& box);

}  // namespace metachron::spec::detail

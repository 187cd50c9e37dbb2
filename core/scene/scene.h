#pragma once
// A Scene is everything the user chose, already validated and in core units (mm, mg, ms):
// geometry, materials, magnetization, field program, constraints, solver settings.
// compile() (model/compile.h) turns it into an immutable Model. The protobuf JobSpec is
// translated into a Scene by the spec library (scene/spec_*); the core itself never sees protobuf.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/contact/contact_settings.h"
#include "core/field/field_source.h"
#include "core/mesh/hex_mesh.h"
#include "core/mesh/lammps_data.h"
#include "core/util/vec3.h"

namespace metachron {

struct Material {
  double shear_modulus = 0;  // mu, kPa
  double lame_lambda = 0;    // lambda, kPa
  double density = 0;        // g/cm^3
};

// Where the lattice coefficients come from.
enum class CoefficientSource {
  kDerived,  // exact: 2x2x2-Gauss springs, exact volumes, lumped masses, unclustered
  kFile,     // reference parity: the data file's quantised bond coefficients, v0, moduli, masses
};

// Uniform field rotating in the x-z plane (optionally tilted about x), switched on after a
// delay (the decks' gravity-only relaxation) and optionally ramped up.
struct FieldProgram {
  double magnitude_t = 0;       // |B|, tesla
  double rate_rad_per_ms = 0;   // rotation rate, >= 0
  double initial_angle_rad = 0; // angle from +x toward +z when the field starts
  bool clockwise = false;       // angle decreasing with time (from +z toward +x)
  double start_ms = 0;          // field is zero before this time; angle and ramp count from it
  double ramp_ms = 0;           // magnitude rises linearly over this time (0 = at once)
  double tilt_rad = 0;          // rotation plane tilted about +x by this angle (breaks the
                                // symmetry that makes a single cilium snap to a random side)
  // When set, the angle and magnitude follow it instead of the constant rate: the angle is
  // initial_angle_rad +- the program's angle (the sense as `clockwise`), |B| is scaled by its
  // scale (docs/fields.md, "Programs").
  MotionProgram program{};
};

// A set of nodes picked by a box in the mesh's own coordinates (before placement offset).
struct NodeSelector {
  Box box;
};

struct AxisLock {      // zero the force on the selected nodes along the flagged axes
  NodeSelector nodes;
  bool x = false, y = false, z = false;
};

struct Constraints {
  std::vector<NodeSelector> clamped;  // position fixed at the reference, velocity zero
  std::vector<AxisLock> locks;        // force components zeroed after all other forces
};

enum class SolverMethod { kExplicit, kImplicit };

// FAITHFUL: the spec as written. DESIGN: the deterministic reduced model of the spec layer's
// design mode (spec/design_mode.h), already resolved into the settings below.
enum class SolverMode { kFaithful, kDesign };

struct SolverSettings {
  SolverMode mode = SolverMode::kFaithful;
  // Where a DESIGN run leaves the conditions of its calibration (the summary's warnings).
  std::vector<std::string> mode_warnings;
  SolverMethod method = SolverMethod::kExplicit;
  double time_step = 0;       // ms; 0 = automatic from the linearised stability limit
  double duration = 0;        // ms
  double drag_time = 0;       // ms; 0 = no Langevin drag
  double temperature = 0;     // kT in core energy units (1e-6 J); 0 = deterministic
  std::uint64_t seed = 1;
  int threads = 1;
  bool multi_rate = false;    // EXPLICIT: sub-steps for the nodes near the floor (Model::substeps)
  // Noise replicas (core/replicas.h): the run is repeated with seeds seed, seed + 1, ...
  int replicas = 1;
};

struct OutputSettings {
  double frame_interval = 0;  // ms; 0 = only first and last frame
  int full_state_every = 0;   // 0 = never
};

struct Scene {
  HexMesh mesh;                      // reference coordinates (mm), parts per element
  std::vector<Material> element_material;   // one per element
  // Magnetization of each element in A/m (x-z plane); zero vector = not magnetic.
  std::vector<Vec3> element_magnetization;
  CoefficientSource coefficients = CoefficientSource::kDerived;
  std::optional<LammpsData> file;    // required when coefficients == kFile
  Vec3 placement_offset;             // mm, added to the reference coordinates at t = 0
  FieldProgram field;
  std::vector<FieldSource> field_sources;  // non-uniform sources, superposed on `field`
  double field_source_reach = 0;           // mm: the explicit solvers' FieldCache (0: none)
  Vec3 gravity;                      // acceleration, mm/ms^2 (e.g. (0,0,-0.0098))
  Constraints constraints;
  ContactSettings contact;
  SolverSettings solver;
  OutputSettings output;
};

}  // namespace metachron

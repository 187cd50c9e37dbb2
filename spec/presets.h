#pragma once
// The paper's scenarios as ready-made job specs (docs/presets.md): `metachron presets` lists
// them, `metachron preset NAME [--reference-dir DIR]` prints one, `metachron run --preset NAME`
// runs one. Each preset reproduces its reference deck's loads (docs/model.md §7.3, §7.4, §10):
// the same M·B product, magnetization angles, field start angle and sense of rotation, rotation
// rate, durations, drag, noise level, gravity sign, constraints, placement and contact laws.
//
// Every preset comes in two forms:
//   * native (no reference directory): the mesh from the generators (core/mesh/generators.h)
//     with the paper's dimensions and densities, placed so that its coordinates coincide with
//     the deck's (the same wall height, node selections and tip positions apply);
//   * imported (a reference directory): the deck's own LAMMPS data file with its coefficients
//     (geometry.lammps_data.path = DIR/<file>), for parity with the published runs.
#include <string>
#include <vector>

#include "spec/spec_error.h"
#include "metachron/v1/jobspec.pb.h"

namespace metachron::spec {

// The decks' field: LAMMPS vdisplace slope 0.00008333 revolutions per ms (docs/model.md §7.2),
// 29.9988 deg/s, kept to the digit because the decks' durations are counted in steps; its period,
// 12.00048 s ("12.0005 s" in the docs), is the presets' and the benchmarks' default.
inline constexpr double kDecksRotationRateDegPerS = 29.9988;  // = 0.00008333 * 360 * 1000
inline constexpr double kDecksFieldPeriodS = 360.0 / kDecksRotationRateDegPerS;

struct PresetInfo {
  std::string name;            // e.g. "crawl-anti-6d" (docs/service.md: a contract)
  std::string scenario;        // "single-cilium", "metachronal", "rolling", "crawling"
  std::string description;     // one paragraph: geometry, pattern (both k labels), loads, time
  std::string reference_file;  // the deck's data file, relative to the reference directory
};

// All presets, in the order `metachron presets` lists them.
const std::vector<PresetInfo>& preset_list();

// nullptr when there is no such preset.
const PresetInfo* find_preset(const std::string& name);

struct PresetOptions {
  // Empty: native geometry. Otherwise the directory holding the reference data (the layout of
  // shared/reference: single_cilium/, metachronal_antiplectic/, crawling/); the data file path
  // is written as reference_dir + "/" + reference_file, and resolved like any relative path
  // in a spec (against the spec file's directory; the CLI passes an absolute directory).
  std::string reference_dir;
};

// The full spec of preset `name`. Throws SpecError at path "preset" naming the known presets
// when there is no such preset.
v1::JobSpec make_preset(const std::string& name, const PresetOptions& options = {});

}  // namespace metachron::spec

#pragma once
// JobSpec (SI, protobuf) -> Scene (core units mm/mg/ms/kPa, plain C++). This is the only place
// where the API's units and conventions meet the core's (core/util/units.h):
//   lengths m -> mm, times s -> ms, moduli Pa -> kPa, densities kg/m^3 -> g/cm^3,
//   accelerations m/s^2 -> mm/ms^2, energies J -> 1e-6 J, angles deg -> rad, rates deg/s -> rad/ms;
//   field (T) and magnetization (A/m) stay SI (the core's magnetic load takes them as they are).
#include <string>
#include <vector>

#include "core/scene/scene.h"
#include "spec/spec_error.h"
#include "metachron/v1/jobspec.pb.h"

namespace metachron::spec {

struct TranslateOptions {
  // Relative geometry.lammps_data.path values are resolved against this directory (the spec
  // file's: spec_base_dir()); empty = the working directory.
  std::string base_dir;
  // When set (the daemon), data files must resolve inside this directory; others are refused.
  std::string allowed_root;
};

// validate() + the checks that need the mesh (per-cilium list length, node boxes that select
// nothing, data-file parse errors, magnetization without magnetic elements), then the Scene.
// Throws SpecError carrying every problem found.
Scene to_scene(const v1::JobSpec& spec, const TranslateOptions& options = {});

// The contact part of the Scene (core/contact/contact_settings.h) in core units; to_scene()
// fills Scene::contact with it.
ContactSettings to_contact_settings(const v1::JobSpec& spec);

}  // namespace metachron::spec

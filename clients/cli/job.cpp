#include "clients/cli/job.h"

#include "core/model/compile.h"
#include "core/util/errors.h"
#include "spec/validate.h"

namespace metachron::cli {

Job load_job(const Args& args, const std::string& command) {
  Job job;
  if (args.preset) {
    if (!args.positional.empty())
      throw UsageError(command + ": give SPEC.json or --preset NAME, not both");
    job.spec = preset_spec(*args.preset, args.reference_dir, args.decks);
  } else {
    if (args.reference_dir || args.decks)
      throw UsageError(command + ": --reference-dir and --decks go with --preset NAME");
    if (args.positional.empty()) throw UsageError(command + ": missing SPEC.json (or --preset NAME)");
    if (args.positional.size() > 1)
      throw UsageError(command + ": one SPEC.json expected, got also '" + args.positional[1] + "'");
    job.spec_path = args.positional[0];
    job.spec = spec::load_spec_file(job.spec_path);
  }
  // Every --set is tried so that all bad overrides are reported together.
  std::vector<spec::FieldError> errors;
  for (const auto& s : args.sets) {
    try {
      spec::apply_override(job.spec, s);
    } catch (const spec::SpecError& e) {
      for (const auto& fe : e.errors()) errors.push_back({fe.path, fe.message + " (in --set " + s + ")"});
    }
  }
  if (!errors.empty()) {
    // Report the rest of the spec's problems too: one round trip instead of several.
    for (auto& fe : spec::validate(job.spec)) errors.push_back(std::move(fe));
    throw spec::SpecError(std::move(errors));
  }
  if (args.threads) job.spec.mutable_solver()->set_threads(static_cast<unsigned>(*args.threads));
  if (args.cycles) {
    // Whole field cycles after the field's start (the robots' 0.3-s relaxation before it).
    const auto& f = job.spec.field();
    if (!(f.rotation_rate_deg_per_s() > 0))
      throw UsageError(command + ": --cycles needs a field that turns at a constant rate (field.rotation_rate_deg_per_s > 0); "
                       "set solver.duration_s instead");
    job.spec.mutable_solver()->set_duration_s(f.start_time_s() + *args.cycles * 360.0 / f.rotation_rate_deg_per_s());
  }
  // A preset's data paths are absolute (preset_spec); a spec file's relative ones resolve
  // against its directory.
  if (!job.spec_path.empty()) job.options.base_dir = spec::spec_base_dir(job.spec_path);
  return job;
}

Scene build_scene(const Job& job) { return spec::to_scene(job.spec, job.options); }

spec::Prepared prepare_job(const Job& job) {
  try {
    return spec::prepare(job.spec, job.options);
  } catch (const ModelError& e) {
    throw BadInput(std::string("cannot build the model: ") + e.what());
  }
}

std::string require_out(const Args& args, const std::string& command) {
  if (!args.out) throw UsageError(command + ": --out DIR is required");
  return *args.out;
}

}  // namespace metachron::cli

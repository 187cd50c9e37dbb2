// `metachron presets` and `metachron preset NAME [--reference-dir DIR]` (spec/presets.h).
#include <filesystem>
#include <iostream>

#include <google/protobuf/util/json_util.h>

#include "clients/cli/job.h"
#include "spec/reference_dir.h"
#include "spec/presets.h"

namespace metachron::cli {

namespace {

// The full spec: unlike spec::to_json, fields at their default (0, false, the first enum value)
// are printed too, so that every setting of the preset is visible and editable. Unset optional
// fields (their documented defaults) and unchosen oneof members stay out.
std::string full_json(const spec::JobSpec& s) {
  std::string out;
  google::protobuf::util::JsonPrintOptions o;
  o.add_whitespace = true;
  o.preserve_proto_field_names = true;
  o.always_print_primitive_fields = true;
  const auto status = google::protobuf::util::MessageToJsonString(s, &out, o);
  if (!status.ok()) throw std::runtime_error("cannot print spec: " + std::string(status.message()));
  return out;
}

}  // namespace

spec::JobSpec preset_spec(const std::string& name, const std::optional<std::string>& given, bool decks) {
  spec::PresetOptions o;
  if (given && decks) throw UsageError("--decks finds the decks' directory itself: give it or --reference-dir DIR, not both");
  std::optional<std::string> reference_dir = given;
  if (decks) {
    const spec::ReferenceLocation where = spec::find_reference_dir(METACHRON_REFERENCE_DIR_BESIDE_CHECKOUT);
    if (where.dir.empty()) throw UsageError("--decks: " + spec::describe(where));
    std::cerr << "metachron: the decks' data: " << spec::describe(where) << "\n";
    reference_dir = where.dir;
  }
  if (reference_dir) {
    // Absolute, so that the printed spec runs from wherever it is saved.
    std::error_code ec;
    const auto dir = std::filesystem::weakly_canonical(std::filesystem::absolute(*reference_dir), ec);
    if (ec || !std::filesystem::is_directory(dir))
      throw UsageError("--reference-dir: '" + *reference_dir + "' is not a directory" +
                       (decks ? "" : " (--decks finds the decks by itself)"));
    o.reference_dir = dir.string();
  }
  return spec::make_preset(name, o);
}

int cmd_presets(const Args& args) {
  if (!args.positional.empty())
    throw UsageError("presets takes no argument (did you mean `metachron preset " +
                     args.positional[0] + "`?)");
  for (const auto& p : spec::preset_list()) std::cout << p.name << "\n    " << p.description << "\n";
  return kExitOk;
}

int cmd_preset(const Args& args) {
  if (args.positional.size() != 1)
    throw UsageError("preset: give exactly one NAME (see metachron presets)");
  Args as_job = args;  // --set overrides apply to the printed spec, as they would to a run
  as_job.preset = args.positional[0];
  as_job.positional.clear();
  const Job job = load_job(as_job, "preset");
  std::cout << full_json(job.spec);
  return kExitOk;
}

}  // namespace metachron::cli

// libFuzzer target: a JobSpec as protobuf JSON through what admission does with a submission:
// parse, validate, translate to a Scene (the mesh built, the mesh-dependent checks run). The
// model's compilation is left out: its stable-step estimate runs the force loops for a few
// hundred iterations, seconds per input under the sanitizers. The contract under test (docs/service.md "One schema"): every bad input ends in a
// SpecError naming its field; nothing else may escape, crash or trip a sanitizer. JSON that
// parses must also survive a round trip through to_json() unchanged.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/mesh/generators.h"
#include "spec/geometry_params.h"
#include "spec/spec_io.h"
#include "spec/translate.h"
#include "spec/validate.h"

using namespace metachron;

namespace {
// The fuzzer's throughput matters more than big meshes, which the unit tests cover: a mesh of
// more than this many predicted nodes is validated but not built.
constexpr long long kMaxFuzzNodes = 10000;

bool small_enough(const spec::JobSpec& s) {
  const auto& g = s.geometry();
  if (g.has_carpet()) return predicted_counts(spec::detail::carpet_params(g.carpet())).nodes <= kMaxFuzzNodes;
  if (g.has_single_cilium()) return predicted_counts(spec::detail::single_cilium_params(g.single_cilium())).nodes <= kMaxFuzzNodes;
  return true;  // lammps_data: its content is bounded by the fuzzer's input length
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string json(reinterpret_cast<const char*>(data), size);
  spec::JobSpec parsed;
  try {
    parsed = spec::parse_spec_json(json);
  } catch (const spec::SpecError&) {
    return 0;
  }
  // The JSON written for a spec (a run folder's spec.json, the daemon's store) reads back as the
  // same spec: the same fingerprint, which is what a checkpoint is checked against. (Not the same
  // JSON text: in this clang build, against Debian's GCC-built libprotobuf, the printer's field
  // order for such messages varies from call to call; the GCC build prints one order.)
  const spec::JobSpec again = spec::parse_spec_json(spec::to_json(parsed));
  if (spec::fingerprint(again) != spec::fingerprint(parsed)) std::abort();
  if (!spec::validate(parsed).empty() || !small_enough(parsed)) return 0;
  try {
    spec::TranslateOptions options;
    options.allowed_root = "/nonexistent-fuzz-root";  // the daemon's confinement: no file reads
    const Scene scene = spec::to_scene(parsed, options);
    if (scene.mesh.node_count() <= 0) std::abort();
  } catch (const spec::SpecError&) {
  }
  return 0;
}

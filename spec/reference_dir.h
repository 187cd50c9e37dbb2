#pragma once
// Where the published decks' data is (the presets' deck meshes, the paper checks, the tests),
// found one way everywhere: METACHRON_REFERENCE_DIR, then the cache scripts/fetch-reference.sh
// writes (${XDG_CACHE_HOME:-~/.cache}/metachron/reference), then ../shared/reference beside the
// checkout (CI's layout). docs/presets.md, "The decks' data".
#include <string>
#include <vector>

namespace metachron::spec {

struct ReferenceLocation {
  std::string dir;     // the first that exists; "" when none does
  std::string source;  // how it was found: "METACHRON_REFERENCE_DIR", "the fetch script's cache", ...
  std::vector<std::string> searched;  // every place looked at, in order, for the message when none
};

// `beside_checkout`: the last place, e.g. the build's configured ../shared/reference ("" = none).
ReferenceLocation find_reference_dir(const std::string& beside_checkout);

// "DIR (from SOURCE)", or the sentence that says where it looked and how to fetch the decks.
std::string describe(const ReferenceLocation& where);

}  // namespace metachron::spec

#include "spec/reference_dir.h"

#include <cstdlib>
#include <filesystem>

namespace metachron::spec {

namespace {
std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : std::string();
}

std::string fetch_cache() {
  const std::string xdg = env("XDG_CACHE_HOME"), home = env("HOME");
  if (!xdg.empty()) return xdg + "/metachron/reference";
  return home.empty() ? std::string() : home + "/.cache/metachron/reference";
}
}  // namespace

ReferenceLocation find_reference_dir(const std::string& beside_checkout) {
  ReferenceLocation r;
  const std::pair<std::string, std::string> places[] = {
      {env("METACHRON_REFERENCE_DIR"), "METACHRON_REFERENCE_DIR"},
      {fetch_cache(), "the fetch script's cache"},
      {beside_checkout, "beside the checkout"},
  };
  for (const auto& [dir, source] : places) {
    if (dir.empty()) continue;
    r.searched.push_back(dir + " (" + source + ")");
    std::error_code ec;
    // A directory with the decks' layout (an empty cache or a stray folder does not count).
    if (std::filesystem::is_directory(dir + "/crawling", ec) || std::filesystem::is_directory(dir + "/single_cilium", ec)) {
      r.dir = std::filesystem::weakly_canonical(std::filesystem::absolute(dir), ec).string();
      r.source = source;
      return r;
    }
  }
  return r;
}

std::string describe(const ReferenceLocation& where) {
  if (!where.dir.empty()) {
    std::string s = where.dir + " (from " + where.source;
    for (size_t i = 0; i + 1 < where.searched.size(); ++i) s += "; no decks in " + where.searched[i];
    return s + ")";
  }
  std::string s = "the decks' data was not found (looked in";
  for (size_t i = 0; i < where.searched.size(); ++i) s += (i ? ", " : " ") + where.searched[i];
  if (where.searched.empty()) s += " no place: METACHRON_REFERENCE_DIR and HOME are unset";
  return s + "); scripts/fetch-reference.sh fetches them into the cache";
}

}  // namespace metachron::spec

#pragma once
// Where the tests find the reference data, and what a test that needs it does without it.
//
// The reference (the published LAMMPS decks' inputs, and LAMMPS trajectories of them) is never
// in the repository: CI keeps it beside the checkout (../shared/reference, the configured
// default), a user fetches the decks with scripts/fetch-reference.sh and points the tests at
// them with METACHRON_REFERENCE_DIR=DIR (at run time) or -DMETACHRON_REFERENCE_DIR=DIR (at
// configure time). Without it a test that needs it is skipped with one line saying what is
// missing and how to get it; with METACHRON_REQUIRE_REFERENCE=1 (as .ci/run sets) it fails
// instead, so CI runs every test.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace metachron::testing {

// As spec/reference_dir.h finds it: $METACHRON_REFERENCE_DIR, the fetch script's cache, then the
// configured directory (CMake's own search at configure time, ../shared/reference by default).
inline std::string reference_dir() {
  const char* env = std::getenv("METACHRON_REFERENCE_DIR");
  if (env && *env) return env;
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  const std::string cache = xdg && *xdg ? std::string(xdg) + "/metachron/reference"
                            : home && *home ? std::string(home) + "/.cache/metachron/reference"
                                            : std::string();
  std::error_code ec;
  if (!cache.empty() && std::filesystem::is_directory(cache + "/crawling", ec)) return cache;
  return METACHRON_REFERENCE_DIR;
}

inline std::string reference_path(const std::string& rel) { return reference_dir() + "/" + rel; }

inline bool reference_required() {
  const char* env = std::getenv("METACHRON_REQUIRE_REFERENCE");
  return env && std::string(env) == "1";
}

// "" when `path` exists, else the one line that says what is missing and how to get it.
inline std::string reference_missing(const std::string& path) {
  if (std::filesystem::exists(path)) return "";
  const bool trajectory = path.find("/trajectories/") != std::string::npos;
  return "reference data missing: " + path +
         (trajectory ? " (LAMMPS trajectories: they come with CI's shared/reference only)"
                     : " (the published decks: scripts/fetch-reference.sh fetches them; then "
                       "METACHRON_REFERENCE_DIR=DIR ctest)");
}

}  // namespace metachron::testing

// Skips the test (fails it under METACHRON_REQUIRE_REFERENCE=1) when `path` is missing.
#define REQUIRE_REFERENCE_PATH(path)                                                       \
  do {                                                                                     \
    const std::string metachron_missing_ = ::metachron::testing::reference_missing(path); \
    if (!metachron_missing_.empty()) {                                                     \
      if (::metachron::testing::reference_required()) FAIL() << metachron_missing_;        \
      GTEST_SKIP() << metachron_missing_;                                                  \
    }                                                                                      \
  } while (0)

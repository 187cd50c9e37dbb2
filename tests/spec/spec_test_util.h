#pragma once
// Helpers shared by the spec tests: reference files, example specs, error matching.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "spec/spec_io.h"
#include "spec/translate.h"
#include "spec/validate.h"
#include "tests/common/reference_dir.h"

namespace metachron::spec::testing {

inline std::string reference(const std::string& rel) { return ::metachron::testing::reference_path(rel); }
inline std::string example(const std::string& name) {
  return std::string(METACHRON_SOURCE_DIR) + "/examples/" + name;
}
inline bool have_reference() {
  return std::filesystem::exists(reference("crawling/robot_20x1.lam")) &&
         std::filesystem::exists(reference("single_cilium/cilium.lam"));
}

// The example specs with the data file pointed at the configured reference directory (the
// examples' own relative path assumes the default layout: ../shared/reference beside the checkout).
inline JobSpec crawl_spec() {
  JobSpec s = load_spec_file(example("crawl_anti_6d_reference.json"));
  s.mutable_geometry()->mutable_lammps_data()->set_path(reference("crawling/robot_20x1.lam"));
  return s;
}
inline JobSpec single_spec() {
  JobSpec s = load_spec_file(example("single_cilium_reference.json"));
  s.mutable_geometry()->mutable_lammps_data()->set_path(reference("single_cilium/cilium.lam"));
  return s;
}

// The errors `f` throws as SpecError (empty if it does not throw).
inline std::vector<FieldError> errors_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SpecError& e) {
    return e.errors();
  }
  return {};
}

inline std::string describe(const std::vector<FieldError>& errors) {
  std::string s;
  for (const auto& e : errors) s += "\n  " + e.to_string();
  return s.empty() ? " (none)" : s;
}

// An error at exactly `path` whose message contains `text`.
inline ::testing::AssertionResult has_error(const std::vector<FieldError>& errors,
                                            const std::string& path, const std::string& text = "") {
  for (const auto& e : errors)
    if (e.path == path && e.message.find(text) != std::string::npos)
      return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "no error at '" << path << "' containing '" << text << "'; got:" << describe(errors);
}

}  // namespace metachron::spec::testing

// Skipped with one line without the decks, failed under METACHRON_REQUIRE_REFERENCE=1 (CI):
// tests/common/reference_dir.h.
#define REQUIRE_REFERENCE()                                                               \
  do {                                                                                    \
    REQUIRE_REFERENCE_PATH(::metachron::spec::testing::reference("crawling/robot_20x1.lam")); \
    REQUIRE_REFERENCE_PATH(::metachron::spec::testing::reference("single_cilium/cilium.lam")); \
  } while (0)

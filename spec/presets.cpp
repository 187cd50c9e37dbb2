// The preset table (names are a contract: docs/service.md) and the lookup.
#include "spec/presets.h"

#include <array>

#include "spec/preset_decks.h"

namespace metachron::spec {

namespace {

using detail::PresetDef;
using detail::Scenario;

// Magnetization patterns of the decks' force files (docs/model.md §7.4). The crawling suffix "Nd"
// is the files' phase step of 180/N degrees per pitch (k = pi/(N d)); the paper labels the
// same cases by twice that wave vector (k = 2 pi/(N d), "lambda = N d").
constexpr std::array<PresetDef, 14> kPresets{{
    {"single-cilium-0", Scenario::kSingle, 0, 0, ""},
    {"single-cilium-30", Scenario::kSingle, 30, 0, ""},
    {"single-cilium-60", Scenario::kSingle, 60, 0, ""},
    {"single-cilium-90", Scenario::kSingle, 90, 0, ""},
    {"wave-symplectic", Scenario::kMetachronal, 225, 42.5, ""},
    {"wave-antiplectic", Scenario::kMetachronal, 225, -42.5, ""},
    {"rolling", Scenario::kRolling, 225, -42.5, ""},
    {"crawl-anti-0d", Scenario::kCrawling, 90, 0, "k = 0"},
    {"crawl-anti-6d", Scenario::kCrawling, 90, -30, "lambda = 6d"},
    {"crawl-anti-10d", Scenario::kCrawling, -90, -18, "lambda = 10d"},
    {"crawl-anti-20d", Scenario::kCrawling, 180, -9, "lambda = 20d"},
    {"crawl-sym-6d", Scenario::kCrawling, 0, 30, "lambda = 6d"},
    {"crawl-sym-10d", Scenario::kCrawling, -90, 18, "lambda = 10d"},
    {"crawl-sym-20d", Scenario::kCrawling, 0, 9, "lambda = 20d"},
}};

const PresetDef* find_def(const std::string& name) {
  for (const auto& d : kPresets)
    if (name == d.name) return &d;
  return nullptr;
}

}  // namespace

const std::vector<PresetInfo>& preset_list() {
  static const std::vector<PresetInfo> list = [] {
    std::vector<PresetInfo> out;
    for (const auto& d : kPresets) {
      const auto& deck = detail::deck(d.scenario);
      out.push_back({d.name, deck.scenario_name, detail::describe_preset(d), deck.reference_file});
    }
    return out;
  }();
  return list;
}

const PresetInfo* find_preset(const std::string& name) {
  for (const auto& p : preset_list())
    if (p.name == name) return &p;
  return nullptr;
}

v1::JobSpec make_preset(const std::string& name, const PresetOptions& options) {
  const PresetDef* def = find_def(name);
  if (!def) {
    std::string known;
    for (const auto& d : kPresets) known += std::string(known.empty() ? "" : ", ") + d.name;
    throw SpecError("preset", "unknown preset '" + name + "'; known presets: " + known);
  }
  return detail::build_preset(*def, options.reference_dir);
}

}  // namespace metachron::spec

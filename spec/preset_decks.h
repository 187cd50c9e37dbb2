#pragma once
// Internal: the reference decks' numbers behind the presets (docs/model.md §7.3, §7.4, §10;
// docs/contact.md §9), in SI units as the spec takes them. presets.cpp lists the presets;
// preset_build.cpp turns a deck and a magnetization pattern into a JobSpec.
#include <string>

#include "metachron/v1/jobspec.pb.h"
#include "spec/presets.h"

namespace metachron::spec::detail {

enum class Scenario { kSingle, kMetachronal, kRolling, kCrawling };

// The remanent magnetization every preset uses. The decks multiply force files made for
// B_a B_r / 1000 = 1.6 (robots) or 0.8 (single cilium) by a scale factor; "40" behaves like a
// magnetization of 40 kA/m in a field of 40 mT (docs/model.md §7.3), so with M = 40 kA/m the
// decks' loads are |B| = M·B / M: single 1600 Pa -> 0.04 T, metachronal 1920 Pa -> 0.048 T,
// rolling 1440 Pa -> 0.036 T, crawling 720 Pa -> 0.018 T.
inline constexpr double kMagnetizationAPerM = 40e3;

inline constexpr double kRotationRateDegPerS = kDecksRotationRateDegPerS;  // spec/presets.h

inline constexpr double kPitchM = 4e-3;            // cilium centre spacing of every deck
inline constexpr double kDragTimeS = 1e-3;         // fix langevin damp 1.0 (ms)
inline constexpr unsigned kSeed = 699483;          // fix langevin seed of every deck

struct Deck {
  Scenario scenario;
  const char* scenario_name;
  const char* reference_file;   // relative to the reference directory
  int cilia;
  double cilia_density;         // kg/m^3 (substrate: 1070 everywhere)
  double field_t;               // |B| for M = 40 kA/m (see kMagnetizationAPerM)
  double initial_angle_deg;     // field angle when it starts
  bool clockwise;
  double start_s;               // gravity-only relaxation before the field (robots: 0.3 s)
  double actuation_s;           // field-on time (the decks' main run)
  double time_step_s;           // the deck's time step (imported form)
  double temperature_j;         // fix langevin kT (a noise device, not a temperature)
  double gravity_m_s2;          // signed z component (metachronal: upside down, +9.8)
  double frame_interval_s;
};

// The single-cilium, metachronal, rolling and crawling decks.
const Deck& deck(Scenario s);

// One preset: a deck and its magnetization theta_i = theta0 + step * (i - 1) for cilium
// i = 1.. by increasing x.
struct PresetDef {
  const char* name;
  Scenario scenario;
  double theta0_deg;
  double step_deg;        // per cilium (per pitch)
  const char* paper_label;  // how the paper names the pattern (crawling), or ""
};

// The spec of a preset; reference_dir empty = native geometry.
v1::JobSpec build_preset(const PresetDef& def, const std::string& reference_dir);

// The one-paragraph description `metachron presets` prints.
std::string describe_preset(const PresetDef& def);

}  // namespace metachron::spec::detail

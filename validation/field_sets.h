#pragma once
// The --set overrides the benchmarks and probes use to put a preset's field on another period,
// written one way: every number with %.9g (std::to_string's six decimals turned the 1.20005-s
// period's frame interval, 0.01000042 s, into 0.010000).
#include <cstdio>
#include <string>
#include <vector>

namespace metachron::paper {

// "path=value" with value as %.9g.
inline std::string set_number(const char* path, double value) {
  char b[128];
  std::snprintf(b, sizeof b, "%s=%.9g", path, value);
  return b;
}

// The field rotating with `period_s` from `start_s`, the run ending at `end_s`; frames every
// period / frames_per_period when that is > 0 (else the preset's own interval).
inline std::vector<std::string> field_period_sets(double period_s, double start_s, double end_s,
                                                  int frames_per_period = 0) {
  std::vector<std::string> sets = {set_number("field.rotation_rate_deg_per_s", 360.0 / period_s),
                                   set_number("field.start_time_s", start_s), set_number("solver.duration_s", end_s)};
  if (frames_per_period > 0) sets.push_back(set_number("output.frame_interval_s", period_s / frames_per_period));
  return sets;
}

// The end of `cycles` whole cycles after the start, a hair past it so that the last cycle's
// closing frame is inside the run.
inline double end_of_cycles(double period_s, double start_s, double cycles) {
  return start_s + cycles * period_s * (1 + 1e-9);
}

}  // namespace metachron::paper

#pragma once
// The low-adhesion crawler implicit_profile studies (docs/solvers.md, issue 18), and the tip rows
// it writes for scripts/tips_rms.py.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/field_sets.h"
#include "bench/paper_runs.h"

namespace metachron::bench {

// A preset with the wall's cohesion at 1/100 of the decks' (0.015 J/m^2: the tips lift and land
// every stroke), no noise, the automatic step, the field period and start given, run to end_s
// with `method`; `extra` overrides come last.
inline Model lift_off_model(const std::string& preset, const std::string& ref, double period_s, double start_s,
                            double end_s, const char* method, const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"solver.temperature_j=0", "solver.time_step_s=0",
                                   "contact.wall.cohesion_j_per_m2=0.015",
                                   std::string("solver.method=") + method};
  for (auto& s : field_period_sets(period_s, start_s, end_s)) sets.push_back(s);
  sets.insert(sets.end(), extra.begin(), extra.end());
  return spec::prepare(paper::preset(preset, sets, ref)).model;
}

// One row of tips: t_s, then each cilium's tip (centroid of its tip face) as x, z in mm.
inline void write_tip_row(std::FILE* f, const Model& m, const State& s) {
  std::fprintf(f, "%.6f", s.time * 1e-3);
  for (const auto& c : m.cilia) {
    double x = 0, z = 0;
    for (int i : c.tip_nodes) x += s.x[3 * i], z += s.x[3 * i + 2];
    const double k = 1.0 / std::max<std::size_t>(1, c.tip_nodes.size());
    std::fprintf(f, ",%.7f,%.7f", x * k, z * k);
  }
  std::fprintf(f, "\n");
}

}  // namespace metachron::bench

// One field cycle of a crawling preset with each solver: wall time per cycle, the ratio of the
// two measured in the same run, crawl speed per cycle from each and how far the tip paths are
// apart (docs/solvers.md records the figures).
//   build/bench/bench_solvers [REF_DIR] [--preset NAME] [--case deck|low-adhesion|no-adhesion|design]
//                             [--period-s P] [--start-s S] [--threads N] [--only EXPLICIT|IMPLICIT]
//                             [--set path=value]... [--implicit-set path=value]...
// REF_DIR (default ../shared/reference) selects the decks' meshes (the reference form of the
// preset). --period-s sets the field period (default the decks' 12.0005 s; the explicit solver
// needs about 4.5 h for that cycle on this 2-core machine, so the measured figures use 1.2 s);
// --start-s the gravity-only settling before the field starts (default 0.05 s: the robot
// lands within 20 ms). Thermal noise is off in both runs so that they are comparable.
// --case picks the floor: the decks' adhesive wall (default; the tips stay on the floor), the
// wall's cohesion at 1/100 (0.015 J/m^2: the tips lift and land every stroke) or no adhesion
// at all with friction 0.5, or the design mode (solver.mode=DESIGN for the implicit run; the
// explicit one, multi-rate, gets the same design wall: at the mode's noise-like slip speed the
// explicit step resolves the mollified friction, docs/contact.md §4.7). --set adds any other override to both runs, --implicit-set to
// the implicit one only.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "bench/bench_args.h"
#include "spec/design_mode.h"
#include "validation/field_sets.h"
#include "validation/paper_runs.h"

using namespace metachron;
using namespace metachron::paper;

namespace {

struct Result {
  Run run;
  double speed = 0;  // mm per cycle, centroid x from the field start to one period later
};

// The floor of each --case, as spec overrides.
bool case_sets(const std::string& name, std::vector<std::string>& sets) {
  if (name == "deck") return true;
  if (name == "low-adhesion") {
    sets.push_back("contact.wall.cohesion_j_per_m2=0.015");
    return true;
  }
  if (name == "no-adhesion") {
    sets.push_back("contact.wall.cohesion_j_per_m2=0");
    sets.push_back("contact.wall.friction_coefficient=0.5");
    return true;
  }
  if (name == "design") {  // the design wall for both; main() adds the mode to the implicit run
    char b[64];
    sets.push_back("contact.wall.normal_model=COHESIVE_ZONE");
    std::snprintf(b, sizeof b, "contact.wall.cohesion_j_per_m2=%.17g", spec::design::kCohesionJPerM2);
    sets.push_back(b);
    std::snprintf(b, sizeof b, "contact.wall.cohesive_zone_length_m=%.17g", spec::design::kZoneLengthM);
    sets.push_back(b);
    sets.push_back("contact.wall.tangential_model=MOLLIFIED_COULOMB");
    std::snprintf(b, sizeof b, "contact.wall.slip_velocity_m_per_s=%.17g", spec::design::kSlipVelocityMPerS);
    sets.push_back(b);
    sets.push_back("contact.wall.tangential_damping_ratio=0");
    return true;
  }
  return false;
}

Result run_one(const std::string& preset_name, const std::string& ref, const std::string& method, double period_s,
               double start_s, int threads, const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"solver.temperature_j=0", "solver.time_step_s=0",
                                   "solver.threads=" + std::to_string(threads), "solver.method=" + method};
  for (auto& s : paper::field_period_sets(period_s, start_s, paper::end_of_cycles(period_s, start_s, 1), 120))
    sets.push_back(s);
  sets.insert(sets.end(), extra.begin(), extra.end());
  Result r{run_spec(preset(preset_name, sets, ref))};
  const auto cycle = window(r.run, 0, r.run.period_ms);
  if (cycle.size() >= 2) r.speed = cycle.back()->centroid.x - cycle.front()->centroid.x;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string ref = "../shared/reference", preset_name = "crawl-anti-6d", only, floor_case = "deck";
  std::vector<std::string> extra, implicit_extra;
  double period_s = spec::kDecksFieldPeriodS, start_s = 0.05;
  int threads = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] {
      return bench::flag_value(argc, argv, i, [](const std::string& why) { std::fprintf(stderr, "bench_solvers: %s\n", why.c_str()); });
    };
    if (a == "--preset") preset_name = value();
    else if (a == "--period-s") period_s = std::atof(value().c_str());
    else if (a == "--start-s") start_s = std::atof(value().c_str());
    else if (a == "--threads") threads = std::atoi(value().c_str());
    else if (a == "--only") only = value();
    else if (a == "--case") floor_case = value();
    else if (a == "--set") extra.push_back(value());
    else if (a == "--implicit-set") implicit_extra.push_back(value());
    else if (!a.empty() && a[0] != '-') ref = a;
    else {
      std::fprintf(stderr, "usage: bench_solvers [REF_DIR] [--preset NAME] [--case deck|low-adhesion|no-adhesion|design] "
                           "[--period-s P] [--start-s S] [--threads N] [--only EXPLICIT|IMPLICIT] [--set path=value]... [--implicit-set path=value]...\n");
      return 2;
    }
  }
  std::vector<std::string> floor_sets;
  if (!case_sets(floor_case, floor_sets)) {
    std::fprintf(stderr, "bench_solvers: --case must be deck, low-adhesion, no-adhesion or design (got '%s')\n",
                 floor_case.c_str());
    return 2;
  }
  extra.insert(extra.begin(), floor_sets.begin(), floor_sets.end());
  std::vector<std::string> explicit_extra;
  if (floor_case == "design") {
    implicit_extra.insert(implicit_extra.begin(), "solver.mode=DESIGN");
    explicit_extra.push_back("solver.multi_rate=true");
  }
  if (!(period_s > 0) || !(start_s >= 0) || threads < 1) {
    std::fprintf(stderr, "bench_solvers: --period-s must be > 0, --start-s >= 0, --threads >= 1\n");
    return 2;
  }
  std::printf("%s (%s), floor: %s, one field cycle of %.4g s after %.3g s of settling, %d thread(s)\n",
              preset_name.c_str(), ref.c_str(), floor_case.c_str(), period_s, start_s, threads);
  Result res[2];
  const char* methods[2] = {"IMPLICIT", "EXPLICIT"};
  for (int k = 0; k < 2; ++k) {
    if (!only.empty() && only != methods[k]) continue;
    try {
      std::vector<std::string> sets = extra;
      if (k == 0) sets.insert(sets.end(), implicit_extra.begin(), implicit_extra.end());
      if (k == 1) sets.insert(sets.end(), explicit_extra.begin(), explicit_extra.end());
      res[k] = run_one(preset_name, ref, methods[k], period_s, start_s, threads, sets);
    } catch (const std::exception& e) {
      std::printf("  %-8s failed: %s\n", methods[k], e.what());
      return 1;
    }
    const Summary& s = res[k].run.summary;
    std::printf("  %-8s %10.1f s wall (%lld steps, mean step %.4g ms)   crawl %+.4f mm/cycle   contact nodes %.1f\n",
                methods[k], res[k].run.wall_seconds, (long long)s.steps, s.duration / std::max<std::int64_t>(1, s.steps),
                res[k].speed, s.mean_contact_nodes);
    std::fflush(stdout);
  }
  if (only.empty()) {
    const Run& i = res[0].run;
    const Run& e = res[1].run;
    double sum2 = 0;
    int count = 0;
    for (size_t f = 0; f < std::min(i.frames.size(), e.frames.size()); ++f) {
      if (e.frames[f].field_time < 0) continue;
      for (size_t c = 0; c < e.frames[f].cilia.size(); ++c) {
        const double d = norm(e.frames[f].cilia[c].tip - i.frames[f].cilia[c].tip);
        sum2 += d * d;
        ++count;
      }
    }
    const double rms = count ? std::sqrt(sum2 / count) : 0;
    const double dv = std::abs(res[0].speed - res[1].speed);
    std::printf("  explicit/implicit wall time: %.1fx\n", e.wall_seconds / std::max(1e-9, i.wall_seconds));
    std::printf("  crawl speed difference %.4f mm/cycle (%.1f %% of explicit; target: 10 %% or 0.2 mm/cycle)\n", dv,
                100 * dv / std::max(1e-12, std::abs(res[1].speed)));
    std::printf("  tip paths over the cycle: RMS distance %.4f mm (%.2f %% of the 4-mm cilium; target 5 %%)\n", rms,
                100 * rms / 4.0);
  }
  return 0;
}

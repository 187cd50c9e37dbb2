#pragma once
// Scalars a user reads after a run: displacement per field cycle (crawl speed), tip excursion,
// timing. Written as summary.json.
#include <cstdint>
#include <string>
#include <vector>

#include "core/observe/frame.h"

namespace metachron {

struct Summary {
  double duration = 0;          // ms simulated
  std::int64_t steps = 0, frames = 0;
  double time_step = 0;         // ms
  double stable_time_step = 0;  // ms
  double wall_seconds = 0;
  double field_cycles = 0;      // rotations of the field during the run
  Vec3 centroid_start, centroid_end;       // mm
  double displacement_x = 0;               // mm, centroid
  double displacement_per_cycle = 0;       // mm per field cycle (crawl speed; sign = direction)
  std::vector<Vec3> tip_start, tip_end;    // per cilium, mm
  std::vector<double> tip_excursion;       // per cilium: max distance from its start, mm
  std::string solver;
  int threads = 1;
  int nodes = 0, elements = 0, cilia = 0;
};

class SummaryBuilder {
 public:
  void add(const Frame& f);
  Summary finish(const Model& model) const;
 private:
  bool have_first_ = false;
  Frame first_, last_;
  std::vector<double> excursion_;
};

std::string summary_json(const Summary& s);

}  // namespace metachron

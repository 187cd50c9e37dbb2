#pragma once
// Scalars a user reads after a run: displacement per field cycle (crawl speed), rolling of the
// body, contact statistics, tip excursion, timing. Written as summary.json.
#include <cstdint>
#include <string>
#include <vector>

#include "core/observe/frame.h"

namespace metachron {

// How far short of a whole field cycle a run may end and still count it: a thousandth of a turn
// (12 ms at the decks' 12.0005-s period), so that a user's 12-s window after the robots' 0.3-s
// start (0.99996 of that period) has a speed per cycle.
inline constexpr double kFullCycleShortfall = 1e-3;

struct Summary {
  // false: the run was stopped before its end (cancelled, interrupted); the figures are those of
  // the part that ran (summary.json "complete": false).
  bool complete = true;
  double duration = 0;          // ms simulated
  std::int64_t steps = 0, frames = 0;
  double time_step = 0;         // ms: the explicit step; IMPLICIT: the mean step taken (duration / steps)
  double stable_time_step = 0;  // ms: the limit of time_step (multi-rate: of the lattice's step)
  // Multi-rate explicit runs (substeps > 1): the floor band's sub-step, the band's mean size and
  // the touch-downs the band missed (MultiRateVerlet::Stats).
  int substeps = 1;
  double fine_time_step = 0;    // ms
  double mean_fine_nodes = 0;
  std::int64_t missed_touchdowns = 0;
  double wall_seconds = 0;
  // Rotations of the field while it was on (from FieldProgram::start_ms, the robots' 0.3-s
  // gravity relaxation excluded); with a field program, the turns its angle made.
  double field_cycles = 0;
  Vec3 centroid_start, centroid_end;       // mm
  Vec3 centroid_field_start;               // mm, at the frame nearest to the field's start
  double displacement_x = 0;               // mm, centroid, whole run
  // mm per field cycle (crawl speed; sign = direction): the centroid's x displacement since the
  // field started over field_cycles. NaN (null) below one full cycle (kFullCycleShortfall
  // short of it counts as one): a fraction of a cycle measures the stroke's phase, not locomotion.
  double displacement_per_cycle = 0;
  // Some node is held in place (a clamped cilium's root, a carpet's substrate): the structure
  // cannot travel, and its centroid's shift is its bending, not a crawl.
  bool clamped = false;
  std::vector<Vec3> tip_start, tip_end;    // per cilium, mm
  std::vector<double> tip_excursion;       // per cilium: max distance from its start, mm

  // Rolling: Frame::body_rotation unwrapped across frames (so frames must be less than half a
  // turn apart), rad, relative to the first frame. has_body is false for a single cilium.
  bool has_body = false;
  double body_rotation = 0;                // at the end
  double max_abs_body_rotation = 0;        // largest |rotation| during the run
  bool rolled = false;                     // max |rotation| > kRolledAngle

  // Floor contact, averaged over all frames (has_contact: the wall is enabled).
  bool has_contact = false;
  double mean_contact_nodes = 0;           // nodes touching the floor, whole body
  std::vector<double> mean_cilium_contact_nodes;  // per cilium
  std::vector<Vec3> mean_friction;         // per cilium: mean tangential (x, y) contact force, mN
  std::vector<double> mean_abs_friction;   // per cilium: mean |tangential contact force|, mN
  // Lift-offs seen in the frames: a cilium that touched the floor at one frame and nowhere at
  // the next. A lower bound (one per frame interval at most); it matters because the implicit
  // solver does not follow the explicit one's tips through lift-off (docs/solvers.md).
  std::vector<std::int64_t> cilium_liftoffs;  // per cilium
  std::int64_t liftoffs = 0;                  // all cilia
  // What a user must read before trusting the figures (e.g. the implicit solver on a gait
  // whose tips lift off); summary.json "warnings", printed by the CLI.
  std::vector<std::string> warnings;
  std::string solver;
  std::string mode = "FAITHFUL";  // FAITHFUL or DESIGN (SolverMode)
  int threads = 1;
  int nodes = 0, elements = 0, cilia = 0;
};

// A body counts as rolled once it has turned by more than a quarter turn either way: a
// crawling robot rocks by a few degrees per stroke, a rolling one turns over.
inline constexpr double kRolledAngle = 1.5707963267948966;  // rad, 90 deg

class ByteWriter;
class ByteReader;

class SummaryBuilder {
 public:
  void add(const Frame& f);
  Summary finish(const Model& model) const;
  // Checkpoints: the accumulated state, so that a resumed run's summary is the uninterrupted one's.
  void save(ByteWriter& w) const;
  void load(ByteReader& r);
 private:
  bool have_first_ = false;
  Frame first_, last_;
  std::vector<double> excursion_;
  // The frame nearest to the field's start (smallest |Frame::field_time|).
  bool have_start_ = false;
  double start_distance_ = 0;
  Vec3 start_centroid_;
  double rotation_ = 0, max_rotation_ = 0, last_wrapped_ = 0;
  std::int64_t frames_ = 0;
  double contact_nodes_sum_ = 0;
  std::vector<double> cilium_nodes_sum_, abs_friction_sum_;
  std::vector<Vec3> friction_sum_;
  std::vector<std::int64_t> liftoffs_;
};

// Cilia that left the floor at least once (cilium_liftoffs > 0).
int lifted_cilia(const Summary& s);

std::string summary_json(const Summary& s);
// A number as the result files write it (10 significant digits; NaN and infinities as null).
std::string json_number(double v);

}  // namespace metachron

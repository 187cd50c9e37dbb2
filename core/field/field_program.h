#pragma once
// Programs in time for the field's sources (docs/fields.md, "Programs"): what a coil controller
// or a magnet on a stage does — turn through an angle at a rate, hold, ramp the strength, move
// along a path — as piecewise-linear segments or a table of times and values.
#include <vector>

#include "core/util/vec3.h"

namespace metachron {

// Over its duration a segment turns the source by turn_rad about the program's axis, and moves
// its strength scale and position linearly to the targets it sets (the others stay).
struct MotionSegment {
  double duration_ms = 0;  // 0: the change happens at once
  double turn_rad = 0;
  bool sets_scale = false;
  double scale_to = 1;
  bool moves = false;
  Vec3 move_to;  // mm, absolute
};

// Piecewise-linear in time, held before the first and after the last time. A column left empty
// keeps the source's own value.
struct MotionTable {
  std::vector<double> time_ms;  // strictly increasing
  std::vector<double> angle_rad;
  std::vector<double> scale;
  std::vector<Vec3> position;  // mm
};

struct MotionProgram {
  std::vector<MotionSegment> segments;  // or
  MotionTable table;
  // Segments only: after the last one, start again. The angle keeps turning (each cycle adds the
  // program's whole turn); scale and position start again from the source's own values.
  bool repeat = false;
  Vec3 axis{0, -1, 0};  // unit; the default turns +x toward +z, as the rotating field's angle
  bool empty() const { return segments.empty() && table.time_ms.empty(); }
};

struct MotionState {
  double angle_rad = 0;  // turned since the start, about the program's axis
  double scale = 1;      // strength factor
  Vec3 position;         // mm
};

// The state tau ms after the source started; `own` is its state at the start (angle 0, scale 1,
// the source's own position).
MotionState motion_at(const MotionProgram& program, const MotionState& own, double tau);

// Rotation matrix (row-major) turning by `angle` about the unit `axis` (right-handed).
void rotation_matrix(const Vec3& axis, double angle, double r[3][3]);

}  // namespace metachron

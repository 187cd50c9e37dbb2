#pragma once
// Shape measures of tip trajectories, for the paper's checks (docs/validation.md): the
// self-crossings of a single cilium's tip path (Fig. 2: a "D" has none, an "8" one) and the
// direction in which a metachronal wave travels along a row of cilia (Fig. 3).
#include <array>
#include <vector>

namespace metachron {

using Point2 = std::array<double, 2>;

struct PathShape {
  // Transversal self-crossings of the closed path (last point joined to the first).
  int crossings = 0;
  // Crossings that split the path into two loops each enclosing at least min_lobe_fraction of
  // their total area: small hooks where the path doubles back (a snap's overshoot) and thin
  // slivers between two nearly coincident strands do not count.
  int significant_crossings = 0;
  // Area enclosed with winding number > 0 (counter-clockwise) and < 0 (clockwise), in the
  // path's units squared. A lemniscate has one lobe of each sense.
  double area_ccw = 0, area_cw = 0;
  // Lobes: connected regions of equal non-zero winding number holding at least
  // min_lobe_fraction of the enclosed area, largest first, with their winding number. A "D" is
  // one lobe; an "8" two, whether its neck is one crossing, two close ones or a touch.
  std::vector<double> lobe_areas;
  std::vector<int> lobe_winding;
};

PathShape path_shape(const std::vector<Point2>& closed_path, double min_lobe_fraction = 0.05);

// Direction of a metachronal wave from the tips' motion, two ways (cilia ordered by x):
//   * upright order: the times at which each cilium's tip passes over its root (tip x offset
//     changes sign in the given sense) are sorted; for consecutive events, which cilium comes
//     next: i + 1 (the wave moves +x) or i - 1 (-x). This is "which cilium is upright next";
//   * phase step: the mean phase lag between neighbours of the first Fourier harmonic of the
//     tip x offset at the field period (rad, positive = cilium i + 1 lags i = wave towards +x).
struct WaveDirection {
  int next_plus = 0, next_minus = 0;  // consecutive upright events going to i+1 / i-1
  double phase_step = 0;              // rad per cilium
  int direction() const { return next_plus > next_minus ? +1 : next_minus > next_plus ? -1 : 0; }
};

// offsets[c][k]: tip x minus root x of cilium c at time t[k] (uniform sampling over whole
// field periods gives the cleanest phases).
WaveDirection wave_direction(const std::vector<std::vector<double>>& offsets,
                             const std::vector<double>& t, double period);

}  // namespace metachron

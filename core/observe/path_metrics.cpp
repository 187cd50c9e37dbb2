#include "core/observe/path_metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace metachron {

namespace {

double shoelace(const std::vector<Point2>& p) {
  double a = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    const Point2 &u = p[k], &v = p[(k + 1) % p.size()];
    a += u[0] * v[1] - v[0] * u[1];
  }
  return 0.5 * a;
}

// Proper intersection of segments ab and cd (interiors cross); the point in *x.
bool crossing(const Point2& a, const Point2& b, const Point2& c, const Point2& d, Point2* x) {
  const double rx = b[0] - a[0], ry = b[1] - a[1], sx = d[0] - c[0], sy = d[1] - c[1];
  const double den = rx * sy - ry * sx;
  if (den == 0) return false;
  const double qx = c[0] - a[0], qy = c[1] - a[1];
  const double t = (qx * sy - qy * sx) / den, u = (qx * ry - qy * rx) / den;
  if (!(t > 0 && t < 1 && u > 0 && u < 1)) return false;
  *x = {a[0] + t * rx, a[1] + t * ry};
  return true;
}

// Winding number of the closed path around q (Sunday's crossing rule).
int winding(const std::vector<Point2>& p, const Point2& q) {
  int w = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    const Point2 &a = p[k], &b = p[(k + 1) % p.size()];
    const double side = (b[0] - a[0]) * (q[1] - a[1]) - (q[0] - a[0]) * (b[1] - a[1]);
    if (a[1] <= q[1]) {
      if (b[1] > q[1] && side > 0) ++w;
    } else if (b[1] <= q[1] && side < 0) {
      --w;
    }
  }
  return w;
}

constexpr int kGrid = 200;  // winding areas: cells per side of the bounding box

}  // namespace

PathShape path_shape(const std::vector<Point2>& path, double min_lobe_fraction) {
  std::vector<Point2> p;
  for (const auto& q : path)
    if (p.empty() || q != p.back()) p.push_back(q);
  while (p.size() > 1 && p.front() == p.back()) p.pop_back();
  PathShape out;
  const size_t n = p.size();
  if (n < 4) return out;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing segment
      Point2 x;
      if (!crossing(p[i], p[i + 1], p[j], p[(j + 1) % n], &x)) continue;
      ++out.crossings;
      std::vector<Point2> a{x}, b{x};
      for (size_t k = i + 1; k <= j; ++k) a.push_back(p[k]);
      for (size_t k = j + 1; k < n + i + 1; ++k) b.push_back(p[k % n]);
      const double la = std::abs(shoelace(a)), lb = std::abs(shoelace(b));
      if (std::min(la, lb) >= min_lobe_fraction * (la + lb) && la + lb > 0) ++out.significant_crossings;
    }
  Point2 lo = p[0], hi = p[0];
  for (const auto& q : p)
    for (int d = 0; d < 2; ++d) lo[d] = std::min(lo[d], q[d]), hi[d] = std::max(hi[d], q[d]);
  const double hx = (hi[0] - lo[0]) / kGrid, hy = (hi[1] - lo[1]) / kGrid, cell = hx * hy;
  std::vector<int> w(kGrid * kGrid);
  for (int a = 0; a < kGrid; ++a)
    for (int b = 0; b < kGrid; ++b) {
      w[a * kGrid + b] = winding(p, {lo[0] + (a + 0.5) * hx, lo[1] + (b + 0.5) * hy});
      if (w[a * kGrid + b] > 0) out.area_ccw += cell;
      if (w[a * kGrid + b] < 0) out.area_cw += cell;
    }
  // Lobes: flood fill of equal winding numbers over edge-adjacent cells.
  std::vector<char> seen(w.size(), 0);
  std::vector<std::pair<double, int>> lobes;
  for (size_t start = 0; start < w.size(); ++start) {
    if (w[start] == 0 || seen[start]) continue;
    std::vector<size_t> stack{start};
    seen[start] = 1;
    long cells = 0;
    while (!stack.empty()) {
      const size_t c = stack.back();
      stack.pop_back();
      ++cells;
      const int a = static_cast<int>(c / kGrid), b = static_cast<int>(c % kGrid);
      const int nb[4][2] = {{a + 1, b}, {a - 1, b}, {a, b + 1}, {a, b - 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[0] >= kGrid || q[1] < 0 || q[1] >= kGrid) continue;
        const size_t k = static_cast<size_t>(q[0]) * kGrid + q[1];
        if (!seen[k] && w[k] == w[start]) {
          seen[k] = 1;
          stack.push_back(k);
        }
      }
    }
    lobes.push_back({cells * cell, w[start]});
  }
  std::sort(lobes.begin(), lobes.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  const double enclosed = out.area_ccw + out.area_cw;
  for (const auto& [area, wn] : lobes)
    if (area >= min_lobe_fraction * enclosed) {
      out.lobe_areas.push_back(area);
      out.lobe_winding.push_back(wn);
    }
  return out;
}

WaveDirection wave_direction(const std::vector<std::vector<double>>& offsets,
                             const std::vector<double>& t, double period) {
  WaveDirection out;
  const size_t nc = offsets.size();
  // Upright events per sense of passage (0: - to +, 1: + to -), time-interpolated.
  for (int sense = 0; sense < 2; ++sense) {
    std::vector<std::pair<double, int>> events;
    for (size_t c = 0; c < nc; ++c)
      for (size_t k = 1; k < t.size() && k < offsets[c].size(); ++k) {
        const double a = offsets[c][k - 1], b = offsets[c][k];
        const bool up = sense == 0 ? (a < 0 && b >= 0) : (a > 0 && b <= 0);
        if (up) events.push_back({t[k - 1] + (t[k] - t[k - 1]) * a / (a - b), static_cast<int>(c)});
      }
    std::sort(events.begin(), events.end());
    for (size_t e = 1; e < events.size(); ++e) {
      const int step = events[e].second - events[e - 1].second;
      out.next_plus += step == 1;
      out.next_minus += step == -1;
    }
  }
  // First-harmonic phase of each cilium; mean wrapped lag between neighbours.
  const double omega = 2 * std::numbers::pi / period;
  std::vector<double> phase(nc, 0.0);
  for (size_t c = 0; c < nc; ++c) {
    double s = 0, co = 0;
    for (size_t k = 0; k < t.size() && k < offsets[c].size(); ++k) {
      s += offsets[c][k] * std::sin(omega * t[k]);
      co += offsets[c][k] * std::cos(omega * t[k]);
    }
    phase[c] = std::atan2(s, co);
  }
  double sum = 0;
  for (size_t c = 1; c < nc; ++c) sum += std::remainder(phase[c] - phase[c - 1], 2 * std::numbers::pi);
  out.phase_step = nc > 1 ? sum / static_cast<double>(nc - 1) : 0.0;
  return out;
}

}  // namespace metachron

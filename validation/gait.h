#pragma once
// The paper's statements about the crawling gait (Fig. 6-7) as numbers, from a run's result
// files (docs/results.md): how many separate groups of neighbouring cilia touch the floor at a
// time, each cilium's mean x friction, each tip's x range against twice the cilium length (in
// the lab frame, as the paper's figure, and relative to the centroid), and
// how the centroid's crawl splits between the first and second half of the field cycle. Used by
// `paper_checks gait --out DIR`; tested in tests/physics/test_gait.cpp.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace metachron::paper {

struct GaitFrame {
  double time_s = 0;
  std::vector<int> contact_nodes;  // per cilium (1..n in the files; 0-based here)
  std::vector<double> fx_n;        // floor force on the cilium, x, N
  std::vector<double> tip_x_m;
  double centroid_x_m = 0;
};

// Cilia touching the floor that are neighbours form one group: {0,1,1,0,1} -> 2.
inline int contact_groups(const std::vector<int>& contact_nodes) {
  int groups = 0;
  bool in_group = false;
  for (int c : contact_nodes) {
    if (c > 0 && !in_group) ++groups;
    in_group = c > 0;
  }
  return groups;
}

struct Gait {
  int frames = 0;
  double from_s = 0, to_s = 0;       // the window analysed
  std::map<int, int> groups;         // number of groups -> frames with it
  double mean_groups = 0;
  std::vector<double> mean_fx_n;     // per cilium, over the window
  std::vector<double> tip_x_range_m; // per cilium: max - min of the tip's x over the window
  // The same relative to the body (tip x minus centroid x): the stroke without the crawl, which
  // over several cycles the lab-frame range also holds.
  std::vector<double> tip_x_body_range_m;
  // The centroid's x displacement in the first and in the second half of each whole field cycle
  // in the window, summed over those cycles (m).
  double first_half_m = 0, second_half_m = 0;
  int cycles = 0;
};

// Centroid x at a time: the frame nearest to it (frames are much denser than half cycles).
inline double centroid_x_at(const std::vector<GaitFrame>& frames, double t) {
  const GaitFrame* best = &frames.front();
  for (const auto& f : frames)
    if (std::abs(f.time_s - t) < std::abs(best->time_s - t)) best = &f;
  return best->centroid_x_m;
}

// Over [from_s, to_s]; the cycles start at field_start_s + k * period_s.
inline Gait analyse_gait(const std::vector<GaitFrame>& frames, double field_start_s, double period_s, double from_s,
                         double to_s) {
  Gait g;
  g.from_s = from_s, g.to_s = to_s;
  const double eps = 1e-9;
  std::vector<double> lo, hi, body_lo, body_hi;
  for (const auto& f : frames) {
    if (f.time_s < from_s - eps || f.time_s > to_s + eps) continue;
    const size_t n = f.contact_nodes.size();
    if (g.mean_fx_n.empty()) {
      g.mean_fx_n.assign(n, 0.0);
      lo.assign(n, INFINITY);
      hi.assign(n, -INFINITY);
      body_lo = lo, body_hi = hi;
    }
    ++g.frames;
    const int k = contact_groups(f.contact_nodes);
    ++g.groups[k];
    g.mean_groups += k;
    for (size_t c = 0; c < n; ++c) {
      g.mean_fx_n[c] += f.fx_n[c];
      lo[c] = std::min(lo[c], f.tip_x_m[c]);
      hi[c] = std::max(hi[c], f.tip_x_m[c]);
      body_lo[c] = std::min(body_lo[c], f.tip_x_m[c] - f.centroid_x_m);
      body_hi[c] = std::max(body_hi[c], f.tip_x_m[c] - f.centroid_x_m);
    }
  }
  if (g.frames == 0) return g;
  g.mean_groups /= g.frames;
  for (auto& v : g.mean_fx_n) v /= g.frames;
  for (size_t c = 0; c < lo.size(); ++c) {
    g.tip_x_range_m.push_back(hi[c] - lo[c]);
    g.tip_x_body_range_m.push_back(body_hi[c] - body_lo[c]);
  }
  for (int k = 0;; ++k) {
    const double t0 = field_start_s + k * period_s;
    if (t0 + period_s > to_s + eps) break;
    if (t0 < from_s - eps) continue;
    const double a = centroid_x_at(frames, t0), b = centroid_x_at(frames, t0 + 0.5 * period_s),
                 c = centroid_x_at(frames, t0 + period_s);
    g.first_half_m += b - a;
    g.second_half_m += c - b;
    ++g.cycles;
  }
  return g;
}

// The centroid's x displacement over each whole field cycle from the field's start (m), the
// frame nearest to each cycle boundary: a multi-cycle run's crawl cycle by cycle.
inline std::vector<double> crawl_per_cycle(const std::vector<GaitFrame>& frames, double field_start_s,
                                           double period_s) {
  std::vector<double> crawl;
  if (frames.empty()) return crawl;
  const double end = frames.back().time_s, eps = 1e-9;
  for (int k = 0; field_start_s + (k + 1) * period_s <= end + eps; ++k)
    crawl.push_back(centroid_x_at(frames, field_start_s + (k + 1) * period_s) -
                    centroid_x_at(frames, field_start_s + k * period_s));
  return crawl;
}

namespace detail {
// Rows of a result CSV as numbers, the header skipped.
inline std::vector<std::vector<double>> read_csv_numbers(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::vector<std::vector<double>> rows;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) row.push_back(std::stod(cell));
    if (!row.empty()) rows.push_back(std::move(row));
  }
  return rows;
}
}  // namespace detail

// A run folder's frames: tips.csv, friction.csv (the substrate's row 0 left out), centroid.csv.
inline std::vector<GaitFrame> read_gait_frames(const std::string& dir) {
  std::map<long long, GaitFrame> by_frame;
  for (const auto& r : detail::read_csv_numbers(dir + "/centroid.csv")) {  // frame,time_s,angle,x,y,z
    GaitFrame& f = by_frame[static_cast<long long>(r.at(0))];
    f.time_s = r.at(1);
    f.centroid_x_m = r.at(3);
  }
  for (const auto& r : detail::read_csv_numbers(dir + "/friction.csv")) {  // frame,time,cilium,fx,fy,fz,nodes
    const int c = static_cast<int>(r.at(2));
    if (c < 1) continue;
    GaitFrame& f = by_frame.at(static_cast<long long>(r.at(0)));
    if (static_cast<int>(f.fx_n.size()) < c) f.fx_n.resize(c), f.contact_nodes.resize(c);
    f.fx_n[c - 1] = r.at(3);
    f.contact_nodes[c - 1] = static_cast<int>(r.at(6));
  }
  for (const auto& r : detail::read_csv_numbers(dir + "/tips.csv")) {  // frame,time,cilium,x,y,z
    const int c = static_cast<int>(r.at(2));
    GaitFrame& f = by_frame.at(static_cast<long long>(r.at(0)));
    if (static_cast<int>(f.tip_x_m.size()) < c) f.tip_x_m.resize(c);
    f.tip_x_m[c - 1] = r.at(3);
  }
  std::vector<GaitFrame> out;
  for (auto& [k, f] : by_frame) out.push_back(std::move(f));
  return out;
}

}  // namespace metachron::paper

#include "clients/cli/report.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "clients/cli/progress.h"
#include "core/observe/path_metrics.h"
#include "core/util/units.h"

namespace metachron::cli {

namespace {
std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
// A clamped cilium's tip path over the last field cycle (tips.csv, x-z plane, mm), per cilium:
// what the paper's Fig. 2 shows. Empty when the file cannot be read.
std::map<int, std::vector<Point2>> last_cycle_paths(const std::string& out_dir, const Summary& s) {
  std::map<int, std::vector<Point2>> paths;
  std::ifstream in(out_dir + "/tips.csv");
  std::string line;
  if (!std::getline(in, line)) return paths;
  const double end = s.duration * units::kSPerTime, from = end - end / std::max(1.0, s.field_cycles);
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell[6];
    for (auto& c : cell) std::getline(row, c, ',');
    try {
      if (std::stod(cell[1]) + 1e-12 < from) continue;
      paths[std::stoi(cell[2])].push_back({std::stod(cell[3]) * units::kLengthPerM, std::stod(cell[5]) * units::kLengthPerM});
    } catch (const std::exception&) {
      return {};
    }
  }
  return paths;
}

void print_tip_paths(std::ostream& out, const std::string& out_dir, const Summary& s) {
  if (!s.clamped || s.field_cycles < 1.0 - 1e-3 || s.cilia > 8) return;
  for (const auto& [cilium, path] : last_cycle_paths(out_dir, s)) {
    if (path.size() < 8) continue;
    const PathShape shape = path_shape(path);
    const std::size_t lobes = shape.lobe_areas.size();
    out << "  tip path    cilium " << cilium << ": encloses " << fmt("%.3g", shape.area_ccw + shape.area_cw)
        << " mm^2 in the x-z plane over the last field cycle, " << lobes << (lobes == 1 ? " lobe" : " lobes")
        << (lobes == 1 ? " (a \"D\")" : lobes == 2 ? " (an \"8\")" : "") << "\n";
  }
}
}  // namespace

// Core units are mm and ms; the summary speaks mm for lengths and µs for steps (the natural
// sizes here) and says so.
void print_summary(std::ostream& out, const std::string& job_name, const Summary& s,
                   const std::string& out_dir, bool cancelled) {
  out << "metachron run";
  if (!job_name.empty()) out << ": " << job_name;
  out << (cancelled ? " (stopped early)" : "") << "\n";
  out << "  mesh        " << s.nodes << " nodes, " << s.elements << " elements, " << s.cilia
      << (s.cilia == 1 ? " cilium" : " cilia") << "\n";
  if (s.mode == "DESIGN") out << "  mode        DESIGN (the deterministic reduced model; docs/solvers.md, \"The design mode\")\n";
  if (s.solver.rfind("implicit", 0) == 0) {
    // The implicit solver picks its own steps; the explicit stability limit says nothing of them.
    out << "  time step   " << fmt("%.4g", s.time_step * 1e3) << " us on average (" << s.solver
        << ": steps chosen by its convergence, no explicit stability limit)\n";
  } else {
    out << "  time step   " << fmt("%.4g", s.time_step * 1e3) << " us used, stable limit "
        << fmt("%.4g", s.stable_time_step * 1e3) << " us";
    if (s.time_step > 0 && s.stable_time_step > 0)
      out << " (" << fmt("%.3g", s.stable_time_step / s.time_step) << "x margin)";
    out << "\n";
  }
  const double node_steps = double(s.steps) * s.nodes;
  out << "  steps       " << s.steps << " in " << format_duration(s.wall_seconds) << " ("
      << fmt("%.3f", s.wall_seconds) << " s wall, "
      << fmt("%.3g", node_steps > 0 ? s.wall_seconds * 1e6 / node_steps : 0.0)
      << " us per node-step), " << s.frames << " frames, " << s.threads
      << (s.threads == 1 ? " thread" : " threads") << "\n";
  out << "  simulated   " << fmt("%.6g", s.duration * units::kSPerTime) << " s = "
      << fmt("%.4g", s.field_cycles) << " field cycles\n";
  out << "  centroid    dx " << fmt("%+.5g", s.displacement_x) << " mm";
  if (s.clamped) {
    out << " (clamped: it bends in place, so no crawl; the tips' excursion below is what it does)";
  } else if (s.field_cycles > 0) {
    if (std::isfinite(s.displacement_per_cycle)) {
      out << ", " << fmt("%+.5g", s.displacement_per_cycle) << " mm per field cycle";
    } else {
      out << " (a speed per cycle needs one full field cycle; the field turned " << fmt("%.4g", s.field_cycles)
          << " times: set solver.duration_s to the field's start plus a whole number of periods)";
    }
  }
  out << "\n";
  if (!s.tip_excursion.empty()) {
    out << "  tip excursion (max distance from start, mm), cilium 1.." << s.tip_excursion.size() << ":";
    for (std::size_t c = 0; c < s.tip_excursion.size(); ++c) {
      if (c % 10 == 0) out << "\n   ";
      out << " " << fmt("%.4f", s.tip_excursion[c]);
    }
    out << "\n";
  }
  print_tip_paths(out, out_dir, s);
  if (s.has_contact)
    out << "  lift-offs   " << s.liftoffs << " seen in the frames, " << lifted_cilia(s) << " of "
        << s.cilium_liftoffs.size() << " cilia\n";
  for (const auto& w : s.warnings) out << "  WARNING     " << w << "\n";
  out << "  results     " << out_dir << "/{tips,friction,centroid}.csv, summary.json, spec.json\n";
}

}  // namespace metachron::cli

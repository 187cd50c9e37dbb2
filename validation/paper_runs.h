#pragma once
// Shared by bench/paper_checks.cpp (the paper's checks at full size) and tests/physics/ (the
// same checks on reduced sizes): run a preset in-process and read its tip trajectories.
// Header-only so that both link only metachron_spec.
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "core/model/compile.h"
#include "core/observe/path_metrics.h"
#include "core/simulation.h"
#include "spec/prepare.h"
#include "spec/presets.h"
#include "spec/spec_io.h"
#include "spec/translate.h"

namespace metachron::paper {

struct Run {
  Model model;
  std::vector<Frame> frames;  // every frame, positions dropped
  Summary summary;
  double wall_seconds = 0;
  double period_ms = 0;       // field period
};

// A preset with --set style overrides applied (path=value).
inline spec::JobSpec preset(const std::string& name, const std::vector<std::string>& sets,
                            const std::string& reference_dir = "") {
  spec::JobSpec s = spec::make_preset(name, {reference_dir});
  for (const auto& a : sets) spec::apply_override(s, a);
  return s;
}

inline Run run_spec(const spec::JobSpec& spec) {
  Run r;
  const auto t0 = std::chrono::steady_clock::now();
  r.model = compile(spec::to_scene(spec));
  RunHooks hooks;
  hooks.on_frame = [&](const Frame& f) {
    r.frames.push_back(f);
    r.frames.back().positions.clear();
  };
  r.summary = run(r.model, hooks).summary;
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.period_ms = 2 * std::numbers::pi / r.model.field.rate_rad_per_ms;
  return r;
}

// Frames whose field time (ms since the field started) lies in [from, to].
inline std::vector<const Frame*> window(const Run& r, double from, double to) {
  std::vector<const Frame*> out;
  for (const auto& f : r.frames)
    if (f.field_time >= from - 1e-6 && f.field_time <= to + 1e-6) out.push_back(&f);
  return out;
}

// The x-z projection of cilium c's tip path over one field cycle starting at field time from.
inline std::vector<Point2> tip_path_xz(const Run& r, int c, double from) {
  std::vector<Point2> p;
  for (const Frame* f : window(r, from, from + r.period_ms)) p.push_back({f->cilia[c].tip.x, f->cilia[c].tip.z});
  return p;
}

// Root centre of each cilium (reference, placed), mm.
inline std::vector<Vec3> root_centres(const Model& m) {
  std::vector<Vec3> out;
  for (const auto& c : m.cilia) {
    Vec3 s;
    for (int i : c.root_nodes) s += m.reference[i];
    out.push_back(s * (1.0 / c.root_nodes.size()));
  }
  return out;
}

// The metachronal wave seen in the tips over [from, to] field time.
inline WaveDirection wave(const Run& r, double from, double to) {
  const auto roots = root_centres(r.model);
  std::vector<std::vector<double>> offsets(roots.size());
  std::vector<double> t;
  for (const Frame* f : window(r, from, to)) {
    t.push_back(f->field_time);
    for (size_t c = 0; c < roots.size(); ++c) offsets[c].push_back(f->cilia[c].tip.x - roots[c].x);
  }
  return wave_direction(offsets, t, r.period_ms);
}

}  // namespace metachron::paper

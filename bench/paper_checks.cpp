// The paper's checks at full size (docs/validation.md records the numbers), on the presets:
//   single   single-cilium-0/30/60/90: tip path shape over the second field cycle (Fig. 2:
//            a "D" at 90 deg, an "8" at 0 deg);
//   wave     wave-symplectic / wave-antiplectic: direction of the metachronal wave (Fig. 3);
//   rolling  the 8-cilium robot: does it roll (body rotation)?
//   crawl    crawl-*: displacement per field cycle (Fig. 5): anti-10d and sym-10d move in
//            opposite directions, anti-6d is the fastest (paper: about 2.5 mm per cycle).
//   gait     a finished crawl run in --out (Fig. 6-7): groups of cilia on the floor, x friction
//            per cilium, tip x ranges against twice the cilium length, the centroid's crawl in
//            each half of the cycle, over the last 2.5 cycles (validation/gait.h); and the crawl of
//            every whole cycle of the run
// Usage: paper_checks single|wave|rolling|crawl|gait [--method EXPLICIT|IMPLICIT] [--reduced]
//          [--reference-dir DIR] [--duration-s S] [--period-s P] [--threads N] [--out DIR]
//          [--only A,B] [--force] [--cycles N] [--set path=value]... [--seeds A,B] [--jobs N]
//          [--resume]
//   --reduced        the sizes of tests/physics (coarse meshes, 1.2-s field period)
//   --reference-dir  run the presets on the decks' own meshes instead of the native ones
//   --duration-s     override the run time (smoke runs); the checks then may not apply
//   --period-s P     field period P (default the decks' 12.0005 s), same number of cycles
//   --out DIR        write each run's result files (and spec.json) to DIR/<preset>/
//                    (crawl --seeds: DIR/<preset>-seed<S>/)
//   --only A,B       run only these presets of the check
//   --cycles N       run N field cycles after the field starts instead of the preset's number
//                    (the checks still apply: they read the displacement per cycle)
//   --set p=v        a spec override for every run (as `metachron run --set`), repeatable
//   --seeds A,B      crawl: run each preset once per thermal-noise seed (solver.seed) and rank
//                    the presets by their mean speed against the seeds' scatter
//   --jobs N         crawl: N runs at once (each on --threads threads)
//   --resume         crawl, rolling: read back the runs that already finished in --out with the
//                    same spec instead of running them again (validation/run_store.h), and go on
//                    with an unfinished one from its last checkpoint (DIR/<run>/checkpoint.bin,
//                    every 1/20 of the run), so a study grows across sittings and a run of
//                    hours survives the end of one: the same command again (more --seeds);
//                    with more --cycles, a run of fewer cycles there is extended from its last
//                    checkpoint instead of being run again from t = 0; a checkpoint of
//                    another spec, of a longer run or that cannot be read is refused, never
//                    overwritten
// The crawling and rolling decks need many field cycles of a robot with contact, which the
// explicit solver cannot do in reasonable time (hours per cycle): `crawl` and `rolling` refuse
// EXPLICIT at full duration unless --force. Exit status: 0 when every check passes.
#include <algorithm>
#include <atomic>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <numbers>
#include <string>
#include <thread>

#include "bench/bench_args.h"
#include "validation/gait.h"
#include "validation/paper_runs.h"
#include "validation/run_store.h"
#include "validation/seed_scatter.h"
#include "core/observe/output.h"
#include "core/util/units.h"

using namespace metachron;
using namespace metachron::paper;

namespace {

constexpr double kDeg = 180 / std::numbers::pi;

struct Options {
  std::string check, method = "EXPLICIT", reference_dir, out;
  std::vector<std::string> only, sets;
  double cycles = 0;
  bool reduced = false, force = false, resume = false;
  double duration_s = 0, period_s = 0;
  int threads = 1, jobs = 1;
  std::vector<std::string> seeds;  // crawl: noise seeds, each preset runs once per seed
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr, "paper_checks: %s\nusage: paper_checks single|wave|rolling|crawl "
               "[--method EXPLICIT|IMPLICIT] [--reduced] [--reference-dir DIR] [--duration-s S] [--period-s P] "
               "[--threads N] [--out DIR] [--only A,B] [--force] [--cycles N] [--set p=v] [--seeds A,B] [--jobs N] [--resume]\n", why.c_str());
  std::exit(2);
}

// "a,b,,c" -> {a, b, c}
std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  for (size_t b = 0, e; b <= list.size(); b = e + 1) {
    e = std::min(list.find(',', b), list.size());
    if (e > b) out.push_back(list.substr(b, e - b));
  }
  return out;
}

// The directory as one absolute, normal path: a spec records its data files' paths, so
// `../shared/reference` and its absolute spelling must give the same spec (and --resume the
// same run).
std::string canonical_dir(const std::string& dir) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(std::filesystem::absolute(dir), ec);
  return ec ? dir : p.string();
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return bench::flag_value(argc, argv, i, usage); };
    if (a == "--method") o.method = value();
    else if (a == "--reference-dir") o.reference_dir = canonical_dir(value());
    else if (a == "--out") o.out = value();
    else if (a == "--only") o.only = split_list(value());
    else if (a == "--duration-s") o.duration_s = std::atof(value().c_str());
    else if (a == "--period-s") o.period_s = std::atof(value().c_str());
    else if (a == "--threads") o.threads = std::atoi(value().c_str());
    else if (a == "--reduced") o.reduced = true;
    else if (a == "--cycles") o.cycles = std::atof(value().c_str());
    else if (a == "--set") o.sets.push_back(value());
    else if (a == "--force") o.force = true;
    else if (a == "--jobs") o.jobs = std::atoi(value().c_str());
    else if (a == "--seeds") o.seeds = split_list(value());
    else if (a == "--resume") o.resume = true;
    else if (o.check.empty() && a[0] != '-') o.check = a;
    else usage("unknown argument '" + a + "'");
  }
  if (o.check.empty()) usage("which check?");
  if (o.method != "EXPLICIT" && o.method != "IMPLICIT") usage("--method must be EXPLICIT or IMPLICIT");
  if (o.cycles < 0 || o.cycles > 1000) usage("--cycles must be in (0, 1000]");
  if (o.jobs < 1 || o.jobs > 64) usage("--jobs must be in [1, 64]");
  if ((!o.seeds.empty() || o.jobs > 1) && o.check != "crawl" && o.check != "gait")
    usage("--seeds and --jobs apply to crawl (and --seeds to gait) only");
  if (o.resume && o.check != "crawl" && o.check != "rolling") usage("--resume applies to crawl and rolling");
  if (o.resume && o.out.empty()) usage("--resume needs --out DIR (where the finished runs are)");
  for (const auto& seed : o.seeds)
    if (seed.size() > 18 || seed.find_first_not_of("0123456789") != std::string::npos)
      usage("--seeds: '" + seed + "' is not a seed (non-negative integers of up to 18 digits, comma-separated)");
  return o;
}

// The preset's spec with the options and the check's own settings applied.
spec::JobSpec make(const Options& o, const std::string& name, std::vector<std::string> sets) {
  sets.push_back("solver.method=" + o.method);
  sets.push_back("solver.threads=" + std::to_string(o.threads));
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  spec::JobSpec s = preset(name, sets, o.reference_dir);
  if (o.cycles > 0)
    s.mutable_solver()->set_duration_s(s.field().start_time_s() +
                                       o.cycles * 360 / s.field().rotation_rate_deg_per_s() * (1 + 1e-9));
  if (o.period_s > 0) {  // the same number of field cycles at another period
    const double cycles = (s.solver().duration_s() - s.field().start_time_s()) *
                          s.field().rotation_rate_deg_per_s() / 360;
    s.mutable_field()->set_rotation_rate_deg_per_s(360 / o.period_s);
    s.mutable_solver()->set_duration_s(s.field().start_time_s() + cycles * o.period_s);
    s.mutable_output()->set_frame_interval_s(std::min(s.output().frame_interval_s(), o.period_s / 240));
  }
  if (o.duration_s > 0) s.mutable_solver()->set_duration_s(o.duration_s);
  return s;
}

// --only a,b: run just these presets.
bool selected(const Options& o, const std::string& name) {
  return o.only.empty() || std::find(o.only.begin(), o.only.end(), name) != o.only.end();
}

// Serializes the progress lines of runs that go on at once (crawl --jobs).
std::mutex print_lock;

void print_start(const Options& o, const spec::JobSpec& s, const char* what) {
  std::lock_guard<std::mutex> lock(print_lock);
  std::printf("  %s %s seed %llu (%s, %g s simulated)...\n", what, s.preset().c_str(),
              static_cast<unsigned long long>(s.solver().seed()), o.method.c_str(), s.solver().duration_s());
  std::fflush(stdout);
}

// Runs a spec, printing its start. With --out, its files go to --out/<dir> (dir: the preset's
// name unless given) as the frames come, with a checkpoint every 1/20 of the run
// (core/checkpoint.h); with --resume, an unfinished run of the same spec there goes on from its
// last checkpoint, so a run of hours survives the end of a sitting. Such a run's Run::frames
// hold only the frames after the checkpoint; the checks that use it read the summary.
Run execute(const Options& o, const spec::JobSpec& s, std::string dir = "") {
  if (o.out.empty()) {
    print_start(o, s, "running");
    return run_spec(s);
  }
  const std::string path = o.out + "/" + (dir.empty() ? s.preset() : dir), checkpoint = path + "/checkpoint.bin";
  const std::string print = spec::fingerprint(s);
  std::optional<Checkpoint> resume;
  bool extend = false;  // the checkpoint is of this run over another duration
  if (o.resume)
    if (std::optional<Resumable> r = resumable_checkpoint(checkpoint, s)) {
      resume = std::move(r->checkpoint);
      extend = r->extend;
    }
  print_start(o, s, !resume ? "running" : extend ? "extending" : "resuming");
  Run r;
  r.model = spec::prepare(s).model;
  r.period_ms = 2 * std::numbers::pi / r.model.field.rate_rad_per_ms;
  std::optional<ResultWriter> w;
  // summary.json goes first and comes last: it is what marks the directory as a finished run
  // (--resume), so a stale one must not outlive a write that fails half way.
  if (resume) {
    if (extend) {
      std::filesystem::remove(path + "/summary.json");
      spec::save_spec_file(s, path + "/spec.json");
    }
    w.emplace(path, resume->files);
  } else {
    w.emplace(path);
    std::filesystem::remove(path + "/summary.json");
    std::filesystem::remove(checkpoint);
    spec::save_spec_file(s, path + "/spec.json");
  }
  RunHooks hooks;
  hooks.on_frame = [&](const Frame& f) {
    w->write_frame(f);
    r.frames.push_back(f);
    r.frames.back().positions.clear();
  };
  hooks.checkpoint_interval = default_checkpoint_interval(r.model);
  hooks.on_checkpoint = [&](Checkpoint& c) {
    c.fingerprint = print;
    c.files = w->sizes();
    write_checkpoint(checkpoint, c);
  };
  r.summary = run(r.model, hooks, resume ? &*resume : nullptr).summary;
  w->flush();
  w->write_summary(r.summary);
  r.wall_seconds = r.summary.wall_seconds;
  return r;
}

int failures = 0;
void verdict(bool ok, const std::string& what) {
  std::printf("  %s  %s\n", ok ? "PASS" : "FAIL", what.c_str());
  failures += !ok;
}

// Deterministic (no noise) with a 5-deg tilt of the rotation plane: the tilt picks the side to
// which the cilium snaps, which the deck leaves to its thermal noise (tests/physics explains).
void single(const Options& o) {
  std::vector<std::string> sets{"solver.temperature_j=0", "field.tilt_deg=5", "output.frame_interval_s=0.02"};
  if (o.reduced)
    for (const char* s : {"geometry.single_cilium.mesh_size_m=0.0004", "field.rotation_rate_deg_per_s=300",
                          "solver.duration_s=2.4", "output.frame_interval_s=0.005"})
      sets.push_back(s);
  std::printf("preset             crossings  significant  lobes (mm^2, winding)          wall s\n");
  for (const std::string name : {"single-cilium-0", "single-cilium-30", "single-cilium-60", "single-cilium-90"}) {
    if (!selected(o, name)) continue;
    const Run r = execute(o, make(o, name, sets));
    const PathShape s = path_shape(tip_path_xz(r, 0, r.period_ms));  // the second cycle
    std::printf("%-18s %9d  %11d  ", name.c_str(), s.crossings, s.significant_crossings);
    for (size_t k = 0; k < s.lobe_areas.size(); ++k) std::printf("%.3f (%+d) ", s.lobe_areas[k], s.lobe_winding[k]);
    std::printf("  %.0f\n", r.wall_seconds);
    if (name == "single-cilium-90") verdict(s.lobe_areas.size() == 1 && s.significant_crossings == 0, "90 deg: a D (one loop, no crossing)");
    if (name == "single-cilium-0") verdict(s.lobe_areas.size() == 2, "0 deg: an 8 (two lobes)");
  }
}

void wave(const Options& o) {
  std::vector<std::string> sets{"solver.temperature_j=0", "output.frame_interval_s=0.05"};
  if (o.reduced)
    for (const char* s : {"geometry.carpet.mesh_size_m=0.0008", "geometry.carpet.cilia_count=5",
                          "contact.self.enabled=false", "field.rotation_rate_deg_per_s=300",
                          "solver.duration_s=1.5", "output.frame_interval_s=0.005"})
      sets.push_back(s);
  std::printf("preset             next upright +1  -1   phase step (deg)   wall s\n");
  for (const std::string name : {"wave-symplectic", "wave-antiplectic"}) {
    if (!selected(o, name)) continue;
    const Run r = execute(o, make(o, name, sets));
    // From a quarter cycle (the start from rest) to the end of the run (the deck: one cycle).
    const double end = r.frames.empty() ? 0 : r.frames.back().field_time;
    const WaveDirection w = paper::wave(r, 0.25 * r.period_ms, std::min(end, 1.25 * r.period_ms));
    std::printf("%-18s %15d %4d   %16.1f   %.0f\n", name.c_str(), w.next_plus, w.next_minus,
                w.phase_step * kDeg, r.wall_seconds);
    const int want = name == "wave-symplectic" ? +1 : -1;
    verdict(w.direction() == want, name + (want > 0 ? ": travels +x" : ": travels -x"));
  }
}

bool refuse_explicit(const Options& o) {
  if (o.reduced) usage("--reduced: no reduced variant of the robots (their checks need many cycles)");
  if (o.method == "EXPLICIT" && o.duration_s == 0 && !o.force) {
    std::printf("  refusing EXPLICIT at full duration (hours per field cycle): use --method IMPLICIT, "
                "--duration-s for a smoke run, or --force\n");
    return true;
  }
  return false;
}

void rolling(const Options& o) {
  if (refuse_explicit(o)) return;
  const spec::JobSpec spec = make(o, "rolling", {});
  if (o.resume) {  // a finished run of this spec in --out: its figures, not a rerun
    const StoredRun stored = find_stored_run(o.out + "/rolling", spec);
    if (stored.state == StoredRun::kOtherSpec || stored.state == StoredRun::kUnknownSpec)
      throw std::runtime_error(o.out + "/rolling holds a finished run of another (or unknown) spec: use another --out");
    // kShorterRun: extended from its checkpoint below.
    if (stored.state == StoredRun::kSameSpec) {
      const StoredSummary& t = stored.summary;
      std::printf("rolling (reused): body rotation %.1f deg (max |.| %.1f), rolled %s, displacement %.3f mm per "
                  "cycle, %.0f s\n", t.body_rotation_deg, t.max_abs_body_rotation_deg, t.rolled ? "yes" : "no",
                  t.displacement_per_cycle, t.wall_seconds);
      if (o.duration_s == 0) verdict(t.rolled, "the robot rolls");
      return;
    }
  }
  const Run r = execute(o, spec);
  const Summary& s = r.summary;
  std::printf("rolling: body rotation %.1f deg (max |.| %.1f), %.2f turns, rolled %s, "
              "displacement %.3f mm per cycle, %.0f s\n", s.body_rotation * kDeg,
              s.max_abs_body_rotation * kDeg, s.body_rotation / (2 * std::numbers::pi),
              s.rolled ? "yes" : "no", s.displacement_per_cycle, r.wall_seconds);
  if (o.duration_s == 0) verdict(s.rolled, "the robot rolls");
}

// One run of the crawl check: a preset with one noise seed.
struct CrawlRun {
  std::string name;
  std::string seed;  // empty: the preset's own
  Summary summary;
  double wall = 0;
  std::string error;  // the run failed (spec refused, element inverted, ...): no figures
  bool reused = false;  // --resume: read back from --out, not run
};

// --resume: the finished run of this spec in `dir`, if there is one. A finished run of another
// spec is refused, not overwritten: it is somebody's result.
bool reuse(const Options& o, const spec::JobSpec& s, const std::string& dir, CrawlRun& c) {
  if (!o.resume) return false;
  const std::string path = o.out + "/" + dir;
  const StoredRun stored = find_stored_run(path, s);
  switch (stored.state) {
    case StoredRun::kAbsent:
    case StoredRun::kShorterRun: return false;  // run: execute() resumes or extends it
    case StoredRun::kOtherSpec:
      throw std::runtime_error(path + " holds a finished run of another spec (its spec.json differs from this "
                               "run's): --resume reuses only the same spec; use another --out");
    case StoredRun::kUnknownSpec:
      throw std::runtime_error(path + " holds a finished run without spec.json, so its spec is unknown: "
                               "move it away or use another --out");
    case StoredRun::kSameSpec: break;
  }
  c.summary.displacement_per_cycle = stored.summary.displacement_per_cycle;
  c.summary.mean_contact_nodes = stored.summary.mean_contact_nodes;
  c.summary.rolled = stored.summary.rolled;
  c.wall = stored.summary.wall_seconds;
  c.reused = true;
  return true;
}

// Runs every (preset, seed) pair, `jobs` at a time (each run on --threads threads; two
// single-thread runs on two cores do twice the work of one two-thread run of this size).
std::vector<CrawlRun> crawl_runs(const Options& o, const std::vector<std::string>& names) {
  std::vector<CrawlRun> runs;
  for (const auto& name : names)
    for (const auto& seed : o.seeds.empty() ? std::vector<std::string>{""} : o.seeds) {
      CrawlRun c;
      c.name = name, c.seed = seed;
      runs.push_back(c);
    }
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t k; (k = next++) < runs.size();) {
      CrawlRun& c = runs[k];
      const std::string label = c.name + " seed " + (c.seed.empty() ? "(preset's)" : c.seed);
      // An exception must not leave a worker thread (std::terminate): it is kept with the run,
      // reported, and the other runs go on.
      try {
        std::vector<std::string> sets;
        if (!c.seed.empty()) sets.push_back("solver.seed=" + c.seed);
        const spec::JobSpec s = make(o, c.name, sets);
        const std::string dir = c.seed.empty() ? c.name : c.name + "-seed" + c.seed;
        if (!reuse(o, s, dir, c)) {
          const Run r = execute(o, s, dir);
          c.summary = r.summary;
          c.wall = r.wall_seconds;
        }
      } catch (const std::exception& e) {
        c.error = e.what();
      }
      std::lock_guard<std::mutex> lock(print_lock);
      if (c.error.empty())
        std::printf("  %s %s: %.3f mm per cycle, %.1f contact nodes, %.0f s\n", c.reused ? "reused " : "done   ",
                    label.c_str(), c.summary.displacement_per_cycle, c.summary.mean_contact_nodes, c.wall);
      else
        std::printf("  FAILED  %s: %s\n", label.c_str(), c.error.c_str());
      std::fflush(stdout);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(o.jobs, static_cast<int>(runs.size())); ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return runs;
}

void crawl(const Options& o) {
  if (refuse_explicit(o)) return;
  std::vector<std::string> names;
  for (const std::string name : {"crawl-anti-0d", "crawl-anti-6d", "crawl-anti-10d", "crawl-anti-20d",
                                 "crawl-sym-6d", "crawl-sym-10d", "crawl-sym-20d"})
    if (selected(o, name)) names.push_back(name);
  const std::vector<CrawlRun> runs = crawl_runs(o, names);
  for (const auto& c : runs) failures += !c.error.empty();

  std::printf("preset           runs  mm per cycle (mean)    sd     runs' values             rolled  contact nodes   wall s\n");
  std::map<std::string, Scatter> speed;
  for (const auto& name : names) {
    std::vector<double> v;
    std::string values;
    double contact = 0, wall = 0;
    bool rolled = false;
    char buf[32];
    for (const auto& c : runs)
      if (c.name == name && c.error.empty()) {
        v.push_back(c.summary.displacement_per_cycle);
        std::snprintf(buf, sizeof buf, "%s%.3f", values.empty() ? "" : " ", v.back());
        values += buf;
        contact += c.summary.mean_contact_nodes, wall += c.wall, rolled |= c.summary.rolled;
      }
    if (v.empty()) continue;  // every run of it failed (reported above)
    const Scatter s = speed[name] = scatter(v);
    std::printf("%-16s %4d  %19.3f  %6.3f   %-24s %6s  %13.1f   %.0f\n", name.c_str(), s.n, s.mean, s.sd,
                values.c_str(), rolled ? "yes" : "no", contact / s.n, wall);
  }
  if (o.duration_s > 0 || failures > 0) return;  // a smoke run, or failed runs: no verdicts
  if (speed.count("crawl-anti-10d") && speed.count("crawl-sym-10d"))
    verdict(speed["crawl-anti-10d"].mean * speed["crawl-sym-10d"].mean < 0,
            "anti-10d and sym-10d crawl in opposite directions");
  if (!speed.count("crawl-anti-6d")) return;
  const Scatter& a6 = speed["crawl-anti-6d"];
  const std::optional<FastestVerdict> fastest = anti6d_fastest(speed);
  if (!fastest) {
    std::printf("  anti-6d: %.2f mm per cycle (paper: about 2.5); not ranked: no other preset ran (--only)\n", a6.mean);
    return;
  }
  for (const auto& [name, r] : fastest->rankings) {
    std::printf("  anti-6d vs %-15s |mean| gap %+.3f mm per cycle", name.c_str(), r.gap);
    if (r.scatter_measured())
      std::printf(" (%.2f standard errors of the gap, %.3f; Welch's t with %.1f dof, one-sided p %.3g)", r.t(),
                  r.se, r.dof, r.p);
    std::printf(": %s\n", r.verdict == Ranking::kFaster ? "faster"
                          : r.verdict == Ranking::kSlower ? "slower"
                                                          : "undecided, within the scatter (p >= 0.025)");
  }
  verdict(fastest->pass, fastest->what);
  std::printf("  anti-6d: %.2f mm per cycle (paper: about 2.5)\n", a6.mean);
}

// The gait of a finished crawl run (Fig. 6-7) over its last 2.5 field cycles (all of them when
// it has fewer): reads --out DIR/<preset>[-seed<S>]/ (default preset crawl-anti-6d).
void gait(const Options& o) {
  if (o.out.empty()) usage("gait reads a crawl run's folder: --out DIR (where crawl --out wrote it)");
  std::vector<std::string> names;
  for (const auto& n : o.only) names.push_back(n);
  if (names.empty()) names.push_back("crawl-anti-6d");
  for (const auto& name : names)
    for (const auto& seed : o.seeds.empty() ? std::vector<std::string>{""} : o.seeds) {
      const std::string dir = o.out + "/" + name + (seed.empty() ? "" : "-seed" + seed);
      const spec::JobSpec s = spec::load_spec_file(dir + "/spec.json");
      const Model m = spec::prepare(s).model;
      const double period = 360 / s.field().rotation_rate_deg_per_s(), start = s.field().start_time_s();
      const auto frames = read_gait_frames(dir);
      if (frames.empty()) throw std::runtime_error(dir + ": no frames");
      const double end = frames.back().time_s, cycles = std::floor((end - start) / period + 1e-9);
      const double from = start + std::max(0.0, cycles - 2.5) * period, to = start + cycles * period;
      const Gait g = analyse_gait(frames, start, period, from, to);
      double length = 0;  // cilium length: root centre to tip face centre, reference pose
      for (const auto& c : m.cilia) {
        Vec3 root, tip;
        for (int i : c.root_nodes) root += m.reference[i];
        for (int i : c.tip_nodes) tip += m.reference[i];
        length = std::max(length, norm(tip * (1.0 / c.tip_nodes.size()) - root * (1.0 / c.root_nodes.size())));
      }
      std::printf("%s: %.2f-%.2f s (%d frames, %d whole cycles of %.4g s), cilium length %.2f mm\n", dir.c_str(),
                  from, to, g.frames, g.cycles, period, length);
      std::printf("  groups of neighbouring cilia on the floor (paper: two):");
      for (const auto& [k, n] : g.groups) std::printf(" %d: %.0f%%", k, 100.0 * n / g.frames);
      std::printf("; mean %.2f\n", g.mean_groups);
      int wide = 0, wide_body = 0;
      std::printf("  cilium  mean x friction (mN)  tip x range (mm)  / 2L  relative to the centroid (mm)  / 2L\n");
      for (size_t c = 0; c < g.mean_fx_n.size(); ++c) {
        const double range = g.tip_x_range_m[c] * 1e3, body = g.tip_x_body_range_m[c] * 1e3;
        wide += range > 2 * length;
        wide_body += body > 2 * length;
        std::printf("  %6zu  %20.4f  %16.3f  %5.2f  %29.3f  %5.2f\n", c + 1, g.mean_fx_n[c] * 1e3, range,
                    range / (2 * length), body, body / (2 * length));
      }
      std::printf("  tips sweeping more than twice the cilium length: %d of %zu, relative to the centroid %d "
                  "(paper: all but the four end cilia)\n",
                  wide, g.mean_fx_n.size(), wide_body);
      std::printf("  centroid: %+.3f mm in the first halves, %+.3f mm in the second halves of %d cycles "
                  "(paper: crawls in the first half, stalls in the second)\n",
                  g.first_half_m * 1e3, g.second_half_m * 1e3, g.cycles);
      const std::vector<double> crawl = crawl_per_cycle(frames, start, period);
      double sum = 0;
      std::printf("  crawl per whole cycle since the field started (mm):");
      for (double c : crawl) std::printf(" %+.3f", c * 1e3), sum += c;
      if (!crawl.empty()) std::printf("; mean %+.3f over %zu", sum * 1e3 / crawl.size(), crawl.size());
      if (!crawl.empty() && name == "crawl-anti-6d") std::printf(" (paper: about 2.5)");
      std::printf("\n");
    }
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    if (o.check == "single") single(o);
    else if (o.check == "wave") wave(o);
    else if (o.check == "rolling") rolling(o);
    else if (o.check == "crawl") crawl(o);
    else if (o.check == "gait") gait(o);
    else usage("unknown check '" + o.check + "'");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_checks: %s\n", e.what());
    return 1;
  }
  return failures == 0 ? 0 : 1;
}

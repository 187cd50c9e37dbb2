// Where the implicit solver spends its time on a crawling preset: per window of the run, the
// steps taken, their mean size, rejections by reason, Newton iterations and factorizations per
// step and the wall time of each phase (docs/solvers.md).
//   build/bench/implicit_profile [REF_DIR] [--preset NAME] [--period-s P] [--start-s S]
//                                [--duration-s D] [--windows K] [--save-at T FILE] [--load FILE]
//                                [--max-step-ms H] [--max-iterations N] [--refresh-after N] [--stick-mm E]
//                                [--krylov N] [--krylov-tol T] [--residual-tol T] [--double-factor]
//                                [--native] [--growth-accepts N] [--growth-factor G]
//                                [--tips FILE] [--threads N] [--set path=value]...
// The settings flags override ImplicitSettings (--krylov 0: modified Newton without GMRES).
// --save-at writes the state at T s to FILE (raw, this build only); --load starts from it.
// --tips writes, at the end of every window, the time and each cilium's tip (centroid of its tip
// face) as CSV: t_s, then x, z (mm) per cilium — to compare solver variants with each other.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <cstdlib>
#include <string>

#include "bench/bench_args.h"
#include "validation/field_sets.h"
#include "validation/paper_runs.h"
#include "core/solver/implicit_euler.h"

using namespace metachron;

namespace {
// One row of tips: t_s, then each cilium's tip (centroid of its tip face) as x, z in mm.
void write_tip_row(std::FILE* f, const Model& m, const State& s) {
  std::fprintf(f, "%.6f", s.time * 1e-3);
  for (const auto& c : m.cilia) {
    double x = 0, z = 0;
    for (int i : c.tip_nodes) x += s.x[3 * i], z += s.x[3 * i + 2];
    const double k = 1.0 / std::max<std::size_t>(1, c.tip_nodes.size());
    std::fprintf(f, ",%.7f,%.7f", x * k, z * k);
  }
  std::fprintf(f, "\n");
}

// Raw dump of a state (same build, same model) so that a hard stretch can be rerun from it.
template <class T>
void put(std::ofstream& o, const std::vector<T>& v) {
  const std::size_t n = v.size();
  o.write(reinterpret_cast<const char*>(&n), sizeof n);
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void get(std::ifstream& i, std::vector<T>& v) {
  std::size_t n = 0;
  i.read(reinterpret_cast<char*>(&n), sizeof n);
  v.resize(n);
  i.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
void save(const State& s, const std::string& path) {
  std::ofstream o(path, std::ios::binary);
  o.write(reinterpret_cast<const char*>(&s.time), sizeof s.time);
  o.write(reinterpret_cast<const char*>(&s.step), sizeof s.step);
  put(o, s.x), put(o, s.v), put(o, s.f), put(o, s.wall.history), put(o, s.wall.force), put(o, s.wall.touching);
  put(o, s.self.pairs), put(o, s.self.x_at_build), put(o, s.self.force);
}
// Body centroid x (mm): the crawl displacement is its change over a field cycle.
double centroid_x(const State& s) {
  double c = 0;
  for (std::size_t q = 0; q < s.x.size(); q += 3) c += s.x[q];
  return c / std::max<std::size_t>(1, s.x.size() / 3);
}
bool load(State& s, const std::string& path) {
  std::ifstream i(path, std::ios::binary);
  if (!i) return false;
  i.read(reinterpret_cast<char*>(&s.time), sizeof s.time);
  i.read(reinterpret_cast<char*>(&s.step), sizeof s.step);
  get(i, s.x), get(i, s.v), get(i, s.f), get(i, s.wall.history), get(i, s.wall.force), get(i, s.wall.touching);
  get(i, s.self.pairs), get(i, s.self.x_at_build), get(i, s.self.force);
  s.forces_valid = true;
  return static_cast<bool>(i);
}
}  // namespace

int profile(int argc, char** argv) {
  std::string ref = "../shared/reference", preset_name = "crawl-anti-6d";
  double period_s = spec::kDecksFieldPeriodS, start_s = 0.05, duration_s = -1;
  int windows = 24, threads = 1;
  std::string save_path, load_path, tips_path;
  std::vector<std::string> extra_sets;  // --set path=value, applied after the profile's own
  ImplicitSettings cfg;
  double save_at = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto fail = [](const std::string& why) { std::fprintf(stderr, "implicit_profile: %s\n", why.c_str()); };
    auto value = [&]() -> double { return std::atof(bench::flag_value(argc, argv, i, fail).c_str()); };
    if (a == "--preset" && i + 1 < argc) preset_name = argv[++i];
    else if (a == "--period-s") period_s = value();
    else if (a == "--start-s") start_s = value();
    else if (a == "--duration-s") duration_s = value();
    else if (a == "--windows") windows = static_cast<int>(value());
    else if (a == "--save-at" && i + 2 < argc) save_at = value(), save_path = argv[++i];
    else if (a == "--load" && i + 1 < argc) load_path = argv[++i];
    else if (a == "--max-step-ms") cfg.max_step = value();
    else if (a == "--max-iterations") cfg.max_iterations = static_cast<int>(value());
    else if (a == "--refresh-after") cfg.refresh_after = static_cast<int>(value());
    else if (a == "--stick-mm") cfg.stick_displacement = value();
    else if (a == "--krylov") cfg.krylov_iterations = static_cast<int>(value());
    else if (a == "--krylov-tol") cfg.krylov_tol = value();
    else if (a == "--residual-tol") cfg.residual_tol = value();
    else if (a == "--double-factor") cfg.single_precision_factor = false;
    else if (a == "--growth-accepts") cfg.growth_accepts = static_cast<int>(value());
    else if (a == "--growth-factor") cfg.growth_factor = value();
    else if (a == "--tips" && i + 1 < argc) tips_path = argv[++i];
    else if (a == "--set" && i + 1 < argc) extra_sets.push_back(argv[++i]);
    else if (a == "--threads") threads = static_cast<int>(value());
    else if (a == "--native") ref.clear();  // the native preset (no reference decks)
    else if (!a.empty() && a[0] != '-') ref = a;
    else {
      std::fprintf(stderr, "usage: implicit_profile [REF_DIR] [--preset NAME] [--period-s P] [--start-s S] "
                           "[--duration-s D] [--windows K] [--save-at T FILE] [--load FILE] [--max-step-ms H] "
                           "[--max-iterations N] [--refresh-after N] [--stick-mm E] [--krylov N] [--krylov-tol T] "
                           "[--residual-tol T] [--double-factor] [--native] [--growth-accepts N] [--growth-factor G] [--tips FILE] [--threads N] [--set path=value]...\n");
      return 2;
    }
  }
  if (!(period_s > 0) || !(start_s >= 0) || windows < 1 || threads < 1 || threads > 256) {
    std::fprintf(stderr, "implicit_profile: --period-s must be > 0, --start-s >= 0, --windows >= 1, --threads in [1, 256]\n");
    return 2;
  }
  if (duration_s <= 0) duration_s = start_s + period_s;
  std::vector<std::string> sets = {"solver.temperature_j=0", "solver.time_step_s=0", "solver.method=IMPLICIT",
                                   "solver.threads=" + std::to_string(threads)};
  for (auto& s : paper::field_period_sets(period_s, start_s, duration_s, 120)) sets.push_back(s);
  sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
  const Model m = spec::prepare(paper::preset(preset_name, sets, ref)).model;
  State s = initial_state(m);
  ImplicitEuler solver(m, cfg);
  solver.setup(s);
  if (!load_path.empty()) {
    const std::size_t n = static_cast<std::size_t>(m.node_count);
    State loaded = s;
    if (!load(loaded, load_path) || loaded.x.size() != 3 * n || loaded.v.size() != 3 * n ||
        loaded.wall.history.size() != s.wall.history.size() || loaded.wall.touching.size() != s.wall.touching.size()) {
      std::fprintf(stderr, "implicit_profile: %s is not a state of this preset (written with --save-at)\n",
                   load_path.c_str());
      return 2;
    }
    s = std::move(loaded);
  }
  const double from_ms = s.time;
  std::printf("%s: %d nodes, period %.4g s, field from %.3g s, to %.4g s\n", preset_name.c_str(), m.node_count,
              period_s, start_s, duration_s);
  std::printf("%9s %7s %9s %6s %5s %5s %5s %5s %6s %6s %6s %8s %8s %8s %8s %8s %8s %8s %10s\n", "t_s", "steps", "mean_ms", "rej",
              "r2", "r3", "r4", "r6", "it/st", "kry/it", "fac/st", "wall_s", "factor", "assem", "solve", "eval", "rej_s", "contact", "cx_mm");
  std::FILE* tips = tips_path.empty() ? nullptr : std::fopen(tips_path.c_str(), "w");
  if (!tips_path.empty() && !tips) {
    std::fprintf(stderr, "implicit_profile: cannot write %s\n", tips_path.c_str());
    return 2;
  }
  auto write_tips = [&]() {
    if (tips) write_tip_row(tips, m, s);
  };
  ImplicitEuler::Stats last = solver.stats();
  double t_last = s.time;
  const double total_ms = duration_s * 1e3;
  const auto t0 = std::chrono::steady_clock::now();
  auto wall_prev = t0;
  for (int w = 1; w <= windows; ++w) {
    const double target = from_ms + (total_ms - from_ms) * w / windows;
    if (save_at >= 0 && s.time < save_at * 1e3 && target >= save_at * 1e3) {
      solver.advance_to(s, save_at * 1e3);
      save(s, save_path);
    }
    solver.advance_to(s, target);
    const auto& st = solver.stats();
    const auto now = std::chrono::steady_clock::now();
    const double steps = double(st.steps - last.steps);
    int contact = 0;
    for (size_t i = 0; i < s.wall.touching.size(); ++i) contact += s.wall.touching[i] ? 1 : 0;
    std::printf("%9.4f %7.0f %9.4f %6lld %5lld %5lld %5lld %5lld %6.2f %6.2f %6.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8.2f %8d %10.5f\n",
                s.time * 1e-3, steps, (s.time - t_last) / std::max(1.0, steps),
                (long long)(st.rejected - last.rejected), (long long)(st.rejected_by[2] - last.rejected_by[2]),
                (long long)(st.rejected_by[3] - last.rejected_by[3]),
                (long long)(st.rejected_by[4] - last.rejected_by[4]),
                (long long)(st.rejected_by[6] - last.rejected_by[6]),
                (st.iterations - last.iterations) / std::max(1.0, steps),
                double(st.krylov_iterations - last.krylov_iterations) / std::max<double>(1, st.iterations - last.iterations),
                (st.factorizations - last.factorizations) / std::max(1.0, steps),
                std::chrono::duration<double>(now - wall_prev).count(), st.factor_seconds - last.factor_seconds,
                st.assemble_seconds - last.assemble_seconds,
                st.solve_seconds - last.solve_seconds, st.eval_seconds - last.eval_seconds,
                st.rejected_seconds - last.rejected_seconds, contact, centroid_x(s));
    std::fflush(stdout);
    write_tips();
    last = st;
    t_last = s.time;
    wall_prev = now;
  }
  if (tips) std::fclose(tips);
  const auto& st = solver.stats();
  std::printf("total: %.1f s wall, %lld steps, %lld rejected (%.1f s, %lld iterations), %lld iterations, "
              "%lld factorizations, %lld evaluations\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), (long long)st.steps,
              (long long)st.rejected, st.rejected_seconds, (long long)st.rejected_iterations,
              (long long)st.iterations, (long long)st.factorizations, (long long)st.evaluations);
  std::printf("phases: factorizations %.1f s (with their assembly), all assemblies %.1f s, GMRES %.1f s, "
              "evaluations %.1f s, local contact solves %.1f s\n",
              st.factor_seconds, st.assemble_seconds, st.solve_seconds, st.eval_seconds, st.local_seconds);
  return 0;
}

int main(int argc, char** argv) {
  try {
    return profile(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "implicit_profile: %s\n", e.what());
    return 1;
  }
}

// The decks' noisy regime (Langevin drag and noise on, automatic explicit step): wall seconds
// per simulated second of the crawl-anti-6d and rolling decks with one and two threads, the
// single-rate step (exact mode: the deck's scheme) against the multi-rate one
// (solver.multi_rate), both measured in this run from the same landed state, with their ratio
// and the projected wall time of one 12-s field cycle (docs/solvers.md records the figures);
// what a design loop sees: robot-cycles per hour on the whole machine, with one run on two
// threads and with two one-thread runs (replicas, solver.replicas) side by side, measured at
// once.
//   build/bench/bench_noisy [REF_DIR] [--window-ms W] [--settle-ms S] [--only PRESET]
// The robot is first settled onto the floor (S ms of gravity, multi-rate, two threads; the tips
// land within ~20 ms), then each configuration runs W simulated ms from that state.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "bench/bench_args.h"
#include "validation/paper_runs.h"
#include "core/solver/integrator.h"

using namespace metachron;
using namespace metachron::paper;

namespace {

constexpr double kCycleS = spec::kDecksFieldPeriodS;

Model compile_preset(const std::string& name, const std::string& ref, bool multi_rate, int threads) {
  return spec::prepare(preset(name,
                              {"solver.time_step_s=0", "field.start_time_s=0.05",
                               std::string("solver.multi_rate=") + (multi_rate ? "true" : "false"),
                               "solver.threads=" + std::to_string(threads)},
                              ref))
      .model;
}

// Wall seconds per simulated second over `window` ms from `start`; `rebuilds` gets the pair-list
// rebuilds per simulated ms and `pairs` the candidate pairs at the end.
double wall_per_sim_s(const Model& m, const State& start, double window, double* rebuilds = nullptr,
                      std::size_t* pairs = nullptr) {
  State s = start;
  s.forces_valid = false;
  s.step = 0;  // a fresh integrator's step count; time is what the field program reads
  auto integ = make_integrator(m);
  integ->setup(s);
  const std::int64_t steps = static_cast<std::int64_t>(std::ceil(window / m.time_step));
  const std::int64_t built = s.self.rebuilds;
  const auto t0 = std::chrono::steady_clock::now();
  for (std::int64_t k = 0; k < steps; ++k) integ->step(s);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rebuilds) *rebuilds = double(s.self.rebuilds - built) / (steps * m.time_step);
  if (pairs) *pairs = s.self.pairs.size();
  return wall / (steps * m.time_step * 1e-3);
}

// Two one-thread runs of `m` from `start` at once, each on its own core: their mean wall seconds
// per simulated second (what each of two side-by-side jobs of a design loop gets).
double side_by_side(const Model& m, const State& start, double window) {
  double w[2] = {0, 0};
  std::thread other([&] { w[1] = wall_per_sim_s(m, start, window); });
  w[0] = wall_per_sim_s(m, start, window);
  other.join();
  return 0.5 * (w[0] + w[1]);
}

}  // namespace

int main(int argc, char** argv) {
  std::string ref = "../shared/reference", only;
  double window_ms = 3, settle_ms = 30;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] {
      return bench::flag_value(argc, argv, i, [](const std::string& why) { std::fprintf(stderr, "bench_noisy: %s\n", why.c_str()); });
    };
    if (a == "--window-ms") window_ms = std::stod(value());
    else if (a == "--settle-ms") settle_ms = std::stod(value());
    else if (a == "--only") only = value();
    else if (!a.empty() && a[0] != '-') ref = a;
    else {
      std::fprintf(stderr, "usage: bench_noisy [REF_DIR] [--window-ms W] [--settle-ms S] [--only PRESET]\n");
      return 2;
    }
  }
  try {
    for (const std::string name : {"crawl-anti-6d", "rolling"}) {
      if (!only.empty() && name != only) continue;
      const Model settle = compile_preset(name, ref, true, 2);
      State landed = initial_state(settle);
      {
        auto integ = make_integrator(settle);
        integ->setup(landed);
        integ->advance_to(landed, settle_ms);
      }
      int touching = 0;
      for (auto t : landed.wall.touching) touching += t;
      std::printf("%s: %d nodes, noise kT %.3g J, settled %.0f ms (%d nodes on the floor), windows of %.1f ms\n",
                  name.c_str(), settle.node_count, settle.solver.temperature * 1e-6, settle_ms, touching, window_ms);
      double exact1 = 0;
      for (int threads : {1, 2}) {
        const Model exact = compile_preset(name, ref, false, threads);
        const Model fast = compile_preset(name, ref, true, threads);
        double rebuilds = 0;
        std::size_t pairs = 0;
        const double we = wall_per_sim_s(exact, landed, window_ms, &rebuilds, &pairs);
        const double wf = wall_per_sim_s(fast, landed, window_ms);
        if (threads == 1) exact1 = we;
        std::printf("  %d thread%s: single-rate dt %.3f us: %.0f wall s per simulated s (%.1f h per 12-s cycle)\n",
                    threads, threads > 1 ? "s" : " ", exact.time_step * 1e3, we, we * kCycleS / 3600);
        if (threads == 1)
          std::printf("             node-node candidate list: %zu pairs, %.1f rebuilds per simulated ms\n", pairs,
                      rebuilds);
        std::printf("             multi-rate dt %.3f us / %d sub-steps: %.0f wall s per simulated s (%.0f min per 12-s "
                    "cycle): %.2fx single-rate, %.2fx single-rate on 1 thread\n",
                    fast.time_step * 1e3, fast.substeps, wf, wf * kCycleS / 60, we / wf, exact1 / wf);
        if (threads == 2) {
          const double pair = side_by_side(compile_preset(name, ref, true, 1), landed, window_ms);
          std::printf("             design loop: %.2f robot-cycles per hour with one run on two threads, %.2f with two "
                      "one-thread replicas side by side (%.0f wall s per simulated s each, measured at once)\n",
                      3600 / (wf * kCycleS), 2 * 3600 / (pair * kCycleS), pair);
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_noisy: %s\n", e.what());
    return 1;
  }
  return 0;
}

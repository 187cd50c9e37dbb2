// How one cilium's tip face lets go of an adhesive floor, node by node, with each solver: the
// overlap of every tip-face node (µm; > 0 in contact, * = in the contact set) at a series of
// times, from the explicit solver and from the implicit one with a chosen largest step. It is
// the trace behind docs/solvers.md, "Why the implicit tips leave the explicit path".
//   build/bench/tip_peel [REF_DIR] [--preset NAME] [--cilium C] [--from-ms A] [--to-ms B]
//                        [--every-ms E] [--max-step-ms H] [--period-s P] [--start-s S]
//                        [--set path=value]...
// Defaults: crawl-anti-6d on the decks' mesh with the wall's cohesion at 1/100 (0.015 J/m^2,
// no noise), field period 1.20005 s from 0.05 s, cilium 10, 50-52.2 ms every 0.1 ms, implicit
// steps of at most 0.01 ms (0.5 ms up to 3 ms before A, where nothing lifts yet).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/bench_args.h"
#include "bench/lift_off_deck.h"
#include "bench/paper_runs.h"
#include "core/solver/implicit_euler.h"
#include "core/solver/integrator.h"

using namespace metachron;

namespace {

struct Options {
  std::string ref = "../shared/reference", preset = "crawl-anti-6d";
  int cilium = 10;
  double from_ms = 50, to_ms = 52.2, every_ms = 0.1, max_step_ms = 0.01, period_s = 1.20005, start_s = 0.05;
  std::vector<std::string> sets;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "tip_peel: %s\nusage: tip_peel [REF_DIR] [--preset NAME] [--cilium C] [--from-ms A] [--to-ms B] "
               "[--every-ms E] [--max-step-ms H] [--period-s P] [--start-s S] [--set path=value]...\n",
               why.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return bench::flag_value(argc, argv, i, usage); };
    if (a == "--preset") o.preset = value();
    else if (a == "--cilium") o.cilium = std::atoi(value().c_str());
    else if (a == "--from-ms") o.from_ms = std::atof(value().c_str());
    else if (a == "--to-ms") o.to_ms = std::atof(value().c_str());
    else if (a == "--every-ms") o.every_ms = std::atof(value().c_str());
    else if (a == "--max-step-ms") o.max_step_ms = std::atof(value().c_str());
    else if (a == "--period-s") o.period_s = std::atof(value().c_str());
    else if (a == "--start-s") o.start_s = std::atof(value().c_str());
    else if (a == "--set") o.sets.push_back(value());
    else if (!a.empty() && a[0] != '-') o.ref = a;
    else usage("unknown option " + a);
  }
  if (!(o.from_ms > 3) || !(o.to_ms > o.from_ms) || !(o.every_ms > 0) || (o.to_ms - o.from_ms) / o.every_ms > 1e4)
    usage("need 3 < --from-ms < --to-ms and at most 1e4 samples of --every-ms");
  if (!(o.max_step_ms > 0) || !(o.period_s > 0) || !(o.start_s >= 0)) usage("--max-step-ms, --period-s > 0, --start-s >= 0");
  return o;
}

Model model(const Options& o, const char* method) {
  return bench::lift_off_model(o.preset, o.ref, o.period_s, o.start_s, o.to_ms * 1e-3 + 1e-3, method, o.sets);
}

void print_face(const char* who, const Model& m, const std::vector<int>& tip, const State& s) {
  std::printf("%s %9.4f ms:", who, s.time);
  for (int i : tip)
    std::printf(" %+7.2f%s", (m.wall.radius - std::abs(s.x[3 * i + 2] - m.wall.height)) * 1e3,
                s.wall.touching[i] ? "*" : " ");
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    const Model explicit_model = model(o, "EXPLICIT"), implicit_model = model(o, "IMPLICIT");
    if (o.cilium < 1 || o.cilium > static_cast<int>(explicit_model.cilia.size()))
      usage("--cilium must be in [1, " + std::to_string(explicit_model.cilia.size()) + "]");
    const std::vector<int>& tip = explicit_model.cilia[o.cilium - 1].tip_nodes;
    std::vector<double> times;
    for (double t = o.from_ms; t <= o.to_ms + 1e-9; t += o.every_ms) times.push_back(t);
    std::printf("%s, cilium %d: tip-face nodes' overlap with the floor (um; * in contact)\n", o.preset.c_str(), o.cilium);
    {
      State s = initial_state(explicit_model);
      auto verlet = make_integrator(explicit_model);
      verlet->setup(s);
      for (double t : times) {
        while (s.time < t - 1e-9) verlet->step(s);  // the first step at or past t
        print_face("explicit", explicit_model, tip, s);
      }
    }
    {
      State s = initial_state(implicit_model);
      ImplicitSettings coarse, fine;
      coarse.max_step = 0.5;
      fine.max_step = o.max_step_ms;
      ImplicitEuler landing(implicit_model, coarse);
      landing.setup(s);
      landing.advance_to(s, o.from_ms - 3);
      ImplicitEuler near(implicit_model, fine);
      near.setup(s);
      for (double t : times) {
        while (s.time < t - 1e-12 * t) near.advance_to(s, std::min(t, s.time + near.step_toward(t - s.time)));
        print_face("implicit", implicit_model, tip, s);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tip_peel: %s\n", e.what());
    return 1;
  }
  return 0;
}

// Probe for issue 18: implicit steps between floor-contact events, explicit steps through them.
// An implicit step after which some node's floor contact changed (lift-off or touch-down by the
// explicit law's test) or some node came near pull-off (--marginal F: the Hertz part of the
// law's normal force below F times the adhesive pull-off) is undone, and the same stretch is run with the
// explicit solver, on until neither has changed for --quiet-ms; then implicit steps again.
// --onset-ms A runs the explicit solver for the first A ms of field instead (the field's onset).
// Prints the time spent in each solver per window; --tips writes the tips at every window's end
// as implicit_profile --tips does (t_s, then x, z mm per cilium), for scripts/tips_rms.py.
// docs/solvers.md, "Explicit steps through the contact events (a probe)".
//   build/bench/hybrid_probe [REF_DIR] [--preset NAME] [--period-s P] [--start-s S] [--duration-s D]
//                            [--windows K] [--quiet-ms W] [--marginal F] [--onset-ms A]
//                            [--max-step-ms H] [--tips FILE] [--trace 0|1|2] [--set path=value]...
#include <chrono>
#include <cmath>
#include <cstdint>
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
  std::string ref = "../shared/reference", preset = "crawl-anti-6d", tips;
  double period_s = 1.20005, start_s = 0.05, duration_s = 0.2083333333;
  double quiet_ms = 0.5, marginal = 0, onset_ms = 0, max_step_ms = 0;
  int windows = 2, trace = 0;
  std::vector<std::string> sets;
};

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr,
               "hybrid_probe: %s\nusage: hybrid_probe [REF_DIR] [--preset NAME] [--period-s P] [--start-s S] "
               "[--duration-s D] [--windows K] [--quiet-ms W] [--marginal F] [--onset-ms A] [--max-step-ms H] "
               "[--tips FILE] [--trace 0|1|2] [--set path=value]...\n",
               why.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&] { return bench::flag_value(argc, argv, i, usage); };
    auto number = [&] { return std::atof(value().c_str()); };
    if (a == "--preset") o.preset = value();
    else if (a == "--period-s") o.period_s = number();
    else if (a == "--start-s") o.start_s = number();
    else if (a == "--duration-s") o.duration_s = number();
    else if (a == "--windows") o.windows = std::atoi(value().c_str());
    else if (a == "--quiet-ms") o.quiet_ms = number();
    else if (a == "--marginal") o.marginal = number();
    else if (a == "--onset-ms") o.onset_ms = number();
    else if (a == "--max-step-ms") o.max_step_ms = number();
    else if (a == "--tips") o.tips = value();
    else if (a == "--trace") o.trace = std::atoi(value().c_str());
    else if (a == "--set") o.sets.push_back(value());
    else if (!a.empty() && a[0] != '-') o.ref = a;
    else usage("unknown option " + a);
  }
  if (!(o.period_s > 0) || !(o.start_s >= 0) || !(o.duration_s > o.start_s) || o.windows < 1 || !(o.quiet_ms >= 0) ||
      !(o.marginal >= 0 && o.marginal < 1) || !(o.onset_ms >= 0) || !(o.max_step_ms >= 0))
    usage("need --period-s > 0, 0 <= --start-s < --duration-s, --windows >= 1, --quiet-ms >= 0, "
          "0 <= --marginal < 1, --onset-ms >= 0, --max-step-ms >= 0");
  return o;
}

Model model(const Options& o, const char* method) {
  return bench::lift_off_model(o.preset, o.ref, o.period_s, o.start_s, o.duration_s, method, o.sets);
}

// The floor law at node i's state: its parts (cap, elastic normal force, contact radius).
contact::ContactForceParts floor_parts(const Model& m, const State& s, int i) {
  const double delta = std::max(m.wall.radius - std::abs(s.x[3 * i + 2] - m.wall.height), 1e-14);
  contact::TangentialHistory hist = s.wall.history[i];
  contact::ContactForceParts parts;
  const double nz[3] = {0, 0, 1};
  double f[3];
  contact::contact_force(m.wall.law, delta, m.wall.radius, m.mass[i], nz, &s.v[3 * i], 1e-3, true, hist, f, &parts);
  return parts;
}

// Both solvers keep the floor's tangential history as a displacement, with different springs:
// the law's (|F| = k |xi| up to the cap) and the implicit smoothing (|F| = cap tanh(|u|/eps),
// core/contact/wall_contact.h). A switch rescales it so that the friction force is kept.
void convert_history(const Model& m, State& s, double stick_displacement, bool to_explicit) {
  for (int i = 0; i < m.node_count; ++i) {
    double* u = s.wall.history[i].xi;
    const double mag = std::hypot(u[0], u[1]);
    if (!s.wall.touching[i] || mag == 0) continue;
    const auto parts = floor_parts(m, s, i);
    const double k = contact::stick_stiffness(m.wall.law, parts.contact_radius), cap = parts.critical_force;
    if (!(k > 0) || !(cap > 0)) continue;
    const double eps = std::max(stick_displacement, cap / k);
    const double want = to_explicit ? cap * std::tanh(mag / eps) / k : eps * std::atanh(std::min(k * mag / cap, std::tanh(3.0)));
    u[0] *= want / mag, u[1] *= want / mag, u[2] = 0;
  }
}

// Nodes near pull-off: touching, with the law's elastic normal force (Hertz minus the adhesion)
// below -(1 - frac) of the pull-off, i.e. pulled with more than (1 - frac) of the adhesion.
void near_pulloff(const Model& m, const State& s, double frac, std::vector<std::uint8_t>& out) {
  out.assign(m.node_count, 0);
  if (frac <= 0) return;
  const double pull = contact::pulloff_force(m.wall.law, m.wall.radius);
  for (int i = 0; i < m.node_count; ++i)
    if (s.wall.touching[i] && m.wall.radius - std::abs(s.x[3 * i + 2] - m.wall.height) > 0)
      out[i] = floor_parts(m, s, i).normal_elastic + pull < frac * pull;
}

// Floor-contact events of a step from `before` to `after`: nodes whose contact changed by the
// explicit law's test, plus nodes that came near pull-off.
int events(const Model& m, const State& before, const State& after, const std::vector<std::uint8_t>& near_before,
           const std::vector<std::uint8_t>& near_after) {
  int n = 0;
  for (int i = 0; i < m.node_count; ++i) {
    const bool was = before.wall.touching[i] != 0;
    const double delta = m.wall.radius - std::abs(after.x[3 * i + 2] - m.wall.height);
    n += contact::in_contact(m.wall.law, delta, m.wall.radius, was) != was;
    n += near_after[i] && !near_before[i];
  }
  return n;
}

// The run: implicit steps, explicit windows through the events.
struct Probe {
  const Options& o;
  const Model& em;  // explicit model
  const Model& im;  // implicit model
  ImplicitSettings cfg;
  ImplicitEuler implicit;
  std::unique_ptr<Integrator> verlet;
  State s;
  bool in_explicit = false;
  double window_from = 0, window_until = 0, last_change = 0;
  State step_start;  // the implicit step's start, kept to undo it (reused: no allocation per step)
  std::vector<std::uint8_t> touching, near, now;
  double explicit_ms = 0, implicit_wall = 0, explicit_wall = 0;
  long windows_run = 0, explicit_steps = 0;

  Probe(const Options& opt, const Model& e, const Model& i, ImplicitSettings c)
      : o(opt), em(e), im(i), cfg(c), implicit(i, c), verlet(make_integrator(e)), s(initial_state(i)) {
    implicit.setup(s);
    near_pulloff(im, s, o.marginal, near);
  }

  void enter_explicit(double until) {
    // The explicit solver's clock is its step count (time = step x dt): put the state on it.
    s.step = std::llround(s.time / em.time_step);
    s.time = static_cast<double>(s.step) * em.time_step;
    convert_history(im, s, cfg.stick_displacement, true);
    verlet->setup(s);
    in_explicit = true;
    window_from = last_change = s.time;
    window_until = until;
    touching = s.wall.touching;
    near_pulloff(em, s, o.marginal, near);
    ++windows_run;
  }

  // Explicit steps until the window is quiet or the target is within half a step.
  void explicit_window(double target) {
    const auto b = std::chrono::steady_clock::now();
    while (in_explicit && s.time < target - 0.5 * em.time_step) {
      verlet->step(s);
      ++explicit_steps;
      bool changed = touching != s.wall.touching;
      if (o.marginal > 0 && explicit_steps % 8 == 0) {
        near_pulloff(em, s, o.marginal, now);
        changed = changed || now != near;
        near.swap(now);
      }
      if (changed) {
        last_change = s.time;
        touching = s.wall.touching;
        if (o.trace > 1) std::fprintf(stderr, "  change at %.4f ms\n", s.time);
      }
      if (s.time >= window_until && s.time - last_change >= o.quiet_ms) in_explicit = false;
    }
    if (!in_explicit) {
      explicit_ms += s.time - window_from;
      if (o.trace) std::fprintf(stderr, "explicit %.4f-%.4f ms\n", window_from, s.time);
      convert_history(im, s, cfg.stick_displacement, false);
      s.forces_valid = false;
    }
    explicit_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - b).count();
  }

  // One implicit step toward the target; undone and handed to the explicit solver on an event.
  void implicit_step(double target) {
    const double field_on = o.start_s * 1e3;
    if (o.onset_ms > 0 && s.time >= field_on - 1e-9 && s.time < field_on + o.onset_ms) {
      enter_explicit(field_on + o.onset_ms);
      return;
    }
    step_start = s;
    const State& s0 = step_start;
    double to = std::min(target, s.time + implicit.step_toward(target - s.time));
    if (o.onset_ms > 0 && s.time < field_on - 1e-9) to = std::min(to, field_on);
    const auto a = std::chrono::steady_clock::now();
    implicit.advance_to(s, to);
    implicit_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
    near_pulloff(im, s, o.marginal, now);
    const int n = events(im, s0, s, near, now);
    near.swap(now);
    if (n == 0) return;
    if (o.trace) std::fprintf(stderr, "event %.4f-%.4f ms: %d nodes\n", s0.time, s.time, n);
    const double until = s.time;
    s = s0;
    enter_explicit(until);
  }

  void advance_to(double target) {
    while (s.time < target - 1e-9 * target) {
      if (in_explicit) {
        explicit_window(target);
        if (in_explicit) return;  // at the target, within half an explicit step
      } else {
        implicit_step(target);
      }
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    const Model em = model(o, "EXPLICIT"), im = model(o, "IMPLICIT");
    ImplicitSettings cfg;
    cfg.max_step = o.max_step_ms;
    Probe p(o, em, im, cfg);
    std::FILE* tips = o.tips.empty() ? nullptr : std::fopen(o.tips.c_str(), "w");
    if (!o.tips.empty() && !tips) usage("cannot write " + o.tips);
    const auto t0 = std::chrono::steady_clock::now();
    std::printf("%s, explicit step %.4g us\n", o.preset.c_str(), em.time_step * 1e3);
    std::printf("     t_s  impl_steps  expl_windows  expl_ms  impl_wall_s  expl_wall_s     cx_mm\n");
    for (int w = 1; w <= o.windows; ++w) {
      p.advance_to(w * o.duration_s * 1e3 / o.windows);
      double cx = 0;
      for (int q = 0; q < im.node_count; ++q) cx += p.s.x[3 * q];
      std::printf("%8.4f  %10lld  %12ld  %7.2f  %11.1f  %11.1f  %8.5f\n", p.s.time * 1e-3,
                  static_cast<long long>(p.implicit.stats().steps), p.windows_run, p.explicit_ms, p.implicit_wall,
                  p.explicit_wall, cx / im.node_count);
      std::fflush(stdout);
      if (tips) bench::write_tip_row(tips, im, p.s), std::fflush(tips);
    }
    std::printf("total %.1f s wall, %ld explicit steps\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), p.explicit_steps);
    if (tips) std::fclose(tips);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hybrid_probe: %s\n", e.what());
    return 1;
  }
  return 0;
}

// Explicit steps per second on the 20-cilium crawling model (7,603 nodes, 4,448 hexes), one and
// two threads, against the reference LAMMPS figures measured on this kind of machine
// (docs/performance.md: 6.9 ms per step on one core, 0.91 us per node-step; 4.2 ms on two).
// Usage: bench_explicit [REFERENCE_DIR] [steps]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "core/mesh/lammps_data.h"
#include "core/model/compile.h"
#include "core/solver/integrator.h"

using namespace metachron;

namespace {
constexpr double kLammpsMsPerStep1 = 6.9, kLammpsMsPerStep2 = 4.2, kDeckDt = 3e-4;

Scene crawl_scene(const std::string& dir) {
  Scene s;
  LammpsData d = read_lammps_data(dir + "/crawling/robot_20x1.lam");
  s.mesh = d.mesh;
  std::vector<bool> mag(s.mesh.element_count());
  for (int e = 0; e < s.mesh.element_count(); ++e) mag[e] = s.mesh.centroid(e).z <= 4.0;
  assign_cilia(s.mesh, mag);
  s.element_material.resize(s.mesh.element_count());
  s.element_magnetization.resize(s.mesh.element_count());
  for (int e = 0; e < s.mesh.element_count(); ++e) {
    s.element_material[e] = {d.element_coeff[e].shear_modulus, d.element_coeff[e].lame_lambda, 3.0};
    const int c = s.mesh.element_part[e];
    if (c >= 0) {
      const double a = (90.0 - 30.0 * c) * std::numbers::pi / 180;
      s.element_magnetization[e] = Vec3(std::cos(a), 0, std::sin(a)) * 40000.0;
    }
  }
  s.coefficients = CoefficientSource::kFile;
  s.file = std::move(d);
  s.placement_offset = {0, 0, 2.3};
  s.field = {0.018, 30.0 * std::numbers::pi / 180 * 1e-3, std::numbers::pi / 2, true};
  s.gravity = {0, 0, -0.0098};
  s.solver.drag_time = 1.0;
  for (double y : {2.0, 6.0}) {
    AxisLock l;
    l.nodes.box.lo.y = l.nodes.box.hi.y = y;
    l.y = true;
    s.constraints.locks.push_back(l);
  }
  return s;
}

// The robot decks' floor and self contact (docs/contact.md §9), in core units.
ContactSettings deck_contact() {
  ContactSettings c;
  c.wall.enabled = true;
  c.wall.material = {1500e3, 0.44, 0, 1.5, 10, 0, 1, 1};
  c.wall.height = 2.0;
  c.wall.legacy_wall_stiffness = true;
  c.self = c.wall;
  c.self.material.youngs_modulus = 185;
  c.self.material.poisson_ratio = 0.49;
  c.self.material.cohesion = 0.01;
  c.self.legacy_wall_stiffness = false;
  return c;
}

double ms_per_step(const Model& m, int steps) {
  State st = initial_state(m);
  ExplicitVerlet vv(m);
  vv.setup(st);
  for (int k = 0; k < 50; ++k) vv.step(st);  // warm caches and threads
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) vv.step(st);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / steps;
}
}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "../shared/reference";
  const int steps = argc > 2 ? std::stoi(argv[2]) : 2000;
  try {
    Scene s = crawl_scene(dir);
    std::printf("crawling 20x1: %d nodes, %d hexes, %d steps per measurement\n", s.mesh.node_count(),
                s.mesh.element_count(), steps);
    double auto_dt = 0;
    double base_ms[3] = {0, 0, 0};
    for (int threads : {1, 2}) {
      s.solver.threads = threads;
      const Model m = compile(s);
      auto_dt = m.time_step;
      const double ms = ms_per_step(m, steps);
      base_ms[threads] = ms;
      const double lammps = threads == 1 ? kLammpsMsPerStep1 : kLammpsMsPerStep2;
      std::printf("  %d thread%s: %.3f ms/step, %.4f us/node-step, %.0f steps/s; LAMMPS %.1f ms/step -> %.1fx per step\n",
                  threads, threads > 1 ? "s" : " ", ms, ms * 1e3 / m.node_count, 1e3 / ms, lammps, lammps / ms);
      std::printf("             simulated time per wall second vs LAMMPS at dt %.1f us: %.0fx (automatic dt %.3f us = %.2fx the deck's)\n",
                  kDeckDt * 1e3, (lammps / ms) * (auto_dt / kDeckDt), auto_dt * 1e3, auto_dt / kDeckDt);
    }
    // Contact cost: the same deck with floor and self contact, with the 220 tip nodes touching
    // the floor from the start (overlap 2e-4 mm, near the adhesive equilibrium).
    s.contact = deck_contact();
    s.placement_offset = {0, 0, 2.0 + 0.15 - 2e-4};
    s.solver.time_step = 3e-4;
    for (int threads : {1, 2}) {
      s.solver.threads = threads;
      const Model m = compile(s);
      const double ms = ms_per_step(m, steps);
      std::printf("  with contact, %d thread%s: %.3f ms/step = %.2fx the cost without contact (target <= 1.5x)\n",
                  threads, threads > 1 ? "s" : " ", ms, ms / base_ms[threads]);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_explicit: %s\n", e.what());
    return 1;
  }
  return 0;
}

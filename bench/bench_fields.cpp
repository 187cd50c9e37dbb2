// What a non-uniform field source costs a step (docs/fields.md, "Cost"): the 20-cilium crawler
// (crawl-anti-6d, native mesh, the decks' noise, multi-rate explicit step, one thread) for a short
// stretch with each kind of source beside the uniform field, as wall time per simulated ms and
// as a ratio against the uniform field alone, measured in the same run: the field sampled at
// every step (the default) and with the explicit solvers' cache at field.source_reach_m R.
//   build/bench/bench_fields [--duration-s S] [--threads N] [--reach-m R]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "bench/bench_args.h"
#include "core/model/compile.h"
#include "core/simulation.h"
#include "core/solver/multirate_verlet.h"
#include "spec/presets.h"
#include "spec/spec_io.h"
#include "spec/translate.h"

using namespace metachron;

namespace {

void set(v1::Vec3* v, double x, double y, double z) { v->set_x(x), v->set_y(y), v->set_z(z); }

// The dipole of add_dipole sampled every 0.5 mm over the robot's reach.
std::string write_table(const std::string& path) {
  std::ofstream out(path);
  out.precision(12);
  out << "x_m,y_m,z_m,bx_t,by_t,bz_t\n";
  const double h = 0.0005, m = 0.2, px = 0.046, py = 0.004, pz = -0.02;
  for (int k = 0; k <= 24; ++k)
    for (int j = 0; j <= 16; ++j)
      for (int i = 0; i <= 200; ++i) {
        const double x = i * h, y = -0.002 + j * h, z = -0.001 + k * h;
        const double rx = x - px, ry = y - py, rz = z - pz, r2 = rx * rx + ry * ry + rz * rz, r = std::sqrt(r2);
        const double md = m * rz, c = 1e-7 / (r2 * r);
        out << x << "," << y << "," << z << "," << c * 3 * md * rx / r2 << "," << c * 3 * md * ry / r2 << ","
            << c * (3 * md * rz / r2 - m) << "\n";
      }
  return path;
}

void add_source(spec::JobSpec& s, const std::string& kind, const std::string& table) {
  auto* src = s.mutable_field()->add_sources();
  if (kind == "dipole") {
    set(src->mutable_dipole()->mutable_moment_a_m2(), 0, 0, 0.2);
    set(src->mutable_dipole()->mutable_position_m(), 0.046, 0.004, -0.02);
  } else if (kind == "block magnet") {
    auto* b = src->mutable_block_magnet();
    set(b->mutable_size_m(), 0.01, 0.01, 0.005);
    set(b->mutable_center_m(), 0.046, 0.004, -0.02);
    set(b->mutable_remanence_t(), 0, 0, 1.3);
  } else if (kind == "coil pair") {
    auto* c = src->mutable_coil_pair();
    c->set_radius_m(0.05), c->set_current_a(20), c->set_turns(10), c->set_anti_helmholtz(true);
    set(c->mutable_center_m(), 0.046, 0.004, 0.004);
    set(c->mutable_axis(), 1, 0, 0);
  } else if (kind == "table") {
    src->mutable_table()->set_file(table);
  }
}

// The multi-rate step over the spec's duration; with sources, at the spec's field.source_reach_m
// (0: the field sampled at every step).
double wall_per_ms(const spec::JobSpec& s) {
  const Model m = compile(spec::to_scene(s));
  MultiRateVerlet integrator(m);
  State state = initial_state(m);
  const double end_ms = s.solver().duration_s() * 1e3;
  const auto t0 = std::chrono::steady_clock::now();
  integrator.advance_to(state, end_ms);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / end_ms;
}

}  // namespace

int main(int argc, char** argv) {
  double duration = 0.002;
  int threads = 1;
  std::string reach = "5e-6";  // field.source_reach_m of the second column
  auto fail = [](const std::string& why) { std::fprintf(stderr, "bench_fields: %s\n", why.c_str()); };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--duration-s") duration = std::stod(bench::flag_value(argc, argv, i, fail));
    else if (a == "--threads") threads = std::stoi(bench::flag_value(argc, argv, i, fail));
    else if (a == "--reach-m") reach = bench::flag_value(argc, argv, i, fail);
    else {
      fail("unknown argument " + a + " (usage: bench_fields [--duration-s S] [--threads N] [--reach-m R])");
      return 2;
    }
  }
  const std::string table = write_table(std::filesystem::temp_directory_path() / ("bench-fields-" + std::to_string(::getpid()) + ".csv"));
  spec::JobSpec base = spec::make_preset("crawl-anti-6d", {""});
  for (const std::string a : {"solver.time_step_s=0", "solver.multi_rate=true", "field.start_time_s=0"})
    spec::apply_override(base, a);
  spec::apply_override(base, "solver.duration_s=" + std::to_string(duration));
  spec::apply_override(base, "solver.threads=" + std::to_string(threads));
  std::printf("crawl-anti-6d, native mesh, multi-rate explicit, %g ms simulated, %d thread(s)\n", duration * 1e3, threads);
  std::printf("%-22s %16s %10s %18s %10s\n", "field", "wall s per ms", "ratio", ("reach " + reach + " m").c_str(),
              "ratio");
  const double baseline = wall_per_ms(base);
  std::printf("%-22s %16.3f %10.2f\n", "uniform (baseline)", baseline, 1.0);
  for (const char* kind : {"dipole", "block magnet", "coil pair", "table"}) {
    spec::JobSpec s = base;
    add_source(s, kind, table);
    const double fresh = wall_per_ms(s);
    spec::apply_override(s, "field.source_reach_m=" + reach);
    const double w = wall_per_ms(s);
    std::printf("%-22s %16.3f %10.2f %18.3f %10.2f\n", (std::string("uniform + ") + kind).c_str(), fresh,
                fresh / baseline, w, w / baseline);
  }
  std::filesystem::remove(table);
}

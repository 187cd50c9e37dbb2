// Runs in non-uniform fields (docs/fields.md): the uniform limit against today's uniform field, a
// tabulated field against the closed form it samples, and the implicit solver (with the field's
// tangent) against the explicit one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <unistd.h>

#include "core/model/compile.h"
#include "core/solver/forces.h"
#include "core/simulation.h"
#include "core/util/errors.h"
#include "spec/presets.h"
#include "spec/spec_io.h"
#include "spec/translate.h"

namespace metachron {
namespace {

struct Tips {
  std::vector<Vec3> tips;  // every frame, every cilium
};

Tips run_tips(const spec::JobSpec& spec) {
  const Model model = compile(spec::to_scene(spec));
  Tips t;
  RunHooks hooks;
  hooks.on_frame = [&](const Frame& f) {
    for (const auto& c : f.cilia) t.tips.push_back(c.tip);
  };
  run(model, hooks);
  return t;
}

double displacement(const Tips& a, int cilia) {
  double moved = 0;
  for (size_t k = 0; k < a.tips.size(); ++k) moved = std::max(moved, norm(a.tips[k] - a.tips[k % cilia]));
  return moved;
}

spec::JobSpec crawler(const std::vector<std::string>& extra) {
  spec::JobSpec s = spec::make_preset("crawl-anti-6d", {""});
  for (const char* a : {"geometry.carpet.cilia_count=3", "geometry.carpet.mesh_size_m=0.0008",
                        "field.rotation_rate_deg_per_s=600", "field.start_time_s=0.01", "solver.duration_s=0.04",
                        "output.frame_interval_s=0.002", "solver.temperature_j=0", "solver.time_step_s=0"})
    spec::apply_override(s, a);
  for (const auto& a : extra) spec::apply_override(s, a);
  return s;
}

// The uniform field as a source: a uniform table turned by its program at the field's rate.
spec::JobSpec with_turning_uniform_table(spec::JobSpec s, const std::string& path) {
  const double b = s.field().magnitude_t();
  {
    std::ofstream out(path);
    out << "x_m,y_m,z_m,bx_t,by_t,bz_t\n";
    // The field's direction at its start, (cos a0, 0, sin a0), sampled at the corners of a big box.
    const double a0 = s.field().initial_angle_deg() * std::numbers::pi / 180;
    out.precision(17);
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i)
          out << -0.1 + 0.2 * i << "," << -0.1 + 0.2 * j << "," << -0.1 + 0.2 * k << "," << b * std::cos(a0) << ",0,"
              << b * std::sin(a0) << "\n";
  }
  auto* src = s.mutable_field()->add_sources();
  src->mutable_table()->set_file(path);
  src->set_start_time_s(s.field().start_time_s());
  auto* seg = src->mutable_program()->add_segments();
  seg->set_duration_s(10.0);
  const double sense = s.field().clockwise() ? -1 : 1;
  seg->set_turn_deg(sense * s.field().rotation_rate_deg_per_s() * 10.0);
  s.mutable_field()->set_magnitude_t(0);
  return s;
}

std::string temp_csv(const std::string& name) { return ::testing::TempDir() + name + "-" + std::to_string(::getpid()) + ".csv"; }

// The same physics by other arithmetic (quadrature against the exact integral of the dead load):
// the loads agree to round-off wherever the body is.
TEST(NonUniformField, AUniformTableTurnedByItsProgramGivesTheUniformFieldsLoads) {
  const spec::JobSpec uniform = crawler({});
  const std::string path = temp_csv("uniform-loads");
  const Model a = compile(spec::to_scene(uniform)), b = compile(spec::to_scene(with_turning_uniform_table(uniform, path)));
  std::filesystem::remove(path);
  ASSERT_GT(b.field_load.element_count(), 0);
  std::vector<double> x;
  for (const Vec3& p : a.reference) x.insert(x.end(), {p.x + 0.1 * std::sin(p.z), p.y, p.z + 0.05 * std::cos(p.x)});
  std::vector<double> v(x.size(), 0.0), fa(x.size()), fb(x.size());
  for (double t : {5.0, 10.0, 17.0, 33.0}) {
    ForceWorkspace wa(a), wb(b);
    const ForceInputs in{x.data(), v.data(), t, 1, a.time_step, true, nullptr};
    compute_forces(a, wa, in, fa.data());
    compute_forces(b, wb, in, fb.data());
    double diff = 0, scale = 0;
    for (size_t q = 0; q < x.size(); ++q) diff = std::max(diff, std::abs(fa[q] - fb[q])), scale = std::max(scale, std::abs(fa[q]));
    EXPECT_LT(diff, 1e-12 * scale) << "t = " << t << " ms";
  }
}

// Without contact the trajectories agree to round-off too. (With the floor they do not: a change
// in the last bit of the load grows to ~1e-6 mm at one tip and ~0.1 mm at another within 0.04 s
// of the reduced crawler, as for any other last-bit change; docs/fields.md.)
TEST(NonUniformField, AUniformTableTurnedByItsProgramFollowsTheUniformField) {
  spec::JobSpec uniform = spec::make_preset("single-cilium-0", {""});
  for (const char* a : {"field.rotation_rate_deg_per_s=3000", "solver.duration_s=0.04", "output.frame_interval_s=0.002",
                        "solver.time_step_s=0"})
    spec::apply_override(uniform, a);
  const std::string path = temp_csv("uniform-run");
  const spec::JobSpec table = with_turning_uniform_table(uniform, path);
  const Tips a = run_tips(uniform), b = run_tips(table);
  std::filesystem::remove(path);
  ASSERT_EQ(a.tips.size(), b.tips.size());
  double diff = 0;
  for (size_t k = 0; k < a.tips.size(); ++k) diff = std::max(diff, norm(a.tips[k] - b.tips[k]));
  const double moved = displacement(a, 1);
  std::printf("[ uniform limit ] tips within %.3g mm of the uniform field's (they move %.3g mm)\n", diff, moved);
  EXPECT_GT(moved, 0.1);
  EXPECT_LT(diff, 1e-9 * moved);
}

spec::JobSpec cilium_in_dipole(const std::vector<std::string>& extra) {
  spec::JobSpec s = spec::make_preset("single-cilium-0", {""});
  for (const char* a : {"field.magnitude_t=0", "solver.duration_s=0.03", "output.frame_interval_s=0.002",
                        "solver.time_step_s=0", "solver.temperature_j=0"})
    spec::apply_override(s, a);
  for (const auto& a : extra) spec::apply_override(s, a);
  return s;
}

void add_dipole(spec::JobSpec& s) {
  auto* d = s.mutable_field()->add_sources()->mutable_dipole();
  d->mutable_moment_a_m2()->set_x(0.05);  // ~40 mT at the tip (the cilium stands at x = y = 4 mm, z 1-5 mm)
  d->mutable_position_m()->set_x(0.006);
  d->mutable_position_m()->set_y(0.004);
  d->mutable_position_m()->set_z(0.010);
}

// The dipole's closed form sampled on a grid of spacing h (m) over the cilium's reach.
std::string dipole_table(double h) {
  const std::string path = temp_csv("dipole-" + std::to_string(h));
  std::ofstream out(path);
  out.precision(17);
  out << "x_m,y_m,z_m,bx_t,by_t,bz_t\n";
  const double m = 0.05, px = 0.006, py = 0.004, pz = 0.010;
  const int nx = static_cast<int>(std::lround(0.010 / h)), nz = static_cast<int>(std::lround(0.0065 / h)),
            ny = static_cast<int>(std::lround(0.002 / h));
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const double x = -0.001 + i * h, y = 0.003 + j * h, z = 0.0 + k * h;
        const double rx = x - px, ry = y - py, rz = z - pz, r2 = rx * rx + ry * ry + rz * rz, r = std::sqrt(r2);
        const double md = m * rx, c = 1e-7 / (r2 * r);
        out << x << "," << y << "," << z << "," << c * (3 * md * rx / r2 - m) << "," << c * 3 * md * ry / r2 << ","
            << c * 3 * md * rz / r2 << "\n";
      }
  return path;
}

TEST(NonUniformField, ATabulatedDipoleReproducesTheDipoleRunWithinItsInterpolationError) {
  spec::JobSpec exact = cilium_in_dipole({});
  add_dipole(exact);
  const Tips a = run_tips(exact);
  double err[2];
  const double spacing[2] = {0.001, 0.00025};
  for (int r = 0; r < 2; ++r) {
    spec::JobSpec t = cilium_in_dipole({});
    const std::string path = dipole_table(spacing[r]);
    t.mutable_field()->add_sources()->mutable_table()->set_file(path);
    const Tips b = run_tips(t);
    std::filesystem::remove(path);
    err[r] = 0;
    for (size_t k = 0; k < a.tips.size(); ++k) err[r] = std::max(err[r], norm(a.tips[k] - b.tips[k]));
  }
  const double moved = displacement(a, 1);
  std::printf("[ table ] tips bend %.3g mm in the dipole; the table's at %.2f / %.2f mm spacing: %.3g / %.3g mm off\n", moved,
              spacing[0] * 1e3, spacing[1] * 1e3, err[0], err[1]);
  EXPECT_GT(moved, 0.2) << "the dipole must bend the cilium";
  // The interpolated gradient (the body force) is first-order accurate in h: a finer grid is at
  // least that much closer.
  EXPECT_LT(err[1], 1e-3 * moved);
  EXPECT_LT(err[1], err[0] / 4) << "the error must fall with the spacing";
}

TEST(NonUniformField, TheImplicitSolverWithTheFieldsTangentFollowsTheExplicitOne) {
  spec::JobSpec e = cilium_in_dipole({});
  spec::JobSpec i = cilium_in_dipole({"solver.method=IMPLICIT", "solver.time_step_s=0.0002"});
  add_dipole(e);
  add_dipole(i);
  const Tips a = run_tips(e), b = run_tips(i);
  ASSERT_EQ(a.tips.size(), b.tips.size());
  double diff = 0;
  for (size_t k = 0; k < a.tips.size(); ++k) diff = std::max(diff, norm(a.tips[k] - b.tips[k]));
  const double moved = displacement(a, 1);
  std::printf("[ implicit ] tips within %.3g mm of the explicit solver's (bend %.3g mm)\n", diff, moved);
  EXPECT_LT(diff, 0.05 * moved);
}

TEST(NonUniformField, ALostSourceStopsTheRunNamingIt) {
  spec::JobSpec s = cilium_in_dipole({});
  std::string path = dipole_table(0.0004);
  // Drag the table away from the cilium: the run must stop with the source's name, not run on NaN.
  auto* src = s.mutable_field()->add_sources();
  src->mutable_table()->set_file(path);
  auto* seg = src->mutable_program()->add_segments();
  seg->set_duration_s(0.01);
  seg->mutable_move_to_m()->set_x(0.02);
  seg->mutable_move_to_m()->set_y(0);
  seg->mutable_move_to_m()->set_z(0);
  try {
    run_tips(s);
    ADD_FAILURE() << "the run went on outside the grid";
  } catch (const SimulationError& err) {
    EXPECT_NE(std::string(err.what()).find("field.sources[0]: the body reached a point outside the table's grid"),
              std::string::npos)
        << err.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace metachron

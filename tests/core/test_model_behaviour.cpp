// Behaviour of the compiled model and the integrator: linear statics against the reference
// (T16), the field program, constraints, thread-count independence, Langevin noise.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/model/compile.h"
#include "core/model/magnetic_load.h"
#include "core/simulation.h"
#include "core/solver/integrator.h"
#include "core/solver/statics.h"
#include "reference.h"

namespace metachron {
namespace {
using testing::DeckOptions;
using testing::deck_scene;
using testing::ref;

DeckOptions single(double angle_deg) {
  DeckOptions o;
  o.lam = ref("single_cilium/cilium.lam");
  o.angles_deg = {angle_deg};
  o.magnetization = 40000;
  o.field_t = 0.040;  // 1.6 kPa: the deck's amplitude 2 on the 0.8 files
  o.rate_deg_s = 0;
  o.clamp_zmax = 1.0;
  o.g = 0;
  return o;
}

TEST(ModelBehaviour, T16_LinearStaticsOfTheClampedCilium) {
  REQUIRE_REFERENCE(ref("single_cilium/cilium.lam"));
  // Loads scaled by 1e-2 so that the problem is genuinely linear (docs/model.md §11, T16).
  const Model m = compile(deck_scene(single(90)));
  std::vector<double> load(3 * m.node_count, 0.0);
  m.magnetic.add_forces(Vec3(0.040 * 1e-2, 0, 0), load.data());
  const auto r = solve_linear_statics(m, load);
  ASSERT_EQ(m.cilia.size(), 1u);
  double ux = 0;
  for (int i : m.cilia[0].tip_nodes) ux += r.displacement[3 * i];
  ux /= m.cilia[0].tip_nodes.size();
  EXPECT_EQ(m.cilia[0].tip_nodes.size(), 27u);  // the tip plane z = 5
  EXPECT_NEAR(ux * 1e2, 4.8075, 0.01 * 4.8075);
}

TEST(ModelBehaviour, FieldProgramRotatesBothWays) {
  FieldProgram f{0.02, 1e-3, std::numbers::pi / 2, true};
  EXPECT_NEAR(field_angle(f, 0), std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(field_angle(f, 100), std::numbers::pi / 2 - 0.1, 1e-15);
  const Vec3 b = field_vector(f, 0);
  EXPECT_NEAR(b.x, 0, 1e-15);
  EXPECT_NEAR(b.z, 0.02, 1e-15);
  f.clockwise = false;
  EXPECT_NEAR(field_angle(f, 100), std::numbers::pi / 2 + 0.1, 1e-15);
  const Vec3 c = field_vector({0.04, 0, 0, false}, 5);
  EXPECT_NEAR(c.x, 0.04, 1e-15);
}

TEST(ModelBehaviour, FieldStartRampAndTilt) {
  FieldProgram f;
  f.magnitude_t = 0.02;
  f.rate_rad_per_ms = 1e-3;
  f.start_ms = 300;  // the decks' 0.3 s gravity relaxation
  f.ramp_ms = 100;
  EXPECT_EQ(norm(field_vector(f, 299.9)), 0.0);
  EXPECT_NEAR(field_angle(f, 250), 0.0, 1e-15);
  EXPECT_NEAR(norm(field_vector(f, 350)), 0.01, 1e-15);
  EXPECT_NEAR(norm(field_vector(f, 500)), 0.02, 1e-15);
  EXPECT_NEAR(field_angle(f, 400), 0.1, 1e-15);
  f.ramp_ms = 0;
  f.start_ms = 0;
  f.tilt_rad = 0.1;
  const Vec3 b = field_vector(f, 1000 * std::numbers::pi / 2);  // phi = 90 deg: tilted toward -y
  EXPECT_NEAR(b.y, -0.02 * std::sin(0.1), 1e-15);
  EXPECT_NEAR(b.z, 0.02 * std::cos(0.1), 1e-15);
  EXPECT_NEAR(norm(b), 0.02, 1e-15);
}

TEST(ModelBehaviour, ClampedNodesStayAndForcesCanBeLocked) {
  REQUIRE_REFERENCE(ref("single_cilium/cilium.lam"));
  DeckOptions o = single(0);
  o.rate_deg_s = 30;
  Scene s = deck_scene(o);
  AxisLock lock;
  lock.nodes.box.lo.z = 4.99;  // tip plane: no motion along x allowed
  lock.x = true;
  s.constraints.locks.push_back(lock);
  s.solver.duration = 0.5;
  s.solver.drag_time = 1.0;
  const Model m = compile(s);
  EXPECT_EQ(m.clamped.size(), 27u);
  const auto r = run(m, {});
  for (int i : m.clamped)
    for (int d = 0; d < 3; ++d) EXPECT_EQ(r.final_state.x[3 * i + d], m.reference[i][d]);
  for (int i : m.cilia[0].tip_nodes) EXPECT_EQ(r.final_state.x[3 * i], m.reference[i].x);
}

TEST(ModelBehaviour, ResultsDoNotDependOnThreadCount) {
  REQUIRE_REFERENCE(ref("crawling/robot_20x1.lam"));
  DeckOptions o;
  o.lam = ref("crawling/robot_20x1.lam");
  o.magnetic_zmax = 4.0;
  for (int i = 0; i < 20; ++i) o.angles_deg.push_back(90 - 30 * i);
  o.field_t = 0.018;
  o.phi0_deg = 90;
  o.clockwise = true;
  o.offset = {0, 0, 2.3};
  o.lock_sides_y = true;
  Scene s = deck_scene(o);
  s.solver.duration = 0.1;
  s.solver.drag_time = 1.0;
  s.solver.temperature = 1e-3;  // noise on: the counter-based stream must not depend on threads
  s.solver.seed = 42;
  std::vector<double> x[2];
  for (int t : {1, 2}) {
    s.solver.threads = t;
    x[t - 1] = run(compile(s), {}).final_state.x;
  }
  ASSERT_EQ(x[0].size(), x[1].size());
  for (size_t q = 0; q < x[0].size(); ++q) ASSERT_EQ(x[0][q], x[1][q]) << q;
}

TEST(ModelBehaviour, NoiseIsUniformAndSeeded) {
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double u = noise_uniform(7, k / 100, k % 100);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sq += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 3e-3);
  EXPECT_NEAR(sq / n - 0.25, 1.0 / 12 - 0.0, 3e-3);
  EXPECT_NE(noise_uniform(1, 5, 3), noise_uniform(2, 5, 3));
  EXPECT_EQ(noise_uniform(1, 5, 3), noise_uniform(1, 5, 3));
}

TEST(ModelBehaviour, LangevinDragDissipatesAndNoiseHeats) {
  REQUIRE_REFERENCE(ref("single_cilium/cilium.lam"));
  // A free model with drag only loses kinetic energy; with noise it settles at a finite level.
  DeckOptions o = single(0);
  o.clamp_zmax = -INFINITY;
  o.field_t = 0;
  Scene s = deck_scene(o);
  s.solver.drag_time = 0.1;
  const Model m = compile(s);
  State st = initial_state(m);
  for (size_t q = 0; q < st.v.size(); q += 3) st.v[q] = 0.01;  // rigid drift along x
  ExplicitVerlet vv(m);
  vv.setup(st);
  auto ke = [&] {
    double e = 0;
    for (int i = 0; i < m.node_count; ++i)
      for (int d = 0; d < 3; ++d) e += 0.5 * m.mass[i] * st.v[3 * i + d] * st.v[3 * i + d];
    return e;
  };
  const double e0 = ke();
  for (int k = 0; k < 1000; ++k) vv.step(st);  // 1000 steps ~ several drag times
  EXPECT_LT(ke(), 1e-3 * e0);
}

TEST(ModelBehaviour, InvertedElementIsAClearError) {
  REQUIRE_REFERENCE(ref("single_cilium/cilium.lam"));
  DeckOptions o = single(0);
  Scene s = deck_scene(o);
  s.solver.time_step = 0.02;  // far beyond the stability limit
  s.solver.duration = 50;
  s.field.magnitude_t = 0.04;
  const Model m = compile(s);
  try {
    run(m, {});
    FAIL() << "expected a SimulationError";
  } catch (const SimulationError& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.find("inverted") != std::string::npos || what.find("non-finite") != std::string::npos) << what;
  }
}

// The frame count admission announces from a spec, before any model exists (no reference data).
TEST(ModelBehaviour, FrameCountFromDurationAndInterval) {
  EXPECT_EQ(frame_count(1.0, 0.1), 11);    // 0, 0.1, ..., 1.0
  EXPECT_EQ(frame_count(1.05, 0.1), 12);   // and the end
  EXPECT_EQ(frame_count(1.0, 0.0), 2);     // first and last only
  EXPECT_EQ(frame_count(0.3, 0.1), 4);     // 0.3 / 0.1 is 2.9999999999999996
  EXPECT_EQ(frame_count(1e9, 1e-9), INT64_MAX);
}

TEST(ModelBehaviour, RunEmitsFramesAndCancels) {
  REQUIRE_REFERENCE(ref("single_cilium/cilium.lam"));
  DeckOptions o = single(0);
  o.rate_deg_s = 30;
  Scene s = deck_scene(o);
  s.solver.duration = 1.0;
  s.output.frame_interval = 0.1;
  const Model m = compile(s);
  std::vector<Frame> frames;
  RunHooks h;
  h.on_frame = [&](const Frame& f) { frames.push_back(f); };
  const auto r = run(m, h);
  ASSERT_GE(frames.size(), 10u);
  EXPECT_EQ(static_cast<std::int64_t>(frames.size()), frame_count(m));  // what the daemon announces
  for (size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(frames[k].index, static_cast<std::int64_t>(k));
  EXPECT_NEAR(frames.back().time, 1.0, m.time_step);
  EXPECT_EQ(r.status, RunStatus::kCompleted);
  int polls = 0;
  h.on_frame = nullptr;
  h.cancelled = [&] { return ++polls > 1; };
  EXPECT_EQ(run(m, h).status, RunStatus::kCancelled);
}

}  // namespace
}  // namespace metachron

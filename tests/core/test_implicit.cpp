// The implicit solver against the explicit one and against statics: same physics, large steps.
#include <gtest/gtest.h>

#include <cmath>

#include "core/model/compile.h"
#include "core/simulation.h"
#include "core/solver/implicit_euler.h"
#include "core/solver/integrator.h"
#include "core/solver/statics.h"
#include "reference.h"

namespace metachron {
namespace {
using testing::DeckOptions;
using testing::deck_scene;
using testing::ref;

DeckOptions single(double angle, double field_t, double rate) {
  DeckOptions o;
  o.lam = ref("single_cilium/cilium.lam");
  o.angles_deg = {angle};
  o.magnetization = 40000;
  o.field_t = field_t;
  o.rate_deg_s = rate;
  o.clamp_zmax = 1.0;
  o.g = 0;
  return o;
}

Vec3 tip(const Model& m, const State& s) {
  Vec3 t;
  for (int i : m.cilia[0].tip_nodes) t += Vec3(s.x[3 * i], s.x[3 * i + 1], s.x[3 * i + 2]);
  return t * (1.0 / m.cilia[0].tip_nodes.size());
}

TEST(Implicit, SettlesOnTheExplicitSolversEquilibrium) {
  REQUIRE_REFERENCE(ref("single_cilium/cilium.lam"));
  // Field +x, fixed, loads 1e-2 of the deck's. Both solvers settle on the same equilibrium.
  // It differs from linear statics about the reference (T16, 4.8075e-2 mm) by ~2.5 %: the
  // clustered file coefficients leave a prestress whose relaxation (0.27 um) shifts the soft
  // bending stiffness through the stiff volumetric second-order terms (K/G = 50).
  Scene s = deck_scene(single(90, 0.040 * 1e-2, 0));
  s.solver.drag_time = 1.0;
  s.solver.duration = 100;  // ms: 100 drag times, settled
  s.solver.method = SolverMethod::kExplicit;
  const Model me = compile(s);
  const double ux_explicit = tip(me, run(me, {}).final_state).x - tip(me, initial_state(me)).x;
  s.solver.method = SolverMethod::kImplicit;
  s.solver.time_step = 5;
  const Model m = compile(s);
  State st = initial_state(m);
  ImplicitEuler ie(m);
  // Steps toward a frame time are evened out: no sliver step before the target.
  EXPECT_DOUBLE_EQ(ie.step_toward(12.5), 12.5 / 3);
  EXPECT_DOUBLE_EQ(ie.step_toward(5), 5);
  EXPECT_DOUBLE_EQ(ie.step_toward(3), 3);
  ie.setup(st);
  ie.advance_to(st, s.solver.duration);
  const double ux = tip(m, st).x - tip(m, initial_state(m)).x;
  EXPECT_NEAR(ux, ux_explicit, 1e-5 * std::abs(ux_explicit));
  EXPECT_NEAR(ux, 4.8075e-2, 0.03 * 4.8075e-2);
  EXPECT_LE(ie.stats().steps, 25);  // 5 ms steps: 20 plus retries at most
  std::printf("[ implicit ] tip u_x %.7e mm (explicit %.7e), %lld steps, %lld factorizations, %lld Newton iterations\n", ux,
              ux_explicit, (long long)ie.stats().steps, (long long)ie.stats().factorizations,
              (long long)ie.stats().iterations);
}

TEST(Implicit, FollowsTheExplicitSolverOnARotatingField) {
  REQUIRE_REFERENCE(ref("single_cilium/cilium.lam"));
  // Full-strength field rotating 10x faster than the deck (still quasi-static: 1.2 s period),
  // 60 ms of it with drag: tip paths agree within 1 % of the cilium length.
  Scene s = deck_scene(single(0, 0.040, 300));
  s.solver.drag_time = 1.0;
  s.solver.duration = 60;
  s.output.frame_interval = 10;
  std::vector<Vec3> tips[2];
  for (int k = 0; k < 2; ++k) {
    s.solver.method = k == 0 ? SolverMethod::kExplicit : SolverMethod::kImplicit;
    s.solver.time_step = k == 0 ? 0 : 1.0;
    const Model m = compile(s);
    RunHooks h;
    h.on_frame = [&](const Frame& f) { tips[k].push_back(f.cilia[0].tip); };
    run(m, h);
  }
  ASSERT_EQ(tips[0].size(), tips[1].size());
  for (size_t f = 0; f < tips[0].size(); ++f) EXPECT_LE(norm(tips[0][f] - tips[1][f]), 0.04) << "frame " << f;
  EXPECT_GT(norm(tips[0].back() - tips[0].front()), 0.5);  // it did move
}

// Backward Euler converges as h: the tip after a quarter turn of a fast field (a 120-ms period,
// drag 1 ms) at steps of 2, 1 and 0.5 ms, against the explicit solver (0.4-us steps: exact at
// this scale).
TEST(Implicit, BackwardEulerConvergesAtFirstOrder) {
  REQUIRE_REFERENCE(ref("single_cilium/cilium.lam"));
  Scene s = deck_scene(single(0, 0.040, 3000));
  s.solver.drag_time = 1.0;
  s.solver.duration = 30;
  s.solver.method = SolverMethod::kExplicit;
  const Model me = compile(s);
  const Vec3 exact = tip(me, run(me, {}).final_state);
  s.solver.method = SolverMethod::kImplicit;
  double err[3];
  const double steps[3] = {2.0, 1.0, 0.5};
  for (int k = 0; k < 3; ++k) {
    s.solver.time_step = steps[k];
    const Model m = compile(s);
    ImplicitSettings cfg;
    cfg.residual_tol = 1e-10;  // Newton's tolerance well below the discretization error
    State st = initial_state(m);
    ImplicitEuler ie(m, cfg);
    ie.setup(st);
    ie.advance_to(st, s.solver.duration);
    err[k] = norm(tip(m, st) - exact);
  }
  std::printf("[ implicit ] tip error at h = 2, 1, 0.5 ms: %.3e %.3e %.3e mm\n", err[0], err[1], err[2]);
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(err[k] / err[k + 1], 2.0, 0.5) << "backward Euler, first order";
}

}  // namespace
}  // namespace metachron

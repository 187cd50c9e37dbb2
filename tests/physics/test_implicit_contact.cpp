// The implicit solver with the adhesive DMT floor and friction against the explicit one, on a
// reduced crawler (3 cilia, coarse mesh, 1.2-s field period): the robot lands, sticks and is
// driven by the field; tips and centroid follow the explicit solver's. docs/solvers.md has the
// full-size comparison (bench/bench_solvers).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "validation/paper_runs.h"
#include "core/model/compile.h"
#include "core/solver/implicit_euler.h"
#include "core/solver/integrator.h"

namespace metachron {
namespace {
using namespace metachron::paper;

spec::JobSpec crawler_spec(const char* method, const char* step = "solver.time_step_s=0",
                           const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {"field.rotation_rate_deg_per_s=300", "solver.temperature_j=0",
                                   "solver.duration_s=0.15", "output.frame_interval_s=0.005",
                                   "field.start_time_s=0.03", "geometry.carpet.mesh_size_m=0.0008",
                                   "geometry.carpet.cilia_count=3", "contact.self.enabled=false",
                                   std::string("solver.method=") + method, step};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return preset("crawl-anti-6d", sets);
}

Run crawler(const char* method, const char* step = "solver.time_step_s=0", const std::vector<std::string>& extra = {}) {
  return run_spec(crawler_spec(method, step, extra));
}

struct Gap {
  double rms = 0, worst = 0, centroid = 0;  // tips (mm), centroid displacement difference (mm)
};
Gap gap(const Run& e, const Run& i) {
  Gap g;
  int count = 0;
  for (size_t f = 0; f < e.frames.size(); ++f)
    for (size_t c = 0; c < e.frames[f].cilia.size(); ++c) {
      const double d = norm(e.frames[f].cilia[c].tip - i.frames[f].cilia[c].tip);
      g.worst = std::max(g.worst, d);
      g.rms += d * d;
      ++count;
    }
  g.rms = std::sqrt(g.rms / count);
  g.centroid = std::abs((i.frames.back().centroid.x - i.frames.front().centroid.x) -
                        (e.frames.back().centroid.x - e.frames.front().centroid.x));
  return g;
}

// The default step (1/240 of the period: 5 ms here) and a 1-ms one: the implicit solver's
// approximations (first order in h, contact set and friction cap lagged by a step) shrink with
// the step, so the small step must come closer to the explicit solver.
TEST(ImplicitContact, FollowsTheExplicitSolverOnTheAdhesiveFloor) {
  const paper::Run e = crawler("EXPLICIT");
  const paper::Run i = crawler("IMPLICIT");
  const paper::Run fine = crawler("IMPLICIT", "solver.time_step_s=0.001");
  ASSERT_EQ(e.frames.size(), i.frames.size());
  ASSERT_EQ(e.frames.size(), fine.frames.size());
  const Gap g = gap(e, i), gf = gap(e, fine);
  const Frame& le = e.frames.back();
  const Frame& li = i.frames.back();
  std::printf("[ implicit+floor ] default step: tips rms %.4f mm, worst %.4f mm, centroid off by %.5f mm; "
              "1-ms step: %.4f, %.4f, %.5f mm; centroid dx explicit %.5f mm; contact nodes %d / %d / %d; "
              "%lld vs %lld / %lld steps, %.1f s vs %.1f / %.1f s\n",
              g.rms, g.worst, g.centroid, gf.rms, gf.worst, gf.centroid, le.centroid.x - e.frames.front().centroid.x,
              le.cilia[0].contact_nodes, li.cilia[0].contact_nodes, fine.frames.back().cilia[0].contact_nodes,
              (long long)e.summary.steps, (long long)i.summary.steps, (long long)fine.summary.steps, e.wall_seconds,
              i.wall_seconds, fine.wall_seconds);
  // It landed and stays attached with the same nodes.
  EXPECT_GT(li.cilia[0].contact_nodes, 0);
  EXPECT_EQ(li.cilia[0].contact_nodes, le.cilia[0].contact_nodes);
  EXPECT_EQ(fine.frames.back().cilia[0].contact_nodes, le.cilia[0].contact_nodes);
  // The field moved the tips.
  double moved = 0;
  for (size_t c = 0; c < le.cilia.size(); ++c) moved = std::max(moved, norm(le.cilia[c].tip - e.frames.front().cilia[c].tip));
  EXPECT_GT(moved, 0.1);
  // Default step: tips within 0.25 % of the 4-mm cilium (RMS), 0.75 % at worst, centroid within
  // 0.01 mm of the explicit -0.0115 mm (measured 0.0071, 0.016, 0.0052 mm).
  EXPECT_LT(g.rms, 0.01);
  EXPECT_LT(g.worst, 0.03);
  EXPECT_LT(g.centroid, 0.01);
  // The 1-ms step: closer, the centroid within 0.005 mm (measured 0.0004, 0.0020, 0.00008 mm).
  EXPECT_LT(gf.rms, g.rms);
  EXPECT_LT(gf.centroid, g.centroid);
  EXPECT_LT(gf.centroid, 0.005);
  EXPECT_LT(i.summary.steps * 20, e.summary.steps);
  // The tips stay on the adhesive floor: nothing for the summary to warn about.
  EXPECT_EQ(i.summary.liftoffs, 0);
  EXPECT_TRUE(i.summary.warnings.empty());
}

// Two cilia 0.25 mm apart (pitch 1.05 mm, coarse 0.4-mm mesh) press on each other from the
// start: node-node contact with friction. Before the pairs entered the Newton system and their
// friction was smoothed with a per-step cap (docs/solvers.md, "Node-node contact in the implicit
// solver") this took 762 steps of ~0.13 ms for these 0.2 s; now it keeps its 5-ms steps, and the
// tip paths come closer to the explicit solver's as the step shrinks.
spec::JobSpec pressing_cilia(const char* method, const char* step = "solver.time_step_s=0") {
  return preset("crawl-anti-6d", {"field.rotation_rate_deg_per_s=300", "solver.temperature_j=0", "solver.duration_s=0.2",
                                  "output.frame_interval_s=0.01", "field.start_time_s=0.03",
                                  "geometry.carpet.mesh_size_m=0.0004", "geometry.carpet.cilia_count=2",
                                  "geometry.carpet.pitch_m=0.00105", std::string("solver.method=") + method, step});
}

TEST(ImplicitContact, KeepsLargeStepsWhileCiliaPressOnEachOther) {
  const Model model = compile(spec::to_scene(pressing_cilia("IMPLICIT")));
  ASSERT_TRUE(model.self.enabled);
  State s = initial_state(model);
  ImplicitEuler solver(model);
  solver.advance_to(s, 200.0);
  const auto& st = solver.stats();
  std::printf("[ pressing cilia ] %lld steps, %lld rejected, %lld iterations, %d touching pairs at the end\n",
              (long long)st.steps, (long long)st.rejected, (long long)st.iterations, s.self.touching);
  EXPECT_GT(s.self.touching, 0);  // the cilia do press on each other
  EXPECT_LE(st.steps, 60);        // 40 steps of 5 ms, measured 0 rejected
  EXPECT_LE(st.rejected, 5);

  const paper::Run e = run_spec(pressing_cilia("EXPLICIT"));
  const paper::Run i = run_spec(pressing_cilia("IMPLICIT"));
  const paper::Run fine = run_spec(pressing_cilia("IMPLICIT", "solver.time_step_s=0.001"));
  ASSERT_EQ(e.frames.size(), i.frames.size());
  ASSERT_EQ(e.frames.size(), fine.frames.size());
  const Gap g = gap(e, i), gf = gap(e, fine);
  std::printf("[ pressing cilia ] tips against the explicit solver: 5-ms steps rms %.4f mm (worst %.4f), "
              "1-ms steps %.4f mm (%.4f)\n",
              g.rms, g.worst, gf.rms, gf.worst);
  // Measured 0.077 mm (1.9 % of the 4-mm cilium) and 0.020 mm.
  EXPECT_LT(g.rms, 0.15);
  EXPECT_LT(gf.rms, g.rms);
  EXPECT_LT(gf.rms, 0.04);
}


// Tips that lift off and land every stroke: the wall's cohesion at 1/100 of the decks' (issue 18),
// a 6-cilium crawler (the native mesh) over the first 0.1 s of a 1.2-s field cycle, advanced in
// 30 chunks of the automatic 5-ms step. Steps that lose or gain whole tip faces may find no
// descent and be halved (docs/solvers.md, "Lift-off and the line search's merit"); the run stays
// close to the explicit solver's.
struct LiftOffRun {
  State s;
  ImplicitEuler::Stats stats;
  int lift_offs = 0, touch_downs = 0;
};

spec::JobSpec lifting_crawler(const char* method) {
  return preset("crawl-anti-6d", {"field.rotation_rate_deg_per_s=299.988", "solver.temperature_j=0",
                                  "solver.duration_s=0.15", "output.frame_interval_s=0.005", "field.start_time_s=0.05",
                                  "geometry.carpet.cilia_count=6", "contact.wall.cohesion_j_per_m2=0.015",
                                  std::string("solver.method=") + method, "solver.time_step_s=0",
                                  // explicit: 3x fewer steps, the same floor (docs/solvers.md)
                                  std::string("solver.multi_rate=") + (method[0] == 'E' ? "true" : "false")});
}

template <class Advance>
LiftOffRun run_lifting(const Model& model, Advance&& advance) {
  LiftOffRun r{initial_state(model), {}, 0, 0};
  std::vector<std::uint8_t> before;
  for (double t = 5; t <= 150 + 1e-9; t += 5) {
    before = r.s.wall.touching;
    advance(r.s, t);
    for (size_t i = 0; i < before.size() && i < r.s.wall.touching.size(); ++i) {
      r.lift_offs += before[i] && !r.s.wall.touching[i];
      r.touch_downs += !before[i] && r.s.wall.touching[i];
    }
  }
  return r;
}

// The same lifting crawler through run(): the summary counts the cilia leaving the floor and,
// for the implicit solver, whose tips do not follow the explicit path there, warns the user.
TEST(ImplicitContact, SummaryWarnsWhenTipsLiftOff) {
  spec::JobSpec spec = lifting_crawler("IMPLICIT");
  spec::apply_override(spec, "solver.duration_s=0.1");  // the first cilium leaves the floor at ~0.08 s
  const paper::Run r = run_spec(spec);
  std::printf("[ lift-off ] implicit run: %lld lift-offs seen in %zu frames\n", (long long)r.summary.liftoffs,
              r.frames.size());
  EXPECT_GT(r.summary.liftoffs, 0);
  ASSERT_EQ(r.summary.warnings.size(), 1u);
  EXPECT_NE(r.summary.warnings[0].find("IMPLICIT solver on a gait whose tips lift off"), std::string::npos);
}

// The robot drops 0.15 mm onto the floor at the start of every crawling deck; the implicit step
// covers that in one or two steps, which carried the tip nodes past the plane, where LAMMPS'
// zplane (|z - height|) no longer sees them and then pushes them down: the cilia ended impaled
// 0.25-0.65 mm through the floor. The implicit floor is one-sided (wall_contact.h, floor_overlap).
TEST(ImplicitContact, TheLandingDoesNotCarryTheTipsThroughTheFloor) {
  const Model model = compile(spec::to_scene(preset(
      "crawl-anti-6d", {"solver.temperature_j=0", "geometry.carpet.cilia_count=6", "solver.method=IMPLICIT",
                        "solver.time_step_s=0", "solver.duration_s=0.3"})));
  ImplicitEuler solver(model);
  State s = initial_state(model);
  solver.advance_to(s, 300);
  double lowest = INFINITY;
  for (int i = 0; i < model.node_count; ++i) lowest = std::min(lowest, s.x[3 * i + 2]);
  std::printf("[ landing ] lowest node centre %.4f mm, floor contact at %.4f mm\n", lowest,
              model.wall.height + model.wall.radius);
  // Resting on the floor: the Hertz overlap under the robot's weight is microns.
  EXPECT_GT(lowest, model.wall.height + model.wall.radius - 0.01);
}

double node_rms(const State& a, const State& b) {
  double sum = 0;
  for (size_t q = 0; q < a.x.size(); ++q) sum += (a.x[q] - b.x[q]) * (a.x[q] - b.x[q]);
  return std::sqrt(3 * sum / static_cast<double>(a.x.size()));
}

TEST(ImplicitContact, KeepsLargeStepsThroughLiftOffAndLanding) {
  const Model model = compile(spec::to_scene(lifting_crawler("IMPLICIT")));
  const Model explicit_model = compile(spec::to_scene(lifting_crawler("EXPLICIT")));
  ImplicitEuler solver(model);
  LiftOffRun r = run_lifting(model, [&](State& s, double t) { solver.advance_to(s, t); });
  r.stats = solver.stats();
  auto integrator = make_integrator(explicit_model);
  const LiftOffRun e = run_lifting(explicit_model, [&](State& s, double t) { integrator->advance_to(s, t); });
  std::printf("[ lift-off ] implicit: %lld steps, %lld rejected (%lld no descent), %lld iterations, "
              "%d lift-offs, %d touch-downs, nodes %.4f mm RMS from the explicit solver's\n",
              (long long)r.stats.steps, (long long)r.stats.rejected,
              (long long)r.stats.rejections(StepRejection::kNoDescent), (long long)r.stats.iterations, r.lift_offs,
              r.touch_downs, node_rms(r.s, e.s));
  std::printf("[ lift-off ] explicit: %d lift-offs, %d touch-downs\n", e.lift_offs, e.touch_downs);
  EXPECT_GT(e.lift_offs, 0);  // the scenario does lift tips off the floor
  EXPECT_GT(r.lift_offs, 0);
  // Large steps: at least the 30 chunks, few more (the explicit solver takes ~10^5).
  EXPECT_LT(r.stats.steps + r.stats.rejected, 100);
  // Measured 0.025 mm (0.6 % of the 4-mm cilium) in 44 steps (3 of them rejected: Newton out of
  // iterations).
  EXPECT_LT(node_rms(r.s, e.s), 0.05);
}

}  // namespace
}  // namespace metachron

namespace metachron {
namespace {
using namespace metachron::paper;

// The design wall at a slip speed like the decks' noise (docs/contact.md §4.7: 0.1 m/s) is smooth
// enough for the explicit step too, so the two solvers can be held to one law: the reduced
// crawler on a cohesive zone with mollified friction, landing and driven by the field.
std::vector<std::string> design_wall(const char* method, const char* slip_velocity = "0.1") {
  std::vector<std::string> wall = {"contact.wall.normal_model=COHESIVE_ZONE", "contact.wall.cohesion_j_per_m2=0.015",
                                   "contact.wall.cohesive_zone_length_m=1e-5",
                                   "contact.wall.tangential_model=MOLLIFIED_COULOMB",
                                   std::string("contact.wall.slip_velocity_m_per_s=") + slip_velocity,
                                   "contact.wall.tangential_damping_ratio=0"};
  if (std::string(method) == "EXPLICIT") wall.push_back("solver.multi_rate=true");
  return wall;
}

Run design_wall_crawler(const char* method, const char* step = "solver.time_step_s=0") {
  return crawler(method, step, design_wall(method));
}

TEST(DesignWall, TheExplicitSolverRunsItAndTheImplicitOneFollows) {
  const paper::Run e = design_wall_crawler("EXPLICIT");
  const paper::Run i = design_wall_crawler("IMPLICIT");
  const paper::Run fine = design_wall_crawler("IMPLICIT", "solver.time_step_s=0.001");
  ASSERT_EQ(e.frames.size(), i.frames.size());
  ASSERT_EQ(e.frames.size(), fine.frames.size());
  const Gap g = gap(e, i), gf = gap(e, fine);
  double moved = 0;
  int contact = 0;
  for (size_t c = 0; c < e.frames.back().cilia.size(); ++c) {
    moved = std::max(moved, norm(e.frames.back().cilia[c].tip - e.frames.front().cilia[c].tip));
    contact += e.frames.back().cilia[c].contact_nodes;
  }
  std::printf("[ design wall ] explicit %lld steps, implicit %lld; tips rms %.4f mm, worst %.4f mm, centroid off by "
              "%.5f mm; 1-ms steps: %.4f, %.4f, %.5f mm; tips moved up to %.3f mm; explicit contact nodes at the "
              "end %d\n",
              (long long)e.summary.steps, (long long)i.summary.steps, g.rms, g.worst, g.centroid, gf.rms, gf.worst,
              gf.centroid, moved, contact);
  EXPECT_GT(contact, 0) << "the robot must land on the design wall";
  EXPECT_GT(moved, 0.1) << "the field must move the tips";
  // The default step (5 ms here): tips within 1.25 % of the 4-mm cilium (RMS), 5 % at worst, the
  // centroid within 0.01 mm (measured 0.032, 0.136, 0.0053 mm); the 1-ms step closer, as a first-
  // order method must be (measured 0.011, 0.042, 0.0017 mm).
  EXPECT_LT(g.rms, 0.05);
  EXPECT_LT(g.worst, 0.2);
  EXPECT_LT(g.centroid, 0.01);
  EXPECT_LT(gf.rms, 0.5 * g.rms);
  EXPECT_LT(gf.worst, g.worst);
  EXPECT_LT(gf.centroid, 0.005);
  EXPECT_LT(i.summary.steps * 20, e.summary.steps);
}


// A step far shorter than the last one (a rejected step halved many times, or a frame time just
// ahead) starts with the local contact solve on the tangent assembled for the longer step. Its
// inertia must be the short step's: otherwise the step's inertial residual M v_n / h meets the
// long step's small inertia, the contact nodes move by a finite amount however short the step,
// and a rejected step that halves its way down can invert an element at every try. The short
// step moves every node by about h v, as it must.
TEST(ImplicitContact, AStepFarShorterThanTheLastMovesTheContactNodesByTheirVelocityTimesIt) {
  const Model model =
      compile(spec::to_scene(crawler_spec("IMPLICIT", "solver.time_step_s=0", design_wall("IMPLICIT", "0.05"))));
  ImplicitEuler solver(model);
  State s = initial_state(model);
  solver.advance_to(s, 100);  // landed and driven, at the default 5-ms step
  const State start = s;
  const ImplicitEuler::Stats before = solver.stats();
  int touching = 0;
  for (std::uint8_t t : start.wall.touching) touching += t;
  ASSERT_GT(touching, 0) << "the robot must stand on the floor";
  const double last = solver.current_step();
  ASSERT_GT(last, 1.0);
  const double h = 1e-3;  // 1 us: thousands of times shorter than the last step, 10x the minimum
  solver.advance_to(s, start.time + h);
  double moved = 0, predicted = 0;
  for (size_t q = 0; q < s.x.size(); ++q) {
    moved = std::max(moved, std::abs(s.x[q] - start.x[q]));
    predicted = std::max(predicted, std::abs(start.v[q]) * h);
  }
  const ImplicitEuler::Stats& after = solver.stats();
  std::printf("[ short step ] %d floor-contact nodes; a %.0e-ms step after %.2f-ms steps: %lld tries rejected, "
              "%lld Newton iterations; largest node move %.3g mm against |v| h = %.3g mm\n",
              touching, h, last, (long long)(after.rejected - before.rejected),
              (long long)(after.iterations - before.iterations), moved, predicted);
  EXPECT_EQ(after.rejected, before.rejected);
  EXPECT_EQ(after.rejections(StepRejection::kInverted), 0);
  EXPECT_LT(moved, 2 * predicted + 1e-9);
  // The local solve with the step's own inertia lands next to the answer (measured: 2 Newton
  // iterations; with the long step's inertia 4, its first iterate far from it).
  EXPECT_LE(after.iterations - before.iterations, 2);
}

}  // namespace
}  // namespace metachron

// Floor and self contact on the crawling deck against LAMMPS (trajectories/crawling_anti_6d,
// det/): after the robot lands, exact trajectories diverge (the adhesive force jumps by 2.8 mN
// when a node touches), so the README's tolerances are aggregate: centroid within 1e-3 mm,
// 220 nodes on the floor, total floor force within 1 %.
#include <gtest/gtest.h>

#include <cmath>

#include "core/model/compile.h"
#include "core/solver/integrator.h"
#include "reference.h"

namespace metachron {
namespace {
using testing::DeckOptions;
using testing::deck_scene;
using testing::read_dump;
using testing::ref;

const char* kCrawl = "trajectories/crawling_anti_6d/";

// The robot decks' contact lines (docs/contact.md §9), in core units.
ContactSettings deck_contact(bool legacy) {
  ContactSettings c;
  c.wall.enabled = true;
  c.wall.models = {contact::NormalModel::kDmt, contact::DampingModel::kMassVelocity,
                   contact::TangentialModel::kMindlinRescale, false, legacy};
  c.wall.material.youngs_modulus = 1500e3;
  c.wall.material.poisson_ratio = 0.44;
  c.wall.material.cohesion = 1.5;
  c.wall.material.normal_damping = 10;
  c.wall.material.tangential_damping_ratio = 1;
  c.wall.material.friction = 1;
  c.wall.height = 2.0;
  c.wall.legacy_wall_stiffness = legacy;
  c.self = c.wall;
  c.self.material.youngs_modulus = 185;
  c.self.material.poisson_ratio = 0.49;
  c.self.material.cohesion = 0.01;
  c.self.height = 0;
  c.self.legacy_wall_stiffness = false;
  c.node_diameter = 0.3;
  c.excluded_bond_hops = 2;
  return c;
}

Scene crawl(bool actuation) {
  DeckOptions o;
  o.lam = ref("crawling/robot_20x1.lam");
  o.magnetic_zmax = 4.0;
  for (int i = 0; i < 20; ++i) o.angles_deg.push_back(90 - 30 * i);
  o.field_t = actuation ? 0.018 : 0.0;
  o.rate_deg_s = 0.00008333 * 360 * 1000;
  o.phi0_deg = 90;
  o.clockwise = true;
  o.offset = {0, 0, 2.3};
  o.lock_sides_y = true;
  Scene s = deck_scene(o);
  s.contact = deck_contact(true);
  s.solver.time_step = 3e-4;
  return s;
}

struct Aggregate {
  Vec3 centroid;
  int touching = 0;
  double floor_z = 0;
};

Aggregate aggregate(const Model& m, const State& s) {
  Aggregate a;
  for (int i = 0; i < m.node_count; ++i) {
    a.centroid += Vec3(s.x[3 * i], s.x[3 * i + 1], s.x[3 * i + 2]);
    a.touching += s.wall.touching[i];
    a.floor_z += s.wall.force[3 * i + 2];
  }
  a.centroid *= 1.0 / m.node_count;
  return a;
}

Aggregate lammps_aggregate(const Model& m, const std::string& file) {
  const auto fr = read_dump(file);
  Aggregate a;
  double fz = 0;
  for (int i = 0; i < m.node_count; ++i) {
    a.centroid += Vec3(fr[0].x[3 * i], fr[0].x[3 * i + 1], fr[0].x[3 * i + 2]);
    a.touching += fr[0].x[3 * i + 2] - 0.15 < 2.0 ? 1 : 0;
    fz += fr[0].f[3 * i + 2] - m.gravity_force[3 * i + 2];  // internal and magnetic forces sum to 0
  }
  a.centroid *= 1.0 / m.node_count;
  a.floor_z = fz;
  return a;
}

void expect_close(const Aggregate& got, const Aggregate& want, const std::string& where, bool check_force) {
  EXPECT_LE(norm(got.centroid - want.centroid), 1e-3) << where;
  EXPECT_EQ(got.touching, want.touching) << where;
  if (check_force) {
    EXPECT_NEAR(got.floor_z, want.floor_z, 0.01 * std::abs(want.floor_z)) << where;
  }
  std::printf("[ contact ] %-16s centroid diff %.2e mm, touching %d (LAMMPS %d), floor force %.6f (LAMMPS %.6f) mN\n",
              where.c_str(), norm(got.centroid - want.centroid), got.touching, want.touching, got.floor_z, want.floor_z);
}

TEST(ContactParity, CrawlingRelaxationAndActuation) {
  REQUIRE_REFERENCE(ref(kCrawl));
  const std::string dir = ref(kCrawl) + "det/";
  const Model relax = compile(crawl(false));
  ASSERT_TRUE(relax.wall.enabled && relax.self.enabled);
  State s = initial_state(relax);
  {
    ExplicitVerlet vv(relax);
    vv.setup(s);
    EXPECT_EQ(s.self.touching, 0);  // all close pairs at step 0 are bonded neighbours
    for (long target : {20000L, 40000L, 60000L}) {
      while (s.step < target) vv.step(s);
      // The relax dumps' f includes the wall force of the same step (velocity-dependent part
      // from the half-step velocity, as here).
      expect_close(aggregate(relax, s), lammps_aggregate(relax, dir + "relax_" + std::to_string(target) + ".txt"),
                   "relax " + std::to_string(target), target == 60000);
    }
  }
  // reset_timestep 0 and a new run: field from 90 degrees, setup evaluation, same histories.
  const Model act = compile(crawl(true));
  s.step = 0;
  s.time = 0;
  s.forces_valid = false;
  ExplicitVerlet vv(act);
  vv.setup(s);
  for (long target : {1000L, 10000L, 20000L}) {
    while (s.step < target) vv.step(s);
    expect_close(aggregate(act, s), lammps_aggregate(act, dir + "actuation_" + std::to_string(target) + ".txt"),
                 "actuation " + std::to_string(target), target == 20000);
  }
}

}  // namespace
}  // namespace metachron

// The frames' interval-mean floor force (Frame::cilia[].mean_contact_force, friction.csv's
// *_mean_n columns): the floor's impulse over each frame interval, integrated by every solver
// at its own steps. It closes the robot's momentum balance over each interval: with no field,
// the floor holds the weight, the drag of the robot's settling ((M/τ) Δz/Δt of its mass
// centre) and its inertia (M Δv/Δt), up to the mean of the noise's kicks (sd √(2 kT (M/τ) / Δt)). The force at one step,
// under the decks' noise, is mostly that step's kicks and closes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "validation/paper_runs.h"

namespace metachron {
namespace {
using namespace metachron::paper;

// The reduced crawler (3 cilia, 0.8-mm mesh) with no field: it lands and settles.
paper::Run resting_crawler(const std::vector<std::string>& extra) {
  std::vector<std::string> sets = {"field.magnitude_t=0", "solver.duration_s=0.065", "output.frame_interval_s=0.005",
                                   "output.full_state_every=1", "geometry.carpet.mesh_size_m=0.0008",
                                   "geometry.carpet.cilia_count=3", "solver.time_step_s=0"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  paper::Run r;
  r.model = compile(spec::to_scene(preset("crawl-anti-6d", sets)));
  RunHooks hooks;
  hooks.on_frame = [&](const Frame& f) { r.frames.push_back(f); };  // with the positions
  r.summary = run(r.model, hooks).summary;
  return r;
}

struct Balance {
  double worst = 0;       // largest |floor mean − (weight + settling drag)| over the frames, in noise sd (or of the weight)
  double worst_step = 0;  // the same for the force at the frame's step, of the weight
  int frames = 0;
};

// Over the frames after 30 ms (landed): the mean floor force z against weight + drag.
Balance momentum_balance(const paper::Run& r, const char* what) {
  const Model& m = r.model;
  double weight = 0, mass = 0;
  for (int i = 0; i < m.node_count; ++i) weight -= m.gravity_force[3 * i + 2], mass += m.mass[i];
  const double gamma = mass / m.solver.drag_time;  // the drag of the whole robot, force per velocity
  auto mass_centre_z = [&](const Frame& f) {
    double z = 0;
    for (int i = 0; i < m.node_count; ++i) z += m.mass[i] * f.positions[3 * i + 2];
    return z / mass;
  };
  Balance b;
  const auto& fr = r.frames;
  // Frames k-1 -> k, with the mass centre's velocity at each end by central differences (k-2 .. k+1).
  for (size_t k = 2; k + 1 < fr.size(); ++k) {
    const Frame &f0 = fr[k - 1], &f = fr[k];
    if (f0.time < 30) continue;
    bool positions = true;
    for (size_t j = k - 2; j <= k + 1; ++j) positions &= fr[j].positions.size() == 3u * m.node_count;
    if (!positions) {
      ADD_FAILURE() << "frames without positions";
      return b;
    }
    const double dt = f.time - f0.time;
    const double drag = gamma * (mass_centre_z(f) - mass_centre_z(f0)) / dt;
    const double v1 = (mass_centre_z(fr[k + 1]) - mass_centre_z(f0)) / (fr[k + 1].time - f0.time);
    const double v0 = (mass_centre_z(f) - mass_centre_z(fr[k - 2])) / (f.time - fr[k - 2].time);
    const double inertia = mass * (v1 - v0) / dt;
    const double noise_sd = std::sqrt(2 * m.solver.temperature * gamma / dt);
    double mean = f.substrate.mean_contact_force.z, at_step = f.substrate.contact_force.z;
    for (const auto& c : f.cilia) mean += c.mean_contact_force.z, at_step += c.contact_force.z;
    const double scale = std::max(noise_sd, 1e-3 * weight);
    const double held = weight + drag + inertia;
    b.worst = std::max(b.worst, std::abs(mean - held) / scale);
    b.worst_step = std::max(b.worst_step, std::abs(at_step - held) / weight);
    std::printf("[ floor mean ] %s t %.0f ms: floor mean %.5f mN, at the step %.5f; weight %.5f + drag %+.5f + "
                "inertia %+.5f; noise sd %.4f\n", what, f.time, mean, at_step, weight, drag, inertia, noise_sd);
    ++b.frames;
  }
  EXPECT_GE(b.frames, 4) << what;
  return b;
}

TEST(FloorMeanForce, ClosesTheMomentumBalanceUnderTheDecksNoise) {
  for (bool multi_rate : {false, true}) {
    const paper::Run r = resting_crawler({std::string("solver.multi_rate=") + (multi_rate ? "true" : "false")});
    const Balance b = momentum_balance(r, multi_rate ? "multi-rate" : "single-rate");
    EXPECT_LT(b.worst, 4.0) << "the mean floor force misses the balance by more than 4 sd of the noise's mean";
    EXPECT_GT(b.worst_step, 1.0) << "the force at one step should be the noise's, far off the weight";
  }
}

// Without noise the balance closes to the integration's own error: a missed sub-step or a
// wrong step length in the integral would be a whole fraction of the weight.
TEST(FloorMeanForce, ClosesTheMomentumBalanceWithoutNoise) {
  for (const char* mode : {"solver.multi_rate=false", "solver.multi_rate=true", "solver.mode=DESIGN"}) {
    const Balance b = momentum_balance(resting_crawler({"solver.temperature_j=0", mode}), mode);
    EXPECT_LT(b.worst, 2.0) << mode << ": in thousandths of the weight";
  }
}

TEST(FloorMeanForce, IsTheForceAtTheFrameWhereNothingChanges) {
  // Without noise, at rest: the interval mean and the force at the frame's step agree.
  const paper::Run r = resting_crawler({"solver.temperature_j=0", "solver.multi_rate=true"});
  const Frame& last = r.frames.back();
  for (size_t c = 0; c < last.cilia.size(); ++c)
    EXPECT_NEAR(last.cilia[c].mean_contact_force.z, last.cilia[c].contact_force.z,
                0.02 * std::abs(last.cilia[c].contact_force.z) + 1e-6) << c;
  // The run's first frame has no interval: the instantaneous force.
  const Frame& first = r.frames.front();
  EXPECT_EQ(first.substrate.mean_contact_force.z, first.substrate.contact_force.z);
}

}  // namespace
}  // namespace metachron

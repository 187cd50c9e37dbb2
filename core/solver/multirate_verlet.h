#pragma once
// Velocity Verlet at two rates (docs/solvers.md, "Multi-rate floor contact"). The floor's contact
// stiffness at the adhesive working point sets a step ~3x below the lattice's own, but only the
// few nodes near the floor feel it. Every node takes the lattice's step; the nodes in a band
// above the floor ("fine" nodes) take `substeps` sub-steps of it with their whole force (lattice,
// floor, noise at the sub-step's amplitude), the other nodes next to them ("halo") moving along
// their straight drift in between. At the step's end every node is in step again, so the set is
// chosen anew each step from the positions and velocities. A MuJoCo-like pipeline of stages:
// select_fine_nodes, kick + drift, fine sub-steps, node-node contact, force pass + kick.
#include <cstdint>
#include <vector>

#include "core/solver/integrator.h"

namespace metachron {

class MultiRateVerlet final : public Integrator {
 public:
  explicit MultiRateVerlet(const Model& model, bool cache_field = true);  // as ExplicitVerlet's
  std::string name() const override { return "explicit-verlet-multirate"; }
  void setup(State& state) override;
  void step(State& state) override;
  void checkpoint_sync() override { ws_.sync_field_cache(); }
  std::string save_state() const override;  // the band (it has hysteresis) and the stats
  void load_state(const std::string& bytes) override;

  struct Stats {
    std::int64_t steps = 0;
    std::int64_t fine_node_steps = 0;   // sum over steps of the fine set's size
    std::int64_t set_rebuilds = 0;      // steps whose fine set differed from the previous one
    // Nodes found touching the floor at a step's start that had been outside the band during the
    // step (their touch-down was resolved at the lattice's step, not the sub-step); the band is
    // chosen so that this stays 0.
    std::int64_t missed_touchdowns = 0;
  };
  const Stats& stats() const { return stats_; }

 private:
  void select_fine_nodes(const State& s);
  void rebuild_lists();
  void fine_substeps(State& s, std::int64_t fine0, int& inverted);

  const Model& model_;
  ForceWorkspace ws_;
  std::vector<std::uint8_t> fine_;   // per node: in the band this step
  std::vector<int> fine_nodes_, fine_elements_, halo_;
  std::vector<double> halo_x0_;      // 3 per halo node: positions at the step's start
  std::vector<int> mark_;            // per node / element: epoch of the last list build
  std::vector<int> element_mark_;
  int epoch_ = 0;
  bool force_rebuild_ = false;  // lists to be rebuilt from a loaded band
  bool band_changed_ = false;   // shared by the step's threads
  Stats stats_;
};

}  // namespace metachron

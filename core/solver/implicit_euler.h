#pragma once
// Implicit (backward-Euler) integrator for the quasi-static regime of the decks: the field
// turns once in 12 s while the lattice's fastest modes ring at ~0.1 ms, so the explicit step
// wastes ~10^7 steps per cycle resolving dynamics that the drag kills in 1 ms.
//
// Each step solves, for x = x_{n+1} with v = (x - x_n)/h,
//   R(x) = M (x - x_n - h v_n)/h^2 - F(x, v, t_{n+1}) = 0,
// where F is the same total force as the explicit solver's (lattice, volume term, magnetic,
// gravity, Langevin drag, floor and self contact, axis locks). Newton iterations use the exact
// lattice tangent (springs + volume Hessian), the mass/drag diagonal, each floor-contact
// node's law tangent and the touching node pairs' blocks (implicit_contact.cpp), whose friction
// is smoothed as the floor's with the cap fixed per step (PairFrictionSmoothing: the pair law's
// own kinked stick/slip makes Newton converge only linearly). The factorization (single
// precision) is kept across iterations and steps and serves as the preconditioner of GMRES on
// the current tangent (inexact Newton), refreshed when GMRES needs too many vectors or a step
// too many iterations; the symbolic analysis is done once per job.
// Floor contact (docs/solvers.md): the contact set and the Coulomb cap are fixed per step (the
// cap lags one step), touch-down within a step re-solves with the grown set, the contact nodes'
// equations are eliminated by local 3x3 solves after each global update, and the friction
// is a smoothed Coulomb law (wall_force_smoothed). Approximations that vanish as h -> 0: inertia
// and damping are first-order in h, stick/slip, touch-down and lift-off are resolved at step
// granularity, the cap lags by one step. The friction smoothing (ImplicitSettings::
// stick_displacement) does not depend on h.
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>

#include "core/solver/integrator.h"

namespace metachron {

struct ImplicitSettings {
  double max_step = 0;          // ms; 0 = automatic (1/240 of a field period, <= frame interval)
  double min_step = 1e-4;       // ms; below this the solver gives up with an error
  double residual_tol = 1e-6;   // ||R||_inf relative to the force scale (external + inertial)
  double step_tol = 1e-9;       // mm: ||dx||_inf that counts as converged
  int max_iterations = 12;      // Newton iterations per step (a step that needs more is halved)
  double snap_limit = 0.2;      // mm: largest nodal motion per step before the step is halved
  int refresh_after = 6;        // refactorize when a step needed more iterations than this
  // Inexact Newton between factorizations: GMRES on the current tangent, preconditioned by the
  // last factorization, to this relative residual within this many Krylov vectors (0: plain
  // modified Newton with the stale factorization).
  int krylov_iterations = 10;
  double krylov_tol = 1e-2;
  // Keep the factorization in single precision (tangent_factor.h): faster preconditioner
  // solves, the same answer (GMRES works on the double tangent). Ignored without GMRES.
  bool single_precision_factor = true;
  // The line search accepts a trial point where ||R||_2 decreases (Armijo), and up to
  // growth_accepts full Newton steps per step that raise it by less than growth_factor over the
  // step's best iterate.
  int growth_accepts = 3;
  double growth_factor = 100;
  // Floor friction: the stick spring is softened so that the cap is reached after at least this
  // tangential displacement (mm); the law's own spring reaches it after ~1e-6 mm.
  double stick_displacement = 1e-4;
};

// Why a step was rejected (and retried with half the step). The values index
// ImplicitEuler::Stats::rejected_by.
enum class StepRejection : int {
  kFactorization = 1,          // the tangent was not positive definite
  kNoDescent = 2,              // no line-search descent even with a fresh factorization
  kIterations = 3,             // Newton ran out of iterations
  kTouchDownUnconverged = 4,   // not converged after the contact set grew within the step
  kTouchDownRounds = 5,        // the contact set kept growing (16 rounds)
  kSnapLimit = 6,              // some element deformed by more than the snap limit in the step
  kInverted = 7,               // an iterate inverted an element
};
const char* describe(StepRejection why);

class ImplicitEuler final : public Integrator {
 public:
  ImplicitEuler(const Model& model, ImplicitSettings settings = {});
  ~ImplicitEuler() override;
  std::string name() const override { return "implicit-euler"; }
  void setup(State& state) override;
  void step(State& state) override;  // one step of the current size (accepted or retried smaller)
  void advance_to(State& state, double t) override;
  // Checkpoints: the step size and its growth streak are saved; the kept factorization is not
  // (it is dropped at each checkpoint, in the interrupted and the uninterrupted run alike).
  std::string save_state() const override;
  void load_state(const std::string& bytes) override;
  void checkpoint_sync() override;

  double current_step() const { return h_; }
  // The step to take toward a target `remaining` ms ahead: the current size, evened out so that
  // the target is hit without a sliver step at the end. Steps up to 1e-6 over the size count as
  // the size: frame intervals and periods pass through 9-digit spec values, and a 100.004-ms
  // frame must take two 50.002-ms steps, not three.
  double step_toward(double remaining) const {
    const double k = std::ceil(remaining / h_ - 1e-6);
    return k > 1 ? remaining / k : remaining;
  }
  struct Stats {
    std::int64_t steps = 0, rejected = 0, iterations = 0, factorizations = 0, evaluations = 0;
    std::int64_t krylov_iterations = 0;  // GMRES vectors (one preconditioner solve each)
    double factor_seconds = 0, assemble_seconds = 0, solve_seconds = 0, eval_seconds = 0;  // wall time by phase
    double local_seconds = 0;  // the local contact solves
    double rejected_seconds = 0;          // wall time of the tries that were rejected
    std::int64_t rejected_iterations = 0;  // Newton iterations of the rejected tries
    std::int64_t rejected_by[8] = {};  // rejected steps by StepRejection (index = its value)
    std::int64_t rejections(StepRejection why) const { return rejected_by[static_cast<int>(why)]; }
  };
  const Stats& stats() const { return stats_; }

 private:
  struct Impl;  // the solver's context and the stages of a step (implicit_context.h)
  // One step of size h from s: s advanced, or the reason it was rejected (s unchanged).
  std::optional<StepRejection> try_step(State& s, double h);
  const Model& model_;
  ImplicitSettings cfg_;
  double h_ = 0, h_max_ = 0;
  int streak_ = 0;
  Stats stats_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metachron

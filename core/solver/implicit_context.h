#pragma once
// The implicit solver's context: what one backward-Euler step reads and writes, and the step's
// stages as functions over it, in the way MuJoCo's solver orchestrates named stages over its
// data. Internal to core/solver: implicit_euler.cpp holds the step (prepare, iterate, settle,
// commit) and the Newton iterations, implicit_contact.cpp the contact stages (the floor's
// contact set and its local elimination, node-node contact in the tangent). docs/solvers.md
// describes the method.
#include <chrono>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "core/solver/implicit_euler.h"
#include "core/solver/krylov.h"
#include "core/solver/tangent_factor.h"
#include "core/solver/tangent_matrix.h"

namespace metachron {

// Adds the scope's wall time to a counter (the phase timings of ImplicitEuler::Stats).
struct PhaseClock {
  explicit PhaseClock(double& sink) : sink_(sink), t0_(std::chrono::steady_clock::now()) {}
  ~PhaseClock() { sink_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  double& sink_;
  std::chrono::steady_clock::time_point t0_;
};

// Damped Newton with backtracking on ||g||_2 for the small dense systems of the contact
// elimination (one node's 3 equations, a tip face's 3k): from p (p.y with its residual p.g),
// steps while ||g||_inf > tol, at most max_iterations times, each step halved up to
// max_halvings times until Armijo's decrease (1 - 1e-4 alpha) holds. direction(p, step) writes
// the Newton step at p; residual(q) fills q.g (and whatever else q caches) at q.y. Stops early,
// keeping the best point, when no halving decreases ||g||.
template <class Point, class Vector, class Direction, class Residual>
void damped_newton(Point& p, Point& trial, Vector& step, const Direction& direction, const Residual& residual,
                   double tol, int max_iterations, int max_halvings) {
  for (int it = 0; it < max_iterations && p.g.template lpNorm<Eigen::Infinity>() > tol; ++it) {
    direction(p, step);
    const double g2 = p.g.norm();
    bool decreased = false;
    double alpha = 1;
    for (int ls = 0; ls < max_halvings && !decreased; ++ls, alpha *= 0.5) {
      trial.y = p.y + alpha * step;
      residual(trial);
      decreased = trial.g.norm() < (1 - 1e-4 * alpha) * g2;
    }
    if (!decreased) return;
    std::swap(p, trial);
  }
}

struct ImplicitEuler::Impl {
  Impl(const Model& model, const ImplicitSettings& settings, Stats& stats);

  const Model& m;
  const ImplicitSettings& cfg;
  Stats& stats;
  TangentMatrix tm;
  ForceWorkspace ws;
  TangentFactor factor;
  double factor_h = 0;
  bool refresh = true;  // refactorize at the next opportunity
  // Assemble and factorize at the next step's start, as a fresh solver does (its local contact
  // solves read the lattice blocks of the last assembled tangent): checkpoints (checkpoint_sync).
  bool restart = false;

  // --- the step being solved ------------------------------------------------------------------
  double h = 0, t1 = 0, inv_h = 0, inv_h2 = 0;
  // The step's velocity, backward Euler's.
  double velocity(int q, double xq) const { return (xq - x_n[q]) * inv_h; }
  double mass_coeff = 0;  // M's coefficient in the tangent: 1/h^2 + 1/(h tau_drag)
  // mass_coeff of the last assembled tangent. The local contact solves read its lattice blocks
  // during a step that may be shorter (after a rejection) or longer: they add
  // M (mass_coeff - assembled_mass_coeff) to its diagonal so that their inertia is the step's
  // (a short step's inertial residual M v_n / h against a long step's small inertia moves the
  // contact nodes by a finite amount however short the step).
  double assembled_mass_coeff = 0;
  double mass_shift(int i) const { return m.mass[i] * (mass_coeff - assembled_mass_coeff); }
  double rounding = 0;    // residual floor of the inertial term's rounding (see begin_step)
  std::int64_t step1 = 0;
  double tol = 0;         // residual tolerance (mN) of the step
  double rnorm = 0;       // ||R||_inf at the current iterate
  bool converged = false;
  int iteration = 0;      // Newton iterations of the step, all rounds together
  int growth_left = 0;    // full Newton steps that may still raise ||R|| in this step
  double best_l2 = 0;     // the smallest ||R||_2 of the step's iterates (the growth ceiling's base)
  std::vector<double> x_n, v_n, x, v, F, R, dx, x_try, F_try, R_try;
  State work;  // contact histories of the trial states (restored from the step start each time)
  WallContactState wall_start;
  SelfContactState self_start;
  GmresWorkspace krylov;   // Krylov basis of the inexact Newton solves
  Eigen::VectorXd rhs;     // -R of the current iterate
  double last_l2 = 0;          // ||R||_2 of the last evaluation (line-search merit)
  double last_l2_current = 0;  // ||R||_2 at the current iterate

  // --- floor contact (implicit_contact.cpp) ---------------------------------------------------
  std::vector<std::uint8_t> wall_set;  // floor contact set of the step
  std::vector<double> wall_cap;        // Coulomb cap of the step per node
  std::vector<double> wall_eps;        // smoothed-friction length of the step per node (mm)
  std::vector<double> blocks;          // floor-law tangent per node (9N): -dF_wall/dx
  // Tip faces: the contact set split into groups connected through the lattice, each solved
  // together (dense Newton) by the local solves.
  std::vector<int> group_start, group_nodes, local_index, group_id;
  std::vector<int> dense_groups;  // groups solved densely in this call
  std::vector<int> set_nodes;     // nodes of the large groups (node-wise sweeps)
  std::vector<double> r_local;    // residuals of the sweeps, 3N
  // Workspace of one group's dense solve; one per thread (the groups are solved in parallel).
  struct GroupPoint {
    Eigen::VectorXd y, g, f;  // positions, residual, floor forces of the group's nodes
  };
  struct GroupWork {
    Eigen::MatrixXd a, j;  // lattice block of a group; its Newton matrix
    Eigen::VectorXd y0, f0, dy, step;
    GroupPoint p, trial;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  };
  std::vector<GroupWork> group_work;

  // --- node-node contact in the Newton system (implicit_contact.cpp) --------------------------
  // Per touching pair, K = -dF_i/dx_i (symmetrized, negative eigenvalues dropped): K goes into
  // both nodes' diagonal blocks of the assembled (and factorized) tangent, the coupling -K
  // between them into the GMRES products (the pairs are not in the lattice's pattern).
  struct PairBlock {
    int i, j;
    double k[9];
  };
  std::vector<PairBlock> pair_blocks;
  std::vector<double> tangent_blocks;  // floor blocks + the pairs' diagonal parts, 9N
  PairFrictionSmoothing pair_smoothing;  // the step's node-node friction (begin_step)
  const PairFrictionSmoothing* pair_law() const {
    return m.self.enabled ? &pair_smoothing : nullptr;
  }

  // --- stages of a step (implicit_euler.cpp) --------------------------------------------------
  void begin_step(const State& s, double step);  // step constants, step-start copies
  void predict();                                // the first iterate
  // R(x) into R (and the forces into F); returns ||R||_inf over the free dofs.
  double evaluate(const std::vector<double>& x, std::vector<double>& F, std::vector<double>& R);
  double force_scale() const;  // the force scale of the relative residual tolerance
  bool factorize();            // assemble and factorize at x; false if not positive definite
  std::optional<StepRejection> start_iterate();
  // Newton iterations until converged or `max_iterations` in the step (all rounds).
  std::optional<StepRejection> iterate(int max_iterations);
  void newton_direction(bool fresh);  // dx for the current iterate
  bool line_search();                 // x + alpha dx accepted into x (false: no descent)
  std::optional<StepRejection> settle_touch_down();
  bool snaps() const;  // some element deformed by more than the snap limit
  void commit(State& s);

  // --- contact stages (implicit_contact.cpp) --------------------------------------------------
  void select_floor_set(const State& s);  // set and caps from the step start
  void add_to_set(int i, const double* xi, const double* vi);
  int touch_down();  // nodes that reached the floor within the step join the set; how many
  void node_wall_force(int i, const double* y, double* f) const;
  void node_wall_tangent(int i, const double* y, const double* f0, double* B) const;
  void contact_blocks();  // floor and pair blocks at the current iterate
  void pair_tangents();
  void add_pair_coupling(const double* v, double* out) const;
  // Nonlinear elimination of the floor contact set's equations (the other nodes held).
  void eliminate_contact(std::vector<double>& x, const std::vector<double>& R, double ltol);
  void build_groups();
  void group_solve(const int* nodes, int k, std::vector<double>& x, const std::vector<double>& R, double ltol,
                   GroupWork& w) const;
  void sweep_solve(std::vector<double>& x, const std::vector<double>& R, double ltol);
};

}  // namespace metachron

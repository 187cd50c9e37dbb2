// The implicit step as a sequence of stages over the solver's context (implicit_context.h):
//   begin_step -> select_floor_set -> predict -> start_iterate -> iterate -> settle_touch_down
//   -> snap check -> commit,
// with the Newton iteration itself split into newton_direction (factorization or GMRES) and
// line_search. Contact stages live in implicit_contact.cpp; docs/solvers.md has the method.
#include "core/solver/implicit_euler.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "core/model/magnetic_load.h"
#include "core/solver/implicit_context.h"
#include "core/util/bytes.h"
#include "core/util/units.h"

namespace metachron {
namespace {
// A duration for a message: the minimum step is 1e-7 s, which std::to_string prints as 0.000000.
std::string short_seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", s);
  return b;
}

double inf_norm_free(const std::vector<double>& r, const TangentMatrix& tm) {
  double m = 0;
  for (size_t q = 0; q < r.size(); ++q)
    if (!tm.fixed(static_cast<int>(q))) m = std::max(m, std::abs(r[q]));
  return m;
}
}  // namespace

const char* describe(StepRejection why) {
  switch (why) {
    case StepRejection::kFactorization: return "tangent not positive definite";
    case StepRejection::kNoDescent: return "no descent with a fresh factorization";
    case StepRejection::kIterations: return "Newton out of iterations";
    case StepRejection::kTouchDownUnconverged: return "not converged after touch-down";
    case StepRejection::kTouchDownRounds: return "contact set still growing after 16 rounds";
    case StepRejection::kSnapLimit: return "an element deformed past the snap limit";
    case StepRejection::kInverted: return "an iterate inverted an element";
  }
  return "unknown";
}

ImplicitEuler::Impl::Impl(const Model& model, const ImplicitSettings& settings, Stats& st)
    : m(model),
      cfg(settings),
      stats(st),
      tm(model),
      ws(model),
      factor(settings.single_precision_factor && settings.krylov_iterations > 0, tm.dof_parts(model),
             model.solver.threads) {
  const int n = model.node_count, n3 = 3 * n;
  for (auto* vec : {&x_n, &v_n, &x, &v, &F, &R, &dx, &x_try, &F_try, &R_try}) vec->assign(n3, 0.0);
  blocks.assign(9 * n, 0.0);
  tangent_blocks.assign(9 * n, 0.0);
  r_local.assign(n3, 0.0);
  local_index.assign(n, -1);
  group_id.assign(n, -1);
}

ImplicitEuler::ImplicitEuler(const Model& model, ImplicitSettings settings)
    : model_(model), cfg_(settings), impl_(nullptr) {
  impl_ = std::make_unique<Impl>(model, cfg_, stats_);
  // The fastest the field turns (a field program's fastest segment or table interval, or its
  // sources' programs), as a period.
  const double rate = fastest_turn_rate(model.field, model.sources);
  const double period = rate > 0 ? 2 * std::numbers::pi / rate : 0;
  // 1.5 degrees of field per step: 50 ms at the decks' 12-s period (two steps per 0.1-s frame).
  // Against 1/400 the crawl moves by <= 0.02 mm/cycle (the step-sequence spread) and the tips
  // by <= 0.06 mm RMS at the 1.2-s period (docs/solvers.md).
  h_max_ = cfg_.max_step > 0 ? cfg_.max_step : (period > 0 ? period / 240 : 10.0);
  if (model.output.frame_interval > 0) h_max_ = std::min(h_max_, model.output.frame_interval);
  if (model.solver.time_step > 0) h_max_ = model.solver.time_step;
  h_ = h_max_;
}

ImplicitEuler::~ImplicitEuler() = default;

std::string ImplicitEuler::save_state() const {
  ByteWriter w;
  w.put(h_);
  w.put(streak_);
  w.put(stats_);
  return w.bytes();
}

void ImplicitEuler::load_state(const std::string& bytes) {
  if (bytes.empty()) return;
  ByteReader r(bytes);
  r.get(h_);
  r.get(streak_);
  r.get(stats_);
  impl_->refresh = true;
}

void ImplicitEuler::checkpoint_sync() { impl_->refresh = impl_->restart = true; }

void ImplicitEuler::setup(State& s) {
  ExplicitVerlet(model_, false).setup(s);  // forces at the start, contact state sized, histories kept
}

// --- stages -------------------------------------------------------------------------------------

void ImplicitEuler::Impl::begin_step(const State& s, double step) {
  h = step;
  t1 = s.time + h;
  step1 = s.step + 1;
  inv_h = 1.0 / h;
  inv_h2 = inv_h * inv_h;
  x_n = s.x;
  v_n = s.v;
  mass_coeff = inv_h2 + (m.solver.drag_time > 0 ? inv_h / m.solver.drag_time : 0.0);
  wall_start = s.wall;
  self_start = s.self;
  // Tiny steps: the inertial term M (x - x_n)/h^2 carries a rounding error of ~eps |x| m/h^2,
  // below which no iteration can go; the tolerance never asks for less than 100 times that.
  double x_max = 0, m_max = 0;
  for (double q : x_n) x_max = std::max(x_max, std::abs(q));
  for (double q : m.mass) m_max = std::max(m_max, q);
  rounding = 100 * std::numeric_limits<double>::epsilon() * x_max * m_max * inv_h2;
  pair_smoothing = {x_n.data(), v_n.data(), h, cfg.stick_displacement};
  iteration = 0;
  converged = false;
  growth_left = cfg.growth_accepts;
}

// R(x) = M (x - x_n - h v_n)/h^2 - F(x, (x - x_n)/h, t1); F includes drag, contact, locks.
double ImplicitEuler::Impl::evaluate(const std::vector<double>& xs, std::vector<double>& Fs, std::vector<double>& Rs) {
  const PhaseClock tick(stats.eval_seconds);
  ++stats.evaluations;
  const int n3 = 3 * m.node_count;
  for (int q = 0; q < n3; ++q) v[q] = velocity(q, xs[q]);
  work.wall = wall_start;
  // A pair list rebuilt for a trial position is kept for the rest of the step (it carries the
  // step-start histories, so the forces are those of a list rebuilt at every evaluation);
  // otherwise each evaluation of a step that moves more than half the skin rebuilds it again.
  if (m.self.enabled) update_pair_list(m.self, xs.data(), m.node_count, self_start);
  work.self = self_start;
  ForceInputs in{xs.data(), v.data(), t1, step1, h, false, &work};
  if (m.wall.enabled) {
    in.wall_set = wall_set.data();
    in.wall_cap = wall_cap.data();
    in.wall_eps = wall_eps.data();
  }
  in.pair_smoothing = pair_law();
  compute_forces(m, ws, in, Fs.data());
  for (int q = 0; q < n3; ++q)
    Rs[q] = tm.fixed(q) ? 0.0 : m.mass[q / 3] * (xs[q] - x_n[q] - h * v_n[q]) * inv_h2 - Fs[q];
  double two = 0;
  for (int q = 0; q < n3; ++q) two += Rs[q] * Rs[q];
  last_l2 = std::sqrt(two);
  return inf_norm_free(Rs, tm);
}

// External loads and the floor contact of the step, for a relative residual.
double ImplicitEuler::Impl::force_scale() const {
  double fs = rounding / cfg.residual_tol;
  const Vec3 B = field_vector(m.field, t1);
  const auto& q = m.magnetic.weight();
  for (int i = 0; i < m.node_count; ++i) {
    fs = std::max(fs, std::abs(q[i]) * norm(B));
    for (int d = 0; d < 3; ++d) fs = std::max(fs, std::abs(m.gravity_force[3 * i + d]));
    if (m.wall.enabled && wall_set[i])
      for (int d = 0; d < 3; ++d) fs = std::max(fs, std::abs(work.wall.force[3 * i + d]));
  }
  return std::max(fs, 1e-9);
}

// Predictor: with the floor, the last state (extrapolating the velocity drives contact nodes
// through the floor and across the friction's stick zone, and in the drag-dominated regime, 1 ms
// relaxation against steps of milliseconds, x_n is nearly as close anyway); without it the
// previous velocity carried over. Clamped nodes stay.
void ImplicitEuler::Impl::predict() {
  const bool extrapolate = !m.wall.enabled;
  for (int q = 0; q < 3 * m.node_count; ++q) x[q] = tm.fixed(q) || !extrapolate ? x_n[q] : x_n[q] + h * v_n[q];
}

bool ImplicitEuler::Impl::factorize() {
  const PhaseClock tick(stats.factor_seconds);
  contact_blocks();
  {
    const PhaseClock tick2(stats.assemble_seconds);
    tm.assemble(m, x.data(), mass_coeff, tangent_blocks.data(), m.solver.threads, t1);
    assembled_mass_coeff = mass_coeff;
  }
  const bool ok = factor.factorize(tm.matrix());
  ++stats.factorizations;
  factor_h = h;
  refresh = false;
  return ok;
}

// The residual at the predictor and, with the floor, after the first local contact solve.
std::optional<StepRejection> ImplicitEuler::Impl::start_iterate() {
  try {
    rnorm = evaluate(x, F, R);
  } catch (const SimulationError&) {
    x = x_n;  // the predictor inverted an element: start from the last state
    rnorm = evaluate(x, F, R);
  }
  tol = cfg.residual_tol * force_scale();
  if (m.wall.enabled) {
    // The local solves read the lattice blocks of an assembled tangent.
    if ((!factor.analysed() || restart) && !factorize()) return StepRejection::kFactorization;
    restart = false;
    eliminate_contact(x, R, 0.1 * tol);
    rnorm = evaluate(x, F, R);
    tol = cfg.residual_tol * force_scale();
  }
  last_l2_current = best_l2 = last_l2;
  converged = rnorm <= tol;
  return std::nullopt;
}

// dx for the current iterate: the factorization's solve, improved by GMRES on the current
// tangent (inexact Newton) when the factorization is from an earlier iterate or step, or when
// touching node pairs couple what the factorization leaves out. Too many Krylov vectors with
// a stale factorization: it is refreshed next iteration.
void ImplicitEuler::Impl::newton_direction(bool fresh) {
  const int n3 = 3 * m.node_count;
  Eigen::Map<const Eigen::VectorXd> Rv(R.data(), n3);
  Eigen::Map<Eigen::VectorXd> dxv(dx.data(), n3);
  {
    const PhaseClock tick(stats.solve_seconds);
    factor.solve(Rv, rhs);
    dxv = -rhs;
  }
  if (cfg.krylov_iterations <= 0 || (fresh && pair_blocks.empty())) return;
  if (!fresh) {
    const PhaseClock tick(stats.assemble_seconds);
    contact_blocks();
    tm.assemble(m, x.data(), mass_coeff, tangent_blocks.data(), m.solver.threads, t1);
    assembled_mass_coeff = mass_coeff;
  }
  const PhaseClock tick(stats.solve_seconds);
  rhs = -Rv;
  auto apply = [&](const auto& vin, Eigen::VectorXd& out) {
    out.resize(n3);
    tm.multiply(vin.data(), out.data(), m.solver.threads);
    add_pair_coupling(vin.data(), out.data());
  };
  auto precondition = [&](const auto& vin, Eigen::VectorXd& out) { factor.solve(vin, out); };
  const GmresResult g = gmres(apply, precondition, rhs, dxv, cfg.krylov_tol, cfg.krylov_iterations, krylov);
  stats.krylov_iterations += g.iterations;
  if (!g.converged && !fresh) refresh = true;
}

// Line search on ||R||_2. The first trial is the full step, which is kept even when it raises
// ||R|| by up to cfg.growth_factor, a few times per step: near a stick-slip transition the
// residual's curvature (the volume term after the tips slide) makes Armijo backtracking creep
// with steps of 1/8-1/16 for many iterations, while the full Newton step lands next to the
// solution. With the floor, each trial point gets the local contact solve first.
bool ImplicitEuler::Impl::line_search() {
  const int n3 = 3 * m.node_count;
  double alpha = 1.0, rtry = INFINITY, l2try = INFINITY;
  const double l2 = last_l2_current;
  bool accepted = false;
  for (int ls = 0; ls < 8; ++ls, alpha *= 0.5) {
    for (int q = 0; q < n3; ++q) x_try[q] = x[q] + alpha * dx[q];
    try {
      rtry = evaluate(x_try, F_try, R_try);
      if (m.wall.enabled) {
        eliminate_contact(x_try, R_try, 0.1 * tol);
        rtry = evaluate(x_try, F_try, R_try);
      }
    } catch (const SimulationError&) {
      rtry = INFINITY;
    }
    l2try = std::isfinite(rtry) ? last_l2 : INFINITY;
    // The ceiling is growth_factor over the best iterate of the step, not over the last one:
    // accepted growths must not compound (three of 100x each took a lift-off step from
    // ||R|| = 0.45 to 2e3 mN and into an inverted element).
    if (ls == 0 && growth_left > 0 && l2try < cfg.growth_factor * best_l2 && l2try >= l2) {
      --growth_left;
      accepted = true;
      break;
    }
    if (l2try < (1 - 1e-4 * alpha) * l2) {
      accepted = true;
      break;
    }
  }
  if (!accepted) return false;
  double dxmax = 0;
  for (int q = 0; q < n3; ++q) dxmax = std::max(dxmax, std::abs(x_try[q] - x[q]));
  x.swap(x_try);
  F.swap(F_try);
  R.swap(R_try);
  rnorm = rtry;
  last_l2_current = l2try;
  best_l2 = std::min(best_l2, l2try);
  converged = rnorm <= tol || dxmax <= cfg.step_tol;
  return true;
}

std::optional<StepRejection> ImplicitEuler::Impl::iterate(int max_iterations) {
  for (; !converged && iteration < max_iterations; ++iteration) {
    bool fresh = false;
    // A factorization made for another step size still preconditions GMRES well (only the mass
    // term differs) unless the sizes are far apart; without GMRES it must match.
    const bool other_h = cfg.krylov_iterations > 0 ? !(h > 0.5 * factor_h && h < 2 * factor_h) : factor_h != h;
    if (refresh || !factor.valid() || other_h) {
      if (!factorize()) return StepRejection::kFactorization;
      fresh = true;
    }
    newton_direction(fresh);
    const bool descended = line_search();
    ++stats.iterations;
    if (!descended) {
      // No descent with this factorization: refresh it at the current iterate, or give up.
      refresh = true;
      if (fresh) return StepRejection::kNoDescent;
    }
  }
  return std::nullopt;
}

// Touch-down within the step: nodes that reached the floor join the set and the step is solved
// again from the current iterate (the set only grows within a step; lift-off takes effect at
// the next step, which starts from the overlap test).
std::optional<StepRejection> ImplicitEuler::Impl::settle_touch_down() {
  if (!m.wall.enabled) return std::nullopt;
  for (int round = 0; round < 16; ++round) {
    if (touch_down() == 0) return std::nullopt;
    refresh = true;
    rnorm = evaluate(x, F, R);
    eliminate_contact(x, R, 0.1 * tol);
    rnorm = evaluate(x, F, R);
    last_l2_current = best_l2 = last_l2;
    converged = rnorm <= tol;
    if (auto why = iterate(iteration + cfg.max_iterations)) return why;
    if (!converged) return StepRejection::kTouchDownUnconverged;
  }
  return StepRejection::kTouchDownRounds;
}

// A step in which some element deforms fast (neighbours moving apart or together by more than
// the snap limit, e.g. a cilium snapping through) is retried smaller; rigid motion is free.
bool ImplicitEuler::Impl::snaps() const {
  double move = 0;
  const auto& rs = m.springs.row_start();
  const auto& col = m.springs.col();
  for (int a = 0; a < m.node_count; ++a)
    for (int q = rs[a]; q < rs[a + 1]; ++q) {
      const int b = col[q];
      for (int d = 0; d < 3; ++d)
        move = std::max(move, std::abs((x[3 * a + d] - x_n[3 * a + d]) - (x[3 * b + d] - x_n[3 * b + d])));
    }
  return move > cfg.snap_limit && h > cfg.min_step * 2;
}

// Re-evaluates to commit the contact histories of the accepted state.
void ImplicitEuler::Impl::commit(State& s) {
  evaluate(x, F, R);
  // Backward Euler applies the end-of-step force over the whole step.
  if (double* J = floor_impulse(s); J && m.wall.enabled && work.wall.force.size() == s.x.size())
    for (size_t q = 0; q < s.x.size(); ++q) J[q] += (t1 - s.time) * work.wall.force[q];
  s.x = x;
  for (int q = 0; q < 3 * m.node_count; ++q) s.v[q] = velocity(q, x[q]);
  s.f = F;
  s.wall = work.wall;
  s.self = work.self;
  s.time = t1;
  s.step = step1;
}

// --- the step -----------------------------------------------------------------------------------

std::optional<StepRejection> ImplicitEuler::try_step(State& s, double h) {
  Impl& I = *impl_;
  I.begin_step(s, h);
  I.select_floor_set(s);
  I.predict();
  // An iterate outside the line search's guard (after a local contact solve, or a touch-down's
  // re-solve) may invert an element: the step is retried shorter, as for any other rejection.
  try {
    if (auto why = I.start_iterate()) return why;
    if (auto why = I.iterate(cfg_.max_iterations)) return why;
    if (!I.converged) {
      I.refresh = true;
      return StepRejection::kIterations;
    }
    if (auto why = I.settle_touch_down()) return why;
  } catch (const SimulationError&) {
    I.refresh = true;
    return StepRejection::kInverted;
  }
  if (I.iteration > cfg_.refresh_after) I.refresh = true;
  if (I.snaps()) return StepRejection::kSnapLimit;
  I.commit(s);
  return std::nullopt;
}

void ImplicitEuler::step(State& s) { advance_to(s, s.time + h_); }

void ImplicitEuler::advance_to(State& s, double t) {
  if (!s.forces_valid) setup(s);
  while (s.time < t - 1e-12 * std::max(1.0, std::abs(t))) {
    const double h = step_toward(t - s.time);  // at most h_ (1 + 1e-6): no sliver steps
    const auto t0 = std::chrono::steady_clock::now();
    const std::int64_t it0 = stats_.iterations;
    const std::optional<StepRejection> why = try_step(s, h);
    if (!why) {
      ++stats_.steps;
      if (h >= 0.5 * h_ && ++streak_ >= 3 && h_ < h_max_) {
        h_ = std::min(h_max_, 1.5 * h_);
        streak_ = 0;
      }
      continue;
    }
    ++stats_.rejected;
    ++stats_.rejected_by[static_cast<int>(*why)];
    stats_.rejected_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats_.rejected_iterations += stats_.iterations - it0;
    streak_ = 0;
    h_ = 0.5 * h;
    if (h_ < cfg_.min_step)
      throw SimulationError("implicit solver did not converge at t = " + std::to_string(s.time * units::kSPerTime) +
                            " s even with a step of " + short_seconds(h * units::kSPerTime) + " s (last try: " +
                            describe(*why) + "); try solver.method EXPLICIT or a smaller solver.time_step_s");
  }
}

}  // namespace metachron

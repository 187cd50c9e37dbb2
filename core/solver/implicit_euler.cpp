#include "core/solver/implicit_euler.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include "core/model/magnetic_load.h"
#include "core/solver/tangent_matrix.h"

namespace metachron {

struct ImplicitEuler::Impl {
  explicit Impl(const Model& m) : tm(m), ws(m) {}
  TangentMatrix tm;
  ForceWorkspace ws;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  bool analyzed = false, factor_valid = false;
  double factor_h = 0;
  bool refresh = true;  // refactorize at the next opportunity
  std::vector<double> x_n, v_n, x, v, F, R, dx, x_try, F_try, R_try, blocks;
  State work;  // contact histories of the trial states (restored from the step start each time)
  // Anderson mixing history: last iterates and their modified-Newton updates.
  static constexpr int kDepth = 6;
  Eigen::MatrixXd aa_dx, aa_df;  // differences of iterates and of updates, n3 x kDepth
  Eigen::VectorXd aa_x_prev, aa_f_prev;
  int aa_count = 0, aa_next = 0;
  double last_l2 = 0;                  // ||R||_2 of the last evaluation (line-search merit)
  double last_l2_current = 0;          // ||R||_2 at the current iterate
  std::vector<std::uint8_t> wall_set;  // floor contact set of the step
  std::vector<double> wall_cap;        // Coulomb cap of the step per node
  WallContactState wall_start;
  SelfContactState self_start;
};

ImplicitEuler::ImplicitEuler(const Model& model, ImplicitSettings settings)
    : model_(model), cfg_(settings), impl_(std::make_unique<Impl>(model)) {
  const double period = model.field.rate_rad_per_ms > 0 ? 2 * std::numbers::pi / model.field.rate_rad_per_ms : 0;
  h_max_ = cfg_.max_step > 0 ? cfg_.max_step : (period > 0 ? period / 400 : 10.0);
  if (model.output.frame_interval > 0) h_max_ = std::min(h_max_, model.output.frame_interval);
  if (model.solver.time_step > 0) h_max_ = model.solver.time_step;
  h_ = h_max_;
  const int n3 = 3 * model.node_count;
  for (auto* v : {&impl_->x_n, &impl_->v_n, &impl_->x, &impl_->v, &impl_->F, &impl_->R, &impl_->dx, &impl_->x_try,
                  &impl_->F_try, &impl_->R_try})
    v->assign(n3, 0.0);
  impl_->blocks.assign(9 * model.node_count, 0.0);
}

ImplicitEuler::~ImplicitEuler() = default;

void ImplicitEuler::setup(State& s) {
  ExplicitVerlet(model_).setup(s);  // forces at the start, contact state sized, histories kept
}

namespace {
double inf_norm_free(const std::vector<double>& r, const TangentMatrix& tm) {
  double m = 0;
  for (size_t q = 0; q < r.size(); ++q)
    if (!tm.fixed(static_cast<int>(q))) m = std::max(m, std::abs(r[q]));
  return m;
}
}  // namespace

// Replaces I.dx (= f_k = -J0^-1 R(x_k)) by the Anderson-mixed direction. Type-II Anderson with
// a small least-squares problem on the stored differences (regularised normal equations).
void ImplicitEuler::anderson_direction(Impl& I, bool restart) {
  const int n3 = static_cast<int>(I.dx.size());
  Eigen::Map<Eigen::VectorXd> f(I.dx.data(), n3);
  Eigen::Map<const Eigen::VectorXd> x(I.x.data(), n3);
  if (I.aa_dx.rows() != n3) {
    I.aa_dx.setZero(n3, Impl::kDepth);
    I.aa_df.setZero(n3, Impl::kDepth);
  }
  if (restart) I.aa_count = 0;
  if (I.aa_count > 0) {
    const int slot = I.aa_next;
    I.aa_dx.col(slot) = x - I.aa_x_prev;
    I.aa_df.col(slot) = f - I.aa_f_prev;
    I.aa_next = (I.aa_next + 1) % Impl::kDepth;
  }
  I.aa_x_prev = x;
  I.aa_f_prev = f;
  const int k = std::min(I.aa_count, Impl::kDepth);
  ++I.aa_count;
  if (k == 0) return;
  const Eigen::MatrixXd DF = I.aa_df.leftCols(k), DX = I.aa_dx.leftCols(k);
  Eigen::MatrixXd A = DF.transpose() * DF;
  A.diagonal().array() += 1e-12 * std::max(1e-300, A.diagonal().maxCoeff());
  const Eigen::VectorXd gamma = A.ldlt().solve(DF.transpose() * I.aa_f_prev);
  f = I.aa_f_prev - (DX + DF) * gamma;
}

bool ImplicitEuler::try_step(State& s, double h) {
  const Model& m = model_;
  Impl& I = *impl_;
  const int n = m.node_count, n3 = 3 * n;
  const double t1 = s.time + h;
  const std::int64_t step1 = s.step + 1;
  const double inv_h = 1.0 / h, inv_h2 = inv_h * inv_h;
  rounds_ = 0;
  I.x_n = s.x;
  I.v_n = s.v;
  I.wall_start = s.wall;
  I.self_start = s.self;

  // R(x) = M (x - x_n - h v_n)/h^2 - F(x, (x - x_n)/h, t1); F includes drag, contact, locks.
  auto evaluate = [&](const std::vector<double>& x, std::vector<double>& F, std::vector<double>& R) {
    for (int q = 0; q < n3; ++q) I.v[q] = (x[q] - I.x_n[q]) * inv_h;
    I.work.wall = I.wall_start;
    I.work.self = I.self_start;
    ForceInputs in{x.data(), I.v.data(), t1, step1, h, false, &I.work};
    if (m.wall.enabled) {
      in.wall_set = I.wall_set.data();
      in.wall_cap = I.wall_cap.data();
    }
    compute_forces(m, I.ws, in, F.data());
    for (int q = 0; q < n3; ++q)
      R[q] = I.tm.fixed(q) ? 0.0 : m.mass[q / 3] * (x[q] - I.x_n[q] - h * I.v_n[q]) * inv_h2 - F[q];
    double two = 0;
    for (int q = 0; q < n3; ++q) two += R[q] * R[q];
    I.last_l2 = std::sqrt(two);
    return inf_norm_free(R, I.tm);
  };

  // Contact tangent of each touching node: -dF_wall/dx by forward differences of the law with
  // the step-start history (v depends on x through 1/h).
  auto contact_blocks = [&]() {
    std::fill(I.blocks.begin(), I.blocks.end(), 0.0);
    if (!m.wall.enabled) return;
    for (int i = 0; i < n; ++i) {
      if (!I.work.wall.touching[i]) continue;
      const double eps = 1e-7;
      auto wf = [&](const double* xi, double* f) {
        double vi[3];
        for (int d = 0; d < 3; ++d) vi[d] = (xi[d] - I.x_n[3 * i + d]) * inv_h;
        contact::TangentialHistory hist = I.wall_start.history[i];
        wall_force_fixed_set(m.wall, xi[2], vi, m.mass[i], h, true, I.wall_cap[i], hist, f);
      };
      double x0[3] = {I.x[3 * i], I.x[3 * i + 1], I.x[3 * i + 2]}, f0[3];
      wf(x0, f0);
      for (int c = 0; c < 3; ++c) {
        double xp[3] = {x0[0], x0[1], x0[2]}, fp[3];
        xp[c] -= eps;  // toward the floor for z: stays in contact
        wf(xp, fp);
        for (int r = 0; r < 3; ++r) I.blocks[9 * i + 3 * r + c] = (fp[r] - f0[r]) / eps;  // -(dF/dx)
      }
      // LDL^T reads one triangle: use the symmetric part (the normal-tangential coupling through
      // the contact radius makes the exact block slightly unsymmetric).
      double* B = &I.blocks[9 * i];
      for (int r = 0; r < 3; ++r)
        for (int c = r + 1; c < 3; ++c) B[3 * r + c] = B[3 * c + r] = 0.5 * (B[3 * r + c] + B[3 * c + r]);
    }
  };

  // Floor contact set and caps of the step, from the step-start state: the explicit law's contact
  // test and Coulomb cap (contact.md §2.2 step 3) evaluated at x_n, v_n.
  auto add_to_set = [&](int i, const double* xi, const double* vi) {
    I.wall_set[i] = 1;
    contact::TangentialHistory hist = I.wall_start.history[i];
    contact::ContactForceParts parts;
    const double delta = std::max(m.wall.radius - std::abs(xi[2] - m.wall.height), 1e-14);
    const double nz[3] = {0, 0, 1};
    double f[3];
    contact::contact_force(m.wall.law, delta, m.wall.radius, m.mass[i], nz, vi, h, true, hist, f, &parts);
    I.wall_cap[i] = parts.critical_force;
  };
  if (m.wall.enabled) {
    I.wall_set.assign(n, 0);
    I.wall_cap.assign(n, 0.0);
    for (int i = 0; i < n; ++i) {
      const double delta = m.wall.radius - std::abs(I.x_n[3 * i + 2] - m.wall.height);
      const bool was = !s.wall.touching.empty() && s.wall.touching[i];
      if (contact::in_contact(m.wall.law, delta, m.wall.radius, was)) add_to_set(i, &I.x_n[3 * i], &I.v_n[3 * i]);
    }
  }
  // Predictor: the previous velocity carried over (clamped nodes stay).
  for (int q = 0; q < n3; ++q) I.x[q] = I.tm.fixed(q) ? I.x_n[q] : I.x_n[q] + h * I.v_n[q];
  double rnorm;
  try {
    rnorm = evaluate(I.x, I.F, I.R);
    I.last_l2_current = I.last_l2;
  } catch (const SimulationError&) {
    I.x = I.x_n;  // predictor inverted an element: start from the last state
    rnorm = evaluate(I.x, I.F, I.R);
    I.last_l2_current = I.last_l2;
  }
  // Force scale: external loads and contact of the step (for a relative residual).
  double fscale = 0;
  {
    const Vec3 B = field_vector(m.field, t1);
    const auto& q = m.magnetic.weight();
    for (int i = 0; i < n; ++i) {
      fscale = std::max(fscale, std::abs(q[i]) * norm(B));
      for (int d = 0; d < 3; ++d) fscale = std::max(fscale, std::abs(m.gravity_force[3 * i + d]));
      if (m.wall.enabled && !I.work.wall.force.empty())
        for (int d = 0; d < 3; ++d) fscale = std::max(fscale, std::abs(I.work.wall.force[3 * i + d]));
    }
    fscale = std::max(fscale, 1e-9);
  }
  const double tol = cfg_.residual_tol * fscale;
  const double mass_coeff = inv_h2 + (m.solver.drag_time > 0 ? inv_h / m.solver.drag_time : 0.0);
  int it = 0;
  bool converged = rnorm <= tol;
  // Newton iterations until converged; false = no progress possible (the step is retried).
  auto newton = [&](int max_it) -> bool {
    for (; !converged && it < max_it; ++it) {
      if (I.refresh || !I.factor_valid || I.factor_h != h) {
        contact_blocks();
        I.tm.assemble(m, I.x.data(), mass_coeff, I.blocks.data(), m.solver.threads);
        if (!I.analyzed) {
          I.ldlt.analyzePattern(I.tm.matrix());
          I.analyzed = true;
        }
        I.ldlt.factorize(I.tm.matrix());
        ++stats_.factorizations;
        I.factor_valid = I.ldlt.info() == Eigen::Success;
        I.factor_h = h;
        I.refresh = false;
        if (!I.factor_valid) return false;
      }
      Eigen::Map<const Eigen::VectorXd> Rv(I.R.data(), n3);
      Eigen::Map<Eigen::VectorXd> dxv(I.dx.data(), n3);
      dxv = -I.ldlt.solve(Rv);
      // Anderson acceleration of the modified-Newton fixed point x <- x - J0^-1 R(x): the
      // factorization is reused over many iterations and steps, and the mixing of the last
      // few updates recovers most of Newton's convergence rate without refactorizing.
      anderson_direction(I, it == 0);
      // Backtracking line search on ||R||_inf.
      double alpha = 1.0, rtry = INFINITY, l2try = INFINITY;
      const double l2 = I.last_l2_current;
      bool accepted = false;
      for (int ls = 0; ls < 8; ++ls, alpha *= 0.5) {
        for (int q = 0; q < n3; ++q) I.x_try[q] = I.x[q] + alpha * I.dx[q];
        try {
          rtry = evaluate(I.x_try, I.F_try, I.R_try);
        } catch (const SimulationError&) {
          rtry = INFINITY;
        }
        l2try = std::isfinite(rtry) ? I.last_l2 : INFINITY;
        if (l2try < (1 - 1e-4 * alpha) * l2) {
          accepted = true;
          break;
        }
      }
      ++stats_.iterations;
      if (!accepted) {
        I.aa_count = 0;  // drop the mixing history with the stale direction
        // No descent with this factorization: refresh it at the current iterate, or give up.
        if (I.factor_h == h && !I.refresh && it > 0) {
          I.refresh = true;
          continue;
        }
        I.refresh = true;
        return false;
      }
      double dxmax = 0;
      for (int q = 0; q < n3; ++q) dxmax = std::max(dxmax, std::abs(alpha * I.dx[q]));
      I.x.swap(I.x_try);
      I.F.swap(I.F_try);
      I.R.swap(I.R_try);
      rnorm = rtry;
      I.last_l2_current = l2try;
      converged = rnorm <= tol || dxmax <= cfg_.step_tol;
    }
    return true;
  };
  if (!newton(cfg_.max_iterations)) return false;
  if (!converged) {
    I.refresh = true;
    return false;
  }
  // Touch-down within the step: nodes that reached the floor join the set and the step is
  // solved again from here (the set only grows within a step; lift-off takes effect at the
  // next step, which starts from the overlap test).
  if (m.wall.enabled && rounds_ < 8) {
    bool grew = false;
    for (int i = 0; i < n; ++i) {
      if (I.wall_set[i]) continue;
      if (m.wall.radius - std::abs(I.x[3 * i + 2] - m.wall.height) > 0) {
        add_to_set(i, &I.x[3 * i], &I.v[3 * i]);
        grew = true;
      }
    }
    if (grew) {
      ++rounds_;
      I.refresh = true;
      rnorm = evaluate(I.x, I.F, I.R);
      I.last_l2_current = I.last_l2;
      converged = rnorm <= tol;
      if (!newton(it + cfg_.max_iterations) || !converged) return false;
    }
  }
  rounds_ = 0;
  if (it > cfg_.refresh_after) I.refresh = true;
  // A step in which some element deforms fast (neighbours moving apart or together by more than
  // the snap limit, e.g. a cilium snapping through) is retried smaller; rigid motion is free.
  double move = 0;
  {
    const auto& rs = m.springs.row_start();
    const auto& col = m.springs.col();
    for (int a = 0; a < n; ++a)
      for (int q = rs[a]; q < rs[a + 1]; ++q) {
        const int b = col[q];
        for (int d = 0; d < 3; ++d)
          move = std::max(move, std::abs((I.x[3 * a + d] - I.x_n[3 * a + d]) - (I.x[3 * b + d] - I.x_n[3 * b + d])));
      }
  }
  if (move > cfg_.snap_limit && h > cfg_.min_step * 2) return false;
  // Re-evaluate to commit the contact histories of the accepted state.
  evaluate(I.x, I.F, I.R);
  s.x = I.x;
  for (int q = 0; q < n3; ++q) s.v[q] = (I.x[q] - I.x_n[q]) * inv_h;
  s.f = I.F;
  s.wall = I.work.wall;
  s.self = I.work.self;
  s.time = t1;
  s.step = step1;
  return true;
}

void ImplicitEuler::step(State& s) { advance_to(s, s.time + h_); }

void ImplicitEuler::advance_to(State& s, double t) {
  if (!s.forces_valid) setup(s);
  while (s.time < t - 1e-12 * std::max(1.0, std::abs(t))) {
    const double h = std::min(h_, t - s.time);
    if (try_step(s, h)) {
      ++stats_.steps;
      if (h == h_ && ++streak_ >= 3 && h_ < h_max_) {
        h_ = std::min(h_max_, 1.5 * h_);
        streak_ = 0;
      }
      continue;
    }
    ++stats_.rejected;
    streak_ = 0;
    h_ = 0.5 * h;
    if (h_ < cfg_.min_step)
      throw SimulationError("implicit solver did not converge at t = " + std::to_string(s.time * 1e-3) +
                            " s even with a step of " + std::to_string(h * 1e-3) +
                            " s; try solver.method EXPLICIT or a smaller solver.time_step_s");
  }
}

}  // namespace metachron

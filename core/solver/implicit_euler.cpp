#include "core/solver/implicit_euler.h"

#include "core/util/bytes.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Dense>

#include "core/model/magnetic_load.h"
#include "core/solver/krylov.h"
#include "core/solver/tangent_factor.h"
#include "core/solver/tangent_matrix.h"
#include "core/util/threads.h"

namespace metachron {

struct ImplicitEuler::Impl {
  Impl(const Model& m, bool single) : tm(m), ws(m), factor(single, tm.dof_parts(m), m.solver.threads) {}
  TangentMatrix tm;
  ForceWorkspace ws;
  TangentFactor factor;
  double factor_h = 0;
  bool refresh = true;  // refactorize at the next opportunity
  // Assemble and factorize at the next step's start, as a fresh solver does (its local contact
  // solves read the lattice blocks of the last assembled tangent): checkpoints (checkpoint_sync).
  bool restart = false;
  std::vector<double> x_n, v_n, x, v, F, R, dx, x_try, F_try, R_try, blocks;
  State work;  // contact histories of the trial states (restored from the step start each time)
  GmresWorkspace krylov;  // Krylov basis of the inexact Newton solves
  Eigen::VectorXd rhs;     // -R of the current iterate
  double last_l2 = 0;                  // ||R||_2 of the last evaluation (line-search merit)
  double last_l2_current = 0;          // ||R||_2 at the current iterate
  std::vector<std::uint8_t> wall_set;  // floor contact set of the step
  std::vector<double> wall_cap;        // Coulomb cap of the step per node
  std::vector<double> wall_eps;        // smoothed-friction length of the step per node (mm)
  std::vector<int> set_nodes;          // nodes of the contact set (local solves)
  std::vector<double> r_local;         // residuals of the local solves' sweeps, 3N
  // Tip faces: the contact set split into groups connected through the lattice, each solved
  // together (dense Newton) by the local solves.
  std::vector<int> group_start, group_nodes, local_index, group_id;
  // Workspace of one group's dense solve; one per thread (the groups are solved in parallel).
  struct GroupWork {
    Eigen::MatrixXd a, j;  // lattice block of a group; its Newton matrix
    Eigen::VectorXd g, gt, step, y, yt, f, ft, f0, y0, dy;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  };
  std::vector<GroupWork> group_work;
  std::vector<int> dense_groups;  // groups solved densely in this call
  WallContactState wall_start;
  SelfContactState self_start;
};

ImplicitEuler::ImplicitEuler(const Model& model, ImplicitSettings settings)
    : model_(model),
      cfg_(settings),
      impl_(std::make_unique<Impl>(model, settings.single_precision_factor && settings.krylov_iterations > 0)) {
  const double period = model.field.rate_rad_per_ms > 0 ? 2 * std::numbers::pi / model.field.rate_rad_per_ms : 0;
  // 1.5 degrees of field per step: 50 ms at the decks' 12-s period (two steps per 0.1-s frame).
  // Against 1/400 the crawl moves by <= 0.02 mm/cycle (the step-sequence spread) and the tips
  // by <= 0.06 mm RMS at the 1.2-s period (docs/solvers.md).
  h_max_ = cfg_.max_step > 0 ? cfg_.max_step : (period > 0 ? period / 240 : 10.0);
  if (model.output.frame_interval > 0) h_max_ = std::min(h_max_, model.output.frame_interval);
  if (model.solver.time_step > 0) h_max_ = model.solver.time_step;
  h_ = h_max_;
  const int n3 = 3 * model.node_count;
  for (auto* v : {&impl_->x_n, &impl_->v_n, &impl_->x, &impl_->v, &impl_->F, &impl_->R, &impl_->dx, &impl_->x_try,
                  &impl_->F_try, &impl_->R_try})
    v->assign(n3, 0.0);
  impl_->blocks.assign(9 * model.node_count, 0.0);
  impl_->r_local.assign(n3, 0.0);
  impl_->local_index.assign(model.node_count, -1);
  impl_->group_id.assign(model.node_count, -1);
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
  ExplicitVerlet(model_).setup(s);  // forces at the start, contact state sized, histories kept
}

namespace {
// Adds the scope's wall time to a counter.
struct Clock {
  explicit Clock(double& sink) : sink_(sink), t0_(std::chrono::steady_clock::now()) {}
  ~Clock() { sink_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  double& sink_;
  std::chrono::steady_clock::time_point t0_;
};

double inf_norm_free(const std::vector<double>& r, const TangentMatrix& tm) {
  double m = 0;
  for (size_t q = 0; q < r.size(); ++q)
    if (!tm.fixed(static_cast<int>(q))) m = std::max(m, std::abs(r[q]));
  return m;
}
}  // namespace

bool ImplicitEuler::try_step(State& s, double h) {
  const Model& m = model_;
  Impl& I = *impl_;
  const int n = m.node_count, n3 = 3 * n;
  const double t1 = s.time + h;
  const std::int64_t step1 = s.step + 1;
  const double inv_h = 1.0 / h, inv_h2 = inv_h * inv_h;
  rounds_ = 0;
  auto reject = [&](int why) {
    ++stats_.rejected_by[why];
    return false;
  };
  I.x_n = s.x;
  I.v_n = s.v;
  I.wall_start = s.wall;
  I.self_start = s.self;

  // R(x) = M (x - x_n - h v_n)/h^2 - F(x, (x - x_n)/h, t1); F includes drag, contact, locks.
  auto evaluate = [&](const std::vector<double>& x, std::vector<double>& F, std::vector<double>& R) {
    const Clock tick(stats_.eval_seconds);
    ++stats_.evaluations;
    for (int q = 0; q < n3; ++q) I.v[q] = (x[q] - I.x_n[q]) * inv_h;
    I.work.wall = I.wall_start;
    // A pair list rebuilt for a trial position is kept for the rest of the step (it carries the
    // step-start histories, so the forces are those of a list rebuilt at every evaluation);
    // otherwise each evaluation of a step that moves more than half the skin rebuilds it again.
    if (m.self.enabled) update_pair_list(m.self, x.data(), n, I.self_start);
    I.work.self = I.self_start;
    ForceInputs in{x.data(), I.v.data(), t1, step1, h, false, &I.work};
    if (m.wall.enabled) {
      in.wall_set = I.wall_set.data();
      in.wall_cap = I.wall_cap.data();
      in.wall_eps = I.wall_eps.data();
    }
    compute_forces(m, I.ws, in, F.data());
    for (int q = 0; q < n3; ++q)
      R[q] = I.tm.fixed(q) ? 0.0 : m.mass[q / 3] * (x[q] - I.x_n[q] - h * I.v_n[q]) * inv_h2 - F[q];
    double two = 0;
    for (int q = 0; q < n3; ++q) two += R[q] * R[q];
    I.last_l2 = std::sqrt(two);
    return inf_norm_free(R, I.tm);
  };

  // Floor force on node i at position y with the step's set, cap and step-start history.
  auto node_wall_force = [&](int i, const double* y, double* f) {
    double vi[3];
    for (int d = 0; d < 3; ++d) vi[d] = (y[d] - I.x_n[3 * i + d]) * inv_h;
    contact::TangentialHistory hist = I.wall_start.history[i];
    wall_force_smoothed(m.wall, y[2], vi, m.mass[i], h, I.wall_set[i] != 0, I.wall_cap[i], I.wall_eps[i], hist, f);
  };
  // -dF_wall/dy of node i at y by forward differences (z toward the floor: stays in contact).
  auto node_wall_tangent = [&](int i, const double* y, const double* f0, double* B) {
    const double eps = 1e-9;
    for (int c = 0; c < 3; ++c) {
      double yp[3] = {y[0], y[1], y[2]}, fp[3];
      yp[c] -= eps;
      node_wall_force(i, yp, fp);
      for (int r = 0; r < 3; ++r) B[3 * r + c] = (fp[r] - f0[r]) / eps;
    }
  };
  // Contact blocks of the global tangent: each set node's law tangent by finite differences.
  auto contact_blocks = [&]() {
    std::fill(I.blocks.begin(), I.blocks.end(), 0.0);
    if (!m.wall.enabled) return;
    for (int i = 0; i < n; ++i) {
      if (!I.wall_set[i]) continue;
      double f0[3], *B = &I.blocks[9 * i];
      node_wall_force(i, &I.x[3 * i], f0);
      node_wall_tangent(i, &I.x[3 * i], f0, B);
      // The normal-tangential coupling (the tangential spring k_T a grows with the overlap) is
      // one-sided and large right after touch-down (dF_t/dz = F_t/(2 delta)); its symmetric
      // part would misdirect the step, so it is left out: the local normal solves take care
      // of z, the global step of the rest.
      B[2] = B[5] = B[6] = B[7] = 0;
      B[1] = B[3] = 0.5 * (B[1] + B[3]);
    }
  };
  // Nonlinear elimination of the contact nodes' equations. The floor's normal law is stiff and
  // non-smooth (the DMT jump, Hertz stiffness vanishing at zero overlap) and the friction turns
  // from a stiff spring into a constant force within eps: a global Newton step cannot follow
  // either (it creeps with tiny line-search steps). After each global update the contact set
  // solves its own equations with the other nodes held: the lattice enters through its
  // assembled blocks A (current tangent), the law exactly,
  //   g(y) = R(y0) + A (y - y0) - (F_wall(y) - F_wall(y0)).
  // Set nodes that share an element are coupled stiffly (a tip face's nodes are 0.1-0.2 mm
  // apart): node-wise Gauss-Seidel sweeps reduce g by only 10-20 % per sweep there and leave
  // the face's residual (mostly tangential) to the global iterations. So the set is split into
  // groups connected through the lattice (one per tip face on the crawler), and each group of
  // up to kDenseGroup nodes solves its 3k equations together, by Newton with a dense LU and
  // backtracking on ||g||; larger groups (a substrate lying on the floor) use the sweeps.
  // Non-contact nodes of a group (its halo, below) have no floor force in g.
  // The caller re-evaluates R afterwards.
  constexpr int kDenseGroup = 96;
  // Each group also takes the two node layers above its contact nodes (held by the lattice only):
  // the face's local solve otherwise pushes its mismatch into the layer just above, where the
  // global iterations then find most of the residual (12 % fewer Newton iterations on a stretch
  // of the 12-s cycle, 5 % less wall time over the cycle; three layers cost more than they save).
  // A layer is only added while the group stays within kHaloGroup nodes (a tip face of the
  // decks' crawler: 11 + 11 + 11).
  constexpr int kHaloLayers = 2, kHaloGroup = 40;
  auto build_groups = [&]() {
    I.group_start.clear();
    I.group_nodes.clear();
    for (int i = 0; i < n; ++i) I.local_index[i] = I.wall_set[i] ? -2 : -1;  // -2: not yet grouped
    std::fill(I.group_id.begin(), I.group_id.end(), -1);
    for (int seed = 0; seed < n; ++seed) {
      if (I.local_index[seed] != -2) continue;
      const int first = static_cast<int>(I.group_nodes.size());
      I.group_start.push_back(first);
      I.group_nodes.push_back(seed);
      I.local_index[seed] = 0;
      for (int k = first; k < static_cast<int>(I.group_nodes.size()); ++k)
        for (const int* j = I.tm.neighbours_begin(I.group_nodes[k]); j != I.tm.neighbours_end(I.group_nodes[k]); ++j)
          if (I.local_index[*j] == -2) {
            I.local_index[*j] = static_cast<int>(I.group_nodes.size()) - first;
            I.group_nodes.push_back(*j);
          }
      for (int layer = 0, begin = first; layer < kHaloLayers; ++layer) {
        const int end = static_cast<int>(I.group_nodes.size());
        for (int k = begin; k < end; ++k)
          for (const int* j = I.tm.neighbours_begin(I.group_nodes[k]); j != I.tm.neighbours_end(I.group_nodes[k]); ++j)
            if (I.local_index[*j] == -1) {
              I.local_index[*j] = static_cast<int>(I.group_nodes.size()) - first;
              I.group_nodes.push_back(*j);
            }
        if (static_cast<int>(I.group_nodes.size()) - first > kHaloGroup) {  // dense cost ~ size^3: undo
          for (int k = end; k < static_cast<int>(I.group_nodes.size()); ++k) I.local_index[I.group_nodes[k]] = -1;
          I.group_nodes.resize(end);
          break;
        }
        begin = end;
      }
      const int gid = static_cast<int>(I.group_start.size()) - 1;
      for (int k = first; k < static_cast<int>(I.group_nodes.size()); ++k) I.group_id[I.group_nodes[k]] = gid;
    }
    I.group_start.push_back(static_cast<int>(I.group_nodes.size()));
  };
  // Groups share no node (a halo node joins the first group that reaches it) and a group's
  // solve reads and writes only its own nodes, so the groups are solved in parallel with the
  // same result for any thread count.
  auto group_solve = [&](const int* nodes, int k, std::vector<double>& x, const std::vector<double>& R, double ltol,
                         Impl::GroupWork& W) {
    const int d = 3 * k;
    Eigen::MatrixXd& A = W.a;
    A.setZero(d, d);
    double C[9];
    for (int a = 0; a < k; ++a)
      for (const int* j = I.tm.neighbours_begin(nodes[a]); j != I.tm.neighbours_end(nodes[a]); ++j) {
        const int b = I.local_index[*j];
        if (b < 0 || I.group_id[*j] != I.group_id[nodes[0]]) continue;
        I.tm.block(nodes[a], *j, C);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) A(3 * a + r, 3 * b + c) = C[3 * r + c];
      }
    for (int a = 0; a < k; ++a)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) A(3 * a + r, 3 * a + c) -= I.blocks[9 * nodes[a] + 3 * r + c];  // lattice + mass
    auto is_free = [&](int q) { return !I.tm.fixed(3 * nodes[q / 3] + q % 3); };
    Eigen::VectorXd &y0 = W.y0, &y = W.y, &yt = W.yt, &f0 = W.f0, &f = W.f, &ft = W.ft, &g = W.g, &gt = W.gt,
                    &step = W.step, &dy = W.dy;
    y0.resize(d), y.resize(d), yt.resize(d), f0.resize(d), f.resize(d), ft.resize(d), g.resize(d), gt.resize(d);
    dy.resize(d);
    for (int a = 0; a < k; ++a)
      for (int c = 0; c < 3; ++c) y0[3 * a + c] = x[3 * nodes[a] + c];
    for (int a = 0; a < k; ++a) node_wall_force(nodes[a], &y0[3 * a], &f0[3 * a]);
    auto residual = [&](const Eigen::VectorXd& yy, Eigen::VectorXd& gg, Eigen::VectorXd& ff) {
      for (int a = 0; a < k; ++a) node_wall_force(nodes[a], &yy[3 * a], &ff[3 * a]);
      dy = yy - y0;
      gg.noalias() = A * dy;
      for (int q = 0; q < d; ++q) gg[q] = is_free(q) ? gg[q] + R[3 * nodes[q / 3] + q % 3] - (ff[q] - f0[q]) : 0.0;
    };
    y = y0;
    residual(y, g, f);
    for (int it = 0; it < 40 && g.lpNorm<Eigen::Infinity>() > 0.1 * ltol; ++it) {
      Eigen::MatrixXd& J = W.j;
      J = A;
      for (int a = 0; a < k; ++a) {
        double B[9];
        node_wall_tangent(nodes[a], &y[3 * a], &f[3 * a], B);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) J(3 * a + r, 3 * a + c) += B[3 * r + c];
      }
      for (int q = 0; q < d; ++q)
        if (!is_free(q)) J.row(q).setZero(), J.col(q).setZero(), J(q, q) = 1;
      W.lu.compute(J);
      step.noalias() = -W.lu.solve(g);
      const double g2 = g.norm();
      bool ok = false;
      double alpha = 1;
      for (int ls = 0; ls < 30 && !ok; ++ls, alpha *= 0.5) {
        yt = y + alpha * step;
        residual(yt, gt, ft);
        ok = gt.norm() < (1 - 1e-4 * alpha) * g2;
      }
      if (!ok) break;
      y.swap(yt), g.swap(gt), f.swap(ft);
    }
    for (int a = 0; a < k; ++a)
      for (int c = 0; c < 3; ++c) x[3 * nodes[a] + c] = y[3 * a + c];
  };
  auto local_contact_solve = [&](std::vector<double>& x, const std::vector<double>& R, double ltol) {
    build_groups();
    const Clock tick(stats_.local_seconds);
    std::vector<int>& set = I.set_nodes;
    set.clear();
    I.dense_groups.clear();
    for (std::size_t gi = 0; gi + 1 < I.group_start.size(); ++gi) {
      const int k = I.group_start[gi + 1] - I.group_start[gi];
      const int* nodes = &I.group_nodes[I.group_start[gi]];
      if (k <= kDenseGroup) I.dense_groups.push_back(static_cast<int>(gi));
      else
        for (int a = 0; a < k; ++a)
          if (I.wall_set[nodes[a]]) set.push_back(nodes[a]);
    }
    const int threads = std::max(1, m.solver.threads);
    if (static_cast<int>(I.group_work.size()) < threads) I.group_work.resize(threads);
    const int groups = static_cast<int>(I.dense_groups.size());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (threads > 1 && groups > 1)
    for (int q = 0; q < groups; ++q) {
      const int gi = I.dense_groups[q];
      group_solve(&I.group_nodes[I.group_start[gi]], I.group_start[gi + 1] - I.group_start[gi], x, R, ltol,
                  I.group_work[this_thread_slot().index]);
    }
    // Nonlinear block Gauss-Seidel over the large groups: a node's update changes its set
    // neighbours' residuals through the lattice's off-diagonal blocks.
    for (int i : set)
      for (int d = 0; d < 3; ++d) I.r_local[3 * i + d] = R[3 * i + d];
    auto n2 = [](const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
    for (int sweep = 0; sweep < 8; ++sweep) {
      double worst = 0;
      for (int i : set) {
        double* Ri = &I.r_local[3 * i];
        bool free[3];
        double largest = 0;
        for (int d = 0; d < 3; ++d) {
          free[d] = !I.tm.fixed(3 * i + d);
          if (free[d]) largest = std::max(largest, std::abs(Ri[d]));
        }
        worst = std::max(worst, largest);
        if (largest <= ltol) continue;
        double A[9];
        I.tm.diagonal_block(i, A);
        for (int k = 0; k < 9; ++k) A[k] -= I.blocks[9 * i + k];  // lattice + mass part only
        const double y0[3] = {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
        const double r0[3] = {Ri[0], Ri[1], Ri[2]};
        double f0[3];
        node_wall_force(i, y0, f0);
        auto residual = [&](const double* y, double* g, double* f) {
          node_wall_force(i, y, f);
          for (int r = 0; r < 3; ++r) {
            g[r] = 0;
            if (!free[r]) continue;
            g[r] = r0[r] - (f[r] - f0[r]);
            for (int c = 0; c < 3; ++c) g[r] += A[3 * r + c] * (y[c] - y0[c]);
          }
        };
        double y[3] = {y0[0], y0[1], y0[2]}, g[3], f[3];
        residual(y, g, f);
        for (int it = 0; it < 40 && std::max({std::abs(g[0]), std::abs(g[1]), std::abs(g[2])}) > 0.1 * ltol; ++it) {
          double B[9];
          node_wall_tangent(i, y, f, B);
          Eigen::Matrix3d J;
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) J(r, c) = free[r] && free[c] ? A[3 * r + c] + B[3 * r + c] : (r == c ? 1.0 : 0.0);
          const Eigen::Vector3d step = -J.fullPivLu().solve(Eigen::Vector3d(g[0], g[1], g[2]));
          const double g2 = n2(g);
          double alpha = 1, yt[3], gt[3], ft[3];
          bool ok = false;
          for (int ls = 0; ls < 30 && !ok; ++ls, alpha *= 0.5) {
            for (int k = 0; k < 3; ++k) yt[k] = y[k] + (free[k] ? alpha * step[k] : 0.0);
            residual(yt, gt, ft);
            ok = n2(gt) < (1 - 1e-4 * alpha) * g2;
          }
          if (!ok) break;
          for (int k = 0; k < 3; ++k) y[k] = yt[k], g[k] = gt[k], f[k] = ft[k];
        }
        const double dy[3] = {y[0] - y0[0], y[1] - y0[1], y[2] - y0[2]};
        for (int d = 0; d < 3; ++d) x[3 * i + d] = y[d], Ri[d] = g[d];
        for (const int* j = I.tm.neighbours_begin(i); j != I.tm.neighbours_end(i); ++j) {
          if (*j == i || !I.wall_set[*j]) continue;
          double C[9];
          I.tm.block(*j, i, C);
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) I.r_local[3 * *j + r] += C[3 * r + c] * dy[c];
        }
      }
      if (worst <= ltol) break;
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
    // Smoothed friction: the stick travel is at least cfg_.stick_displacement and never shorter
    // than the law's own (cap over its stick stiffness at the step-start overlap).
    const double k = m.wall.law.models.tangential == contact::TangentialModel::kLinearHistory
                         ? m.wall.law.k_t
                         : m.wall.law.k_t * std::sqrt(m.wall.radius * std::max(delta, 1e-6));
    I.wall_eps[i] = std::max(cfg_.stick_displacement, k > 0 ? parts.critical_force / k : 0.0);
  };
  if (m.wall.enabled) {
    I.wall_set.assign(n, 0);
    I.wall_cap.assign(n, 0.0);
    I.wall_eps.assign(n, cfg_.stick_displacement);
    for (int i = 0; i < n; ++i) {
      const double delta = m.wall.radius - std::abs(I.x_n[3 * i + 2] - m.wall.height);
      const bool was = !s.wall.touching.empty() && s.wall.touching[i];
      if (contact::in_contact(m.wall.law, delta, m.wall.radius, was)) add_to_set(i, &I.x_n[3 * i], &I.v_n[3 * i]);
    }
  }
  // Predictor: the previous velocity carried over (clamped nodes stay).
  // With the floor the predictor is the last state: extrapolating the velocity drives contact
  // nodes through the floor and across the friction's stick zone, and in the drag-dominated
  // regime (1 ms relaxation against steps of milliseconds) x_n is nearly as close anyway.
  const bool extrapolate = !m.wall.enabled;
  for (int q = 0; q < n3; ++q) I.x[q] = I.tm.fixed(q) || !extrapolate ? I.x_n[q] : I.x_n[q] + h * I.v_n[q];
  const double mass_coeff = inv_h2 + (m.solver.drag_time > 0 ? inv_h / m.solver.drag_time : 0.0);
  // Assembles and factorizes the tangent at the current iterate; false if not positive definite.
  auto factor = [&]() -> bool {
    const Clock tick(stats_.factor_seconds);
    contact_blocks();
    {
      const Clock tick2(stats_.assemble_seconds);
      I.tm.assemble(m, I.x.data(), mass_coeff, I.blocks.data(), m.solver.threads);
    }
    const bool ok = I.factor.factorize(I.tm.matrix());
    ++stats_.factorizations;
    I.factor_h = h;
    I.refresh = false;
    return ok;
  };
  const bool wall = m.wall.enabled;
  double rnorm;
  try {
    rnorm = evaluate(I.x, I.F, I.R);
  } catch (const SimulationError&) {
    I.x = I.x_n;  // predictor inverted an element: start from the last state
    rnorm = evaluate(I.x, I.F, I.R);
  }
  // Force scale: external loads and contact of the step (for a relative residual).
  // Tiny steps: the inertial term M (x - x_n)/h^2 carries a rounding error of ~eps |x| m/h^2,
  // below which no iteration can go; the tolerance never asks for less than 100 times that.
  double x_max = 0, m_max = 0;
  for (int q = 0; q < n3; ++q) x_max = std::max(x_max, std::abs(I.x_n[q]));
  for (int i = 0; i < n; ++i) m_max = std::max(m_max, m.mass[i]);
  const double rounding = 100 * std::numeric_limits<double>::epsilon() * x_max * m_max * inv_h2;
  auto force_scale = [&]() {
    double fs = rounding / cfg_.residual_tol;
    const Vec3 B = field_vector(m.field, t1);
    const auto& q = m.magnetic.weight();
    for (int i = 0; i < n; ++i) {
      fs = std::max(fs, std::abs(q[i]) * norm(B));
      for (int d = 0; d < 3; ++d) fs = std::max(fs, std::abs(m.gravity_force[3 * i + d]));
      if (wall && I.wall_set[i])
        for (int d = 0; d < 3; ++d) fs = std::max(fs, std::abs(I.work.wall.force[3 * i + d]));
    }
    return std::max(fs, 1e-9);
  };
  double tol = cfg_.residual_tol * force_scale();
  if (wall) {
    // The local solves read the lattice blocks of an assembled tangent.
    if ((!I.factor.analysed() || I.restart) && !factor()) return reject(1);
    I.restart = false;
    local_contact_solve(I.x, I.R, 0.1 * tol);
    rnorm = evaluate(I.x, I.F, I.R);
    tol = cfg_.residual_tol * force_scale();
  }
  I.last_l2_current = I.last_l2;
  int it = 0;
  bool converged = rnorm <= tol;
  // Newton iterations until converged; false = no progress possible (the step is retried).
  int growth_left = cfg_.growth_accepts;  // full steps that may raise ||R|| in this step
  auto newton = [&](int max_it) -> bool {
    for (; !converged && it < max_it; ++it) {
      bool fresh = false;
      // A factorization made for another step size still preconditions GMRES well (only the
      // mass term differs) unless the sizes are far apart; without GMRES it must match.
      const bool other_h = cfg_.krylov_iterations > 0 ? !(h > 0.5 * I.factor_h && h < 2 * I.factor_h) : I.factor_h != h;
      if (I.refresh || !I.factor.valid() || other_h) {
        if (!factor()) return reject(1);
        fresh = true;
      }
      Eigen::Map<const Eigen::VectorXd> Rv(I.R.data(), n3);
      Eigen::Map<Eigen::VectorXd> dxv(I.dx.data(), n3);
      {
        const Clock tick(stats_.solve_seconds);
        I.factor.solve(Rv, I.rhs);
        dxv = -I.rhs;
      }
      // Inexact Newton: with a factorization from an earlier iterate or step, the Newton system
      // of the current tangent is solved by GMRES preconditioned with it (krylov.h). Too many
      // Krylov vectors mean the factorization is too stale: it is refreshed next iteration.
      if (!fresh && cfg_.krylov_iterations > 0) {
        {
          const Clock tick(stats_.assemble_seconds);
          contact_blocks();
          I.tm.assemble(m, I.x.data(), mass_coeff, I.blocks.data(), m.solver.threads);
        }
        const Clock tick(stats_.solve_seconds);
        I.rhs = -Rv;
        auto apply = [&](const auto& v, Eigen::VectorXd& out) {
          out.resize(n3);
          I.tm.multiply(v.data(), out.data(), m.solver.threads);
        };
        const GmresResult g = gmres(apply,
                                    [&](const auto& v, Eigen::VectorXd& out) { I.factor.solve(v, out); }, I.rhs,
                                    dxv, cfg_.krylov_tol, cfg_.krylov_iterations, I.krylov);
        stats_.krylov_iterations += g.iterations;
        if (!g.converged) I.refresh = true;
      }
      // Line search on ||R||_2. The first trial is the full step, which is kept even when it
      // raises ||R|| by up to cfg_.growth_factor, a few times per step: near a stick-slip
      // transition the residual's curvature (the volume term after the tips slide) makes
      // Armijo backtracking creep with steps of 1/8-1/16 for many iterations, while the full
      // Newton step lands next to the solution.
      double alpha = 1.0, rtry = INFINITY, l2try = INFINITY;
      const double l2 = I.last_l2_current;
      bool accepted = false;
      for (int ls = 0; ls < 8; ++ls, alpha *= 0.5) {
        for (int q = 0; q < n3; ++q) I.x_try[q] = I.x[q] + alpha * I.dx[q];
        try {
          rtry = evaluate(I.x_try, I.F_try, I.R_try);
          if (wall) {
            local_contact_solve(I.x_try, I.R_try, 0.1 * tol);
            rtry = evaluate(I.x_try, I.F_try, I.R_try);
          }
        } catch (const SimulationError&) {
          rtry = INFINITY;
        }
        l2try = std::isfinite(rtry) ? I.last_l2 : INFINITY;
        if (ls == 0 && growth_left > 0 && l2try < cfg_.growth_factor * l2 && l2try >= l2) {
          --growth_left;
          accepted = true;
          break;
        }
        if (l2try < (1 - 1e-4 * alpha) * l2) {
          accepted = true;
          break;
        }
      }
      ++stats_.iterations;
      if (!accepted) {
        // No descent with this factorization: refresh it at the current iterate, or give up.
        if (!fresh) {
          I.refresh = true;
          continue;
        }
        I.refresh = true;
        return reject(2);
      }
      double dxmax = 0;
      for (int q = 0; q < n3; ++q) dxmax = std::max(dxmax, std::abs(I.x_try[q] - I.x[q]));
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
    return reject(3);
  }
  // Touch-down within the step: nodes that reached the floor join the set and the step is
  // solved again from the current iterate (the set only grows within a step; lift-off takes
  // effect at the next step, which starts from the overlap test).
  if (wall) {
    bool settled = false;
    for (; rounds_ < 16 && !settled; ++rounds_) {
      int changed = 0;
      for (int i = 0; i < n; ++i) {
        if (!I.wall_set[i]) {
          if (m.wall.radius - std::abs(I.x[3 * i + 2] - m.wall.height) > 0) {
            // The cap of a node that touches down within the step: the law's at first touch
            // (overlap 0+, at rest), as the explicit scheme's first contact step sees it.
            const double zero[3] = {0, 0, 0};
            const double at_touch[3] = {I.x[3 * i], I.x[3 * i + 1], m.wall.height + m.wall.radius};
            add_to_set(i, at_touch, zero);
            ++changed;
          }
        }
      }
      if (changed == 0) {
        settled = true;
        break;
      }
      I.refresh = true;
      rnorm = evaluate(I.x, I.F, I.R);
      local_contact_solve(I.x, I.R, 0.1 * tol);
      rnorm = evaluate(I.x, I.F, I.R);
      I.last_l2_current = I.last_l2;
      converged = rnorm <= tol;
      if (!newton(it + cfg_.max_iterations)) return false;
      if (!converged) return reject(4);
    }
    if (!settled) return reject(5);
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
  if (move > cfg_.snap_limit && h > cfg_.min_step * 2) return reject(6);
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
    const double h = step_toward(t - s.time);  // at most h_ (1 + 1e-6): no sliver steps
    const auto t0 = std::chrono::steady_clock::now();
    const std::int64_t it0 = stats_.iterations;
    if (try_step(s, h)) {
      ++stats_.steps;
      if (h >= 0.5 * h_ && ++streak_ >= 3 && h_ < h_max_) {
        h_ = std::min(h_max_, 1.5 * h_);
        streak_ = 0;
      }
      continue;
    }
    ++stats_.rejected;
    stats_.rejected_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stats_.rejected_iterations += stats_.iterations - it0;
    streak_ = 0;
    h_ = 0.5 * h;
    if (h_ < cfg_.min_step)
      throw SimulationError("implicit solver did not converge at t = " + std::to_string(s.time * 1e-3) +
                            " s even with a step of " + std::to_string(h * 1e-3) +
                            " s; try solver.method EXPLICIT or a smaller solver.time_step_s");
  }
}

}  // namespace metachron

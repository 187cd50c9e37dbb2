// Contact stages of the implicit step (implicit_context.h): the floor's contact set with its
// lagged Coulomb caps, the floor law's tangent blocks, the nonlinear elimination of the set's
// equations, and node-node contact in the Newton system. docs/solvers.md, "Floor contact in
// the implicit solver", gives the reasons for each.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/solver/implicit_context.h"
#include "core/util/threads.h"

namespace metachron {

// The explicit law's contact test and Coulomb cap (docs/contact.md §3.5, §4.2) at (xi, vi).
void ImplicitEuler::Impl::add_to_set(int i, const double* xi, const double* vi) {
  wall_set[i] = 1;
  contact::TangentialHistory hist = wall_start.history[i];
  contact::ContactForceParts parts;
  const double delta = set_overlap(m.wall, xi[2]);
  const double nz[3] = {0, 0, 1};
  double f[3];
  contact::contact_force(m.wall.law, delta, m.wall.radius, m.mass[i], nz, vi, h, true, hist, f, &parts);
  wall_cap[i] = parts.critical_force;
  // Smoothed friction: the stick travel is at least cfg.stick_displacement and never shorter
  // than the law's own (cap over its stick stiffness at the step-start overlap).
  const double k = contact::stick_stiffness(m.wall.law, std::sqrt(m.wall.radius * std::max(delta, 1e-6)));
  wall_eps[i] = std::max(cfg.stick_displacement, k > 0 ? parts.critical_force / k : 0.0);
}

// Contact set and caps of the step from the step-start state (x_n, v_n).
void ImplicitEuler::Impl::select_floor_set(const State& s) {
  if (!m.wall.enabled) return;
  const int n = m.node_count;
  wall_set.assign(n, 0);
  wall_cap.assign(n, 0.0);
  wall_eps.assign(n, cfg.stick_displacement);
  for (int i = 0; i < n; ++i) {
    const double delta = floor_overlap(m.wall, x_n[3 * i + 2]);
    const bool was = !s.wall.touching.empty() && s.wall.touching[i];
    if (contact::in_contact(m.wall.law, delta, m.wall.radius, was)) add_to_set(i, &x_n[3 * i], &v_n[3 * i]);
  }
}

// Nodes outside the set that overlap the floor at the current iterate join it, with the cap
// at first touch (overlap 0+, at rest), as the explicit scheme's first contact step sees it.
int ImplicitEuler::Impl::touch_down() {
  int joined = 0;
  // The cohesive zone's nodes join where its adhesion starts (a gap of delta_c), with the cap
  // where they are; the decks' laws' at first touch.
  const double reach = contact::contact_reach(m.wall.law);
  for (int i = 0; i < m.node_count; ++i) {
    if (wall_set[i] || floor_overlap(m.wall, x[3 * i + 2]) <= -reach) continue;
    const double zero[3] = {0, 0, 0};
    const double at_touch[3] = {x[3 * i], x[3 * i + 1], reach > 0 ? x[3 * i + 2] : m.wall.height + m.wall.radius};
    add_to_set(i, at_touch, zero);
    ++joined;
  }
  return joined;
}

// Floor force on node i at position y with the step's set, cap and step-start history.
void ImplicitEuler::Impl::node_wall_force(int i, const double* y, double* f) const {
  double vi[3];
  for (int d = 0; d < 3; ++d) vi[d] = velocity(3 * i + d, y[d]);
  contact::TangentialHistory hist = wall_start.history[i];
  wall_force_smoothed(m.wall, y[2], vi, m.mass[i], h, wall_set[i] != 0, wall_cap[i], wall_eps[i], hist, f);
}

// -dF_wall/dy of node i at y by forward differences (z toward the floor: stays in contact).
void ImplicitEuler::Impl::node_wall_tangent(int i, const double* y, const double* f0, double* B) const {
  const double eps = 1e-9;
  for (int c = 0; c < 3; ++c) {
    double yp[3] = {y[0], y[1], y[2]}, fp[3];
    yp[c] -= eps;
    node_wall_force(i, yp, fp);
    for (int r = 0; r < 3; ++r) B[3 * r + c] = (fp[r] - f0[r]) / eps;
  }
}

// Node-node contact blocks at the current iterate, by finite differences of the pair law with
// the step-start history and touching state, as evaluate() sees each pair. Without them a
// touching pair's force (as large as the lattice's forces once cilia press on each other) is
// a fixed-point iteration inside Newton, which converges only for steps of ~0.02 ms.
void ImplicitEuler::Impl::pair_tangents() {
  pair_blocks.clear();
  if (!m.self.enabled) return;
  const double eps = 1e-9;
  for (const ContactPair& p : self_start.pairs) {
    contact::TangentialHistory hist = p.history;
    double f0[3];
    if (!pair_contact_force(m.self, p.i, p.j, x.data(), v.data(), m.mass.data(), h, false, p.touching != 0, hist, f0,
                            pair_law()))
      continue;
    Eigen::Matrix3d K;
    for (int c = 0; c < 3; ++c) {
      const int q = 3 * p.i + c;
      const double keep_x = x[q], keep_v = v[q];
      x[q] += eps;
      v[q] = velocity(q, x[q]);
      hist = p.history;
      double f1[3];
      pair_contact_force(m.self, p.i, p.j, x.data(), v.data(), m.mass.data(), h, false, p.touching != 0, hist, f1,
                         pair_law());
      x[q] = keep_x;
      v[q] = keep_v;
      for (int r = 0; r < 3; ++r) K(r, c) = -(f1[r] - f0[r]) / eps;
    }
    // The law's tangent is not symmetric in slip and its geometric part (the normal turning
    // with the pair) is indefinite: the factorization needs a positive semi-definite block.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (K + K.transpose()));
    const Eigen::Matrix3d psd =
        eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() * eig.eigenvectors().transpose();
    PairBlock b{p.i, p.j, {}};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) b.k[3 * r + c] = psd(r, c);
    pair_blocks.push_back(b);
  }
}

void ImplicitEuler::Impl::add_pair_coupling(const double* vin, double* out) const {
  for (const PairBlock& b : pair_blocks)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        const int ir = 3 * b.i + r, jr = 3 * b.j + r, ic = 3 * b.i + c, jc = 3 * b.j + c;
        if (!tm.fixed(ir) && !tm.fixed(jc)) out[ir] -= b.k[3 * r + c] * vin[jc];
        if (!tm.fixed(jr) && !tm.fixed(ic)) out[jr] -= b.k[3 * r + c] * vin[ic];
      }
}

// The contact parts of the tangent at the current iterate x: the floor law's blocks of the set
// nodes (`blocks`, read by the local solves) and, with the pairs' diagonal parts added,
// `tangent_blocks` for the assembly.
void ImplicitEuler::Impl::contact_blocks() {
  const int n = m.node_count;
  std::fill(blocks.begin(), blocks.end(), 0.0);
  std::fill(tangent_blocks.begin(), tangent_blocks.end(), 0.0);
  for (int q = 0; q < 3 * n; ++q) v[q] = velocity(q, x[q]);  // the pair law reads v at x
  pair_tangents();
  for (const PairBlock& b : pair_blocks)
    for (int k = 0; k < 9; ++k) {
      tangent_blocks[9 * b.i + k] += b.k[k];
      tangent_blocks[9 * b.j + k] += b.k[k];
    }
  if (!m.wall.enabled) return;
  for (int i = 0; i < n; ++i) {
    if (!wall_set[i]) continue;
    double f0[3], *B = &blocks[9 * i];
    node_wall_force(i, &x[3 * i], f0);
    node_wall_tangent(i, &x[3 * i], f0, B);
    // The normal-tangential coupling (the tangential spring k_T a grows with the overlap) is
    // one-sided and large right after touch-down (dF_t/dz = F_t/(2 delta)); its symmetric part
    // would misdirect the step, so it is left out: the local normal solves take care of z, the
    // global step of the rest.
    B[2] = B[5] = B[6] = B[7] = 0;
    B[1] = B[3] = 0.5 * (B[1] + B[3]);
    for (int k = 0; k < 9; ++k) tangent_blocks[9 * i + k] += B[k];
  }
}

// The set split into groups connected through the lattice, each with up to kHaloLayers node
// layers above its contact nodes while the group stays within kHaloGroup nodes.
namespace {
constexpr int kDenseGroup = 96;
constexpr int kHaloLayers = 2, kHaloGroup = 40;
}  // namespace

void ImplicitEuler::Impl::build_groups() {
  const int n = m.node_count;
  group_start.clear();
  group_nodes.clear();
  for (int i = 0; i < n; ++i) local_index[i] = wall_set[i] ? -2 : -1;  // -2: not yet grouped
  std::fill(group_id.begin(), group_id.end(), -1);
  for (int seed = 0; seed < n; ++seed) {
    if (local_index[seed] != -2) continue;
    const int first = static_cast<int>(group_nodes.size());
    group_start.push_back(first);
    group_nodes.push_back(seed);
    local_index[seed] = 0;
    for (int k = first; k < static_cast<int>(group_nodes.size()); ++k)
      for (const int* j = tm.neighbours_begin(group_nodes[k]); j != tm.neighbours_end(group_nodes[k]); ++j)
        if (local_index[*j] == -2) {
          local_index[*j] = static_cast<int>(group_nodes.size()) - first;
          group_nodes.push_back(*j);
        }
    for (int layer = 0, begin = first; layer < kHaloLayers; ++layer) {
      const int end = static_cast<int>(group_nodes.size());
      for (int k = begin; k < end; ++k)
        for (const int* j = tm.neighbours_begin(group_nodes[k]); j != tm.neighbours_end(group_nodes[k]); ++j)
          if (local_index[*j] == -1) {
            local_index[*j] = static_cast<int>(group_nodes.size()) - first;
            group_nodes.push_back(*j);
          }
      if (static_cast<int>(group_nodes.size()) - first > kHaloGroup) {  // dense cost ~ size^3: undo
        for (int k = end; k < static_cast<int>(group_nodes.size()); ++k) local_index[group_nodes[k]] = -1;
        group_nodes.resize(end);
        break;
      }
      begin = end;
    }
    const int gid = static_cast<int>(group_start.size()) - 1;
    for (int k = first; k < static_cast<int>(group_nodes.size()); ++k) group_id[group_nodes[k]] = gid;
  }
  group_start.push_back(static_cast<int>(group_nodes.size()));
}

// One group's 3k equations g(y) = R(y0) + A (y - y0) - (F_wall(y) - F_wall(y0)), A the group's
// lattice + mass blocks of the assembled tangent; reads and writes only the group's nodes.
void ImplicitEuler::Impl::group_solve(const int* nodes, int k, std::vector<double>& xs, const std::vector<double>& Rs,
                                      double ltol, GroupWork& W) const {
  const int d = 3 * k;
  Eigen::MatrixXd& A = W.a;
  A.setZero(d, d);
  double C[9];
  for (int a = 0; a < k; ++a)
    for (const int* j = tm.neighbours_begin(nodes[a]); j != tm.neighbours_end(nodes[a]); ++j) {
      const int b = local_index[*j];
      if (b < 0 || group_id[*j] != group_id[nodes[0]]) continue;
      tm.block(nodes[a], *j, C);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) A(3 * a + r, 3 * b + c) = C[3 * r + c];
    }
  for (int a = 0; a < k; ++a) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(3 * a + r, 3 * a + c) -= blocks[9 * nodes[a] + 3 * r + c];  // lattice + mass
    for (int r = 0; r < 3; ++r) A(3 * a + r, 3 * a + r) += mass_shift(nodes[a]);  // the step's inertia
  }
  auto is_free = [&](int q) { return !tm.fixed(3 * nodes[q / 3] + q % 3); };
  W.y0.resize(d), W.f0.resize(d), W.dy.resize(d), W.step.resize(d);
  for (GroupPoint* q : {&W.p, &W.trial}) q->y.resize(d), q->g.resize(d), q->f.resize(d);
  for (int a = 0; a < k; ++a)
    for (int c = 0; c < 3; ++c) W.y0[3 * a + c] = xs[3 * nodes[a] + c];
  for (int a = 0; a < k; ++a) node_wall_force(nodes[a], &W.y0[3 * a], &W.f0[3 * a]);
  auto residual = [&](GroupPoint& q) {
    for (int a = 0; a < k; ++a) node_wall_force(nodes[a], &q.y[3 * a], &q.f[3 * a]);
    W.dy = q.y - W.y0;
    q.g.noalias() = A * W.dy;
    for (int r = 0; r < d; ++r) q.g[r] = is_free(r) ? q.g[r] + Rs[3 * nodes[r / 3] + r % 3] - (q.f[r] - W.f0[r]) : 0.0;
  };
  auto direction = [&](const GroupPoint& q, Eigen::VectorXd& step) {
    Eigen::MatrixXd& J = W.j;
    J = A;
    for (int a = 0; a < k; ++a) {
      double B[9];
      node_wall_tangent(nodes[a], &q.y[3 * a], &q.f[3 * a], B);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) J(3 * a + r, 3 * a + c) += B[3 * r + c];
    }
    for (int r = 0; r < d; ++r)
      if (!is_free(r)) J.row(r).setZero(), J.col(r).setZero(), J(r, r) = 1;
    W.lu.compute(J);
    step.noalias() = -W.lu.solve(q.g);
  };
  W.p.y = W.y0;
  residual(W.p);
  damped_newton(W.p, W.trial, W.step, direction, residual, 0.1 * ltol, 40, 30);
  for (int a = 0; a < k; ++a)
    for (int c = 0; c < 3; ++c) xs[3 * nodes[a] + c] = W.p.y[3 * a + c];
}

// Nonlinear block Gauss-Seidel over the nodes of the large groups (a substrate lying on the
// floor): a node's update changes its set neighbours' residuals through the lattice's
// off-diagonal blocks.
void ImplicitEuler::Impl::sweep_solve(std::vector<double>& xs, const std::vector<double>& Rs, double ltol) {
  struct NodePoint {
    Eigen::Vector3d y, g, f;
  };
  for (int i : set_nodes)
    for (int d = 0; d < 3; ++d) r_local[3 * i + d] = Rs[3 * i + d];
  for (int sweep = 0; sweep < 8; ++sweep) {
    double worst = 0;
    for (int i : set_nodes) {
      double* Ri = &r_local[3 * i];
      bool free[3];
      double largest = 0;
      for (int d = 0; d < 3; ++d) {
        free[d] = !tm.fixed(3 * i + d);
        if (free[d]) largest = std::max(largest, std::abs(Ri[d]));
      }
      worst = std::max(worst, largest);
      if (largest <= ltol) continue;
      double A[9];
      tm.diagonal_block(i, A);
      for (int k = 0; k < 9; ++k) A[k] -= blocks[9 * i + k];  // lattice + mass part only
      for (int r = 0; r < 3; ++r) A[4 * r] += mass_shift(i);   // the step's inertia
      const Eigen::Vector3d y0(xs[3 * i], xs[3 * i + 1], xs[3 * i + 2]), r0(Ri[0], Ri[1], Ri[2]);
      Eigen::Vector3d f0;
      node_wall_force(i, y0.data(), f0.data());
      auto residual = [&](NodePoint& q) {
        node_wall_force(i, q.y.data(), q.f.data());
        for (int r = 0; r < 3; ++r) {
          q.g[r] = 0;
          if (!free[r]) continue;
          q.g[r] = r0[r] - (q.f[r] - f0[r]);
          for (int c = 0; c < 3; ++c) q.g[r] += A[3 * r + c] * (q.y[c] - y0[c]);
        }
      };
      auto direction = [&](const NodePoint& q, Eigen::Vector3d& step) {
        double B[9];
        node_wall_tangent(i, q.y.data(), q.f.data(), B);
        Eigen::Matrix3d J;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) J(r, c) = free[r] && free[c] ? A[3 * r + c] + B[3 * r + c] : (r == c ? 1.0 : 0.0);
        step = -J.fullPivLu().solve(q.g);
      };
      NodePoint p{y0, {}, {}}, trial;
      Eigen::Vector3d step;
      residual(p);
      damped_newton(p, trial, step, direction, residual, 0.1 * ltol, 40, 30);
      const Eigen::Vector3d dy = p.y - y0;
      for (int d = 0; d < 3; ++d) xs[3 * i + d] = p.y[d], Ri[d] = p.g[d];
      for (const int* j = tm.neighbours_begin(i); j != tm.neighbours_end(i); ++j) {
        if (*j == i || !wall_set[*j]) continue;
        double C[9];
        tm.block(*j, i, C);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) r_local[3 * *j + r] += C[3 * r + c] * dy[c];
      }
    }
    if (worst <= ltol) break;
  }
}

// Nonlinear elimination of the contact nodes' equations. The floor's normal law is stiff and
// non-smooth (the DMT jump, Hertz stiffness vanishing at zero overlap) and the friction turns
// from a stiff spring into a constant force within eps: a global Newton step cannot follow
// either (it creeps with tiny line-search steps). After each global update the contact set
// solves its own equations with the other nodes held, the lattice entering through its
// assembled blocks (current tangent), the law exactly. Set nodes that share an element are
// coupled stiffly (a tip face's nodes are 0.1-0.2 mm apart): node-wise sweeps reduce the
// residual by only 10-20 % per sweep there, so each group of up to kDenseGroup nodes is solved
// densely; larger groups use the sweeps. The caller re-evaluates R afterwards.
void ImplicitEuler::Impl::eliminate_contact(std::vector<double>& xs, const std::vector<double>& Rs, double ltol) {
  build_groups();
  const PhaseClock tick(stats.local_seconds);
  set_nodes.clear();
  dense_groups.clear();
  for (std::size_t gi = 0; gi + 1 < group_start.size(); ++gi) {
    const int k = group_start[gi + 1] - group_start[gi];
    const int* nodes = &group_nodes[group_start[gi]];
    if (k <= kDenseGroup) dense_groups.push_back(static_cast<int>(gi));
    else
      for (int a = 0; a < k; ++a)
        if (wall_set[nodes[a]]) set_nodes.push_back(nodes[a]);
  }
  // Groups share no node (a halo node joins the first group that reaches it) and a group's
  // solve reads and writes only its own nodes: the same result for any thread count.
  const int threads = std::max(1, m.solver.threads);
  if (static_cast<int>(group_work.size()) < threads) group_work.resize(threads);
  const int groups = static_cast<int>(dense_groups.size());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (threads > 1 && groups > 1)
  for (int q = 0; q < groups; ++q) {
    const int gi = dense_groups[q];
    group_solve(&group_nodes[group_start[gi]], group_start[gi + 1] - group_start[gi], xs, Rs, ltol,
                group_work[this_thread_slot().index]);
  }
  sweep_solve(xs, Rs, ltol);
}

}  // namespace metachron

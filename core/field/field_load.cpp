#include "core/field/field_load.h"

#include <cmath>

#include <Eigen/Dense>

#include "core/mesh/hex8.h"
#include "core/util/units.h"

namespace metachron {

FieldLoad::FieldLoad(const HexMesh& mesh, const std::vector<Vec3>& mag) : slot_(mesh.element_count(), -1) {
  const double q = 1.0 / std::sqrt(3.0);
  for (int e = 0; e < mesh.element_count(); ++e) {
    const Vec3& M = mag[e];
    if (M.x == 0 && M.y == 0 && M.z == 0) continue;
    Element el{e, mesh.elements[e], {}};
    int g = 0;
    for (int k3 = 0; k3 < 2; ++k3)
      for (int k2 = 0; k2 < 2; ++k2)
        for (int k1 = 0; k1 < 2; ++k1, ++g) {
          const double xi[3] = {k1 ? q : -q, k2 ? q : -q, k3 ? q : -q};
          Eigen::Matrix<double, 8, 3> dN;
          GaussPoint& p = el.points[g];
          for (int a = 0; a < 8; ++a) {
            const double f0 = 1 + hex8::kSign[a][0] * xi[0], f1 = 1 + hex8::kSign[a][1] * xi[1],
                         f2 = 1 + hex8::kSign[a][2] * xi[2];
            p.shape[a] = f0 * f1 * f2 / 8;
            dN(a, 0) = hex8::kSign[a][0] * f1 * f2 / 8;
            dN(a, 1) = hex8::kSign[a][1] * f0 * f2 / 8;
            dN(a, 2) = hex8::kSign[a][2] * f0 * f1 / 8;
          }
          Eigen::Matrix3d J = Eigen::Matrix3d::Zero();  // dX/dxi
          for (int a = 0; a < 8; ++a) {
            const Vec3& X = mesh.nodes[el.nodes[a]];
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j < 3; ++j) J(i, j) += X[i] * dN(a, j);
          }
          p.weight = J.determinant();
          const Eigen::Matrix<double, 8, 3> B = dN * J.inverse();  // grad_X N_a
          for (int a = 0; a < 8; ++a)
            p.pull[a] = units::kStressPerPa * (M.x * B(a, 0) + M.y * B(a, 1) + M.z * B(a, 2));
        }
    slot_[e] = static_cast<int>(elements_.size());
    elements_.push_back(el);
  }
  incidence_start_.assign(mesh.node_count() + 1, 0);
  for (const Element& el : elements_)
    for (int n : el.nodes) ++incidence_start_[n + 1];
  for (int i = 0; i < mesh.node_count(); ++i) incidence_start_[i + 1] += incidence_start_[i];
  incidence_.resize(incidence_start_.back());
  std::vector<int> fill(incidence_start_.begin(), incidence_start_.end() - 1);
  for (int k = 0; k < element_count(); ++k)
    for (int a = 0; a < 8; ++a) incidence_[fill[elements_[k].nodes[a]]++] = 8 * k + a;
}

void FieldLoad::gather_positions(const Element& el, const double* x, double* xe) {
  for (int a = 0; a < 8; ++a)
    for (int d = 0; d < 3; ++d) xe[3 * a + d] = x[3 * el.nodes[a] + d];
}

void FieldLoad::point_state(const GaussPoint& p, const double* xe, Vec3& xg, Vec3& fm) {
  xg = {}, fm = {};
  for (int a = 0; a < 8; ++a) {
    const Vec3 xa{xe[3 * a], xe[3 * a + 1], xe[3 * a + 2]};
    xg += xa * p.shape[a];
    fm += xa * p.pull[a];
  }
}

void FieldCache::begin(const FieldSnapshot& now) {
  bool same = !stale && epoch > 0 && now.count == pose.count;
  Vec3 d;
  for (int k = 0; same && k < now.count; ++k) {
    const PosedSource &a = now.posed[k], &b = pose.posed[k];
    same = a.source == b.source && a.scale == b.scale;
    for (int i = 0; same && i < 3; ++i)
      for (int j = 0; j < 3; ++j) same = same && a.r[i][j] == b.r[i][j];
    const Vec3 dk = a.centre - b.centre;
    if (k == 0) d = dk;
    same = same && norm(dk - d) <= 1e-12 * (1 + norm(a.centre));
  }
  if (same) {
    shift = d;
    return;
  }
  pose = now;
  shift = {};
  ++epoch;
  stale = false;
}

namespace {
// B and its gradient at x from the cache's point `q`, sampled afresh where it is out of reach.
FieldValue cached_sample(FieldCache& c, int q, const FieldSnapshot& field, const Vec3& x) {
  FieldCache::Point& p = c.points[q];
  const Vec3 y = x - c.shift, d = y - p.x;
  if (p.epoch == c.epoch && std::abs(d.x) <= c.reach && std::abs(d.y) <= c.reach && std::abs(d.z) <= c.reach) {
    FieldValue v = p.v;
    for (int j = 0; j < 3; ++j) v.b[j] += p.v.grad[0][j] * d.x + p.v.grad[1][j] * d.y + p.v.grad[2][j] * d.z;
    return v;
  }
  p.v = field.sample(x);
  p.x = y;
  p.epoch = c.epoch;
  return p.v;
}
}  // namespace

bool FieldLoad::element_force(int k, const FieldSnapshot& field, const double* x, double* out, FieldCache* cache) const {
  const Element& el = elements_[k];
  double xe[24];
  gather_positions(el, x, xe);
  double acc[24] = {};
  double check = 0;
  for (int g = 0; g < 8; ++g) {
    const GaussPoint& p = el.points[g];
    Vec3 xg, fm;
    point_state(p, xe, xg, fm);
    const FieldValue v = cache ? cached_sample(*cache, 8 * k + g, field, xg) : field.sample(xg);
    double body[3];  // grad (m . B) at fixed m = F M
    for (int i = 0; i < 3; ++i) body[i] = v.grad[i][0] * fm.x + v.grad[i][1] * fm.y + v.grad[i][2] * fm.z;
    const double bw[3] = {p.weight * v.b.x, p.weight * v.b.y, p.weight * v.b.z};
    const double gw[3] = {p.weight * body[0], p.weight * body[1], p.weight * body[2]};
    for (int b = 0; b < 8; ++b)
      for (int i = 0; i < 3; ++i) acc[3 * b + i] += p.pull[b] * bw[i] + p.shape[b] * gw[i];
    check += bw[0] + bw[1] + bw[2] + gw[0] + gw[1] + gw[2];
  }
  for (int q = 0; q < 24; ++q) out[q] = acc[q];
  return std::isfinite(check);
}

void FieldLoad::element_forces(const FieldSnapshot& field, const double* x, double* scratch, int& bad,
                               FieldCache* cache) const {
#pragma omp for schedule(static)
  for (int k = 0; k < element_count(); ++k)
    if (!element_force(k, field, x, scratch + 24 * k, cache)) {
#pragma omp atomic write
      bad = elements_[k].mesh_element;
    }
}

double FieldLoad::energy(const FieldSnapshot& field, const double* x) const {
  double u = 0;
  for (const Element& el : elements_) {
    double xe[24];
    gather_positions(el, x, xe);
    for (const GaussPoint& p : el.points) {
      Vec3 xg, fm;
      point_state(p, xe, xg, fm);
      u -= p.weight * dot(fm, field.sample(xg).b);
    }
  }
  return u;
}

void FieldLoad::element_stiffness(int k, const FieldSnapshot& field, const double* x, double* K) const {
  const Element& el = elements_[k];
  double xe[24];
  gather_positions(el, x, xe);
  for (int q = 0; q < 576; ++q) K[q] = 0;
  for (const GaussPoint& p : el.points) {
    Vec3 xg, fm;
    point_state(p, xe, xg, fm);
    const FieldValue v = field.sample(xg);
    double h[9];  // h[3k + i] = d_k (grad B . fm)_i
    field.curvature(xg, fm, h);
    for (int b = 0; b < 8; ++b)
      for (int a = 0; a < 8; ++a) {
        const double cn = p.pull[b] * p.shape[a], nc = p.shape[b] * p.pull[a], nn = p.shape[a] * p.shape[b];
        for (int i = 0; i < 3; ++i)
          for (int kk = 0; kk < 3; ++kk)
            K[24 * (3 * b + i) + 3 * a + kk] -=
                p.weight * (cn * v.grad[kk][i] + nc * v.grad[i][kk] + nn * h[3 * kk + i]);
      }
  }
  for (int r = 0; r < 24; ++r)
    for (int c = r + 1; c < 24; ++c) K[24 * r + c] = K[24 * c + r] = 0.5 * (K[24 * r + c] + K[24 * c + r]);
}

}  // namespace metachron

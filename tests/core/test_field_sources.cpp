// Non-uniform fields (core/field/, docs/fields.md): each source's closed form against an
// independent one (a far-field dipole, a surface-charge quadrature, the coil pair's on-axis
// formula), the nodal load against the net force and torque of a small magnet, the forces against
// the magnetic energy and the tangent against the forces by finite differences, and the programs
// in time.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/field/field_load.h"
#include "core/field/field_source.h"
#include "core/model/magnetic_load.h"
#include "core/util/units.h"

namespace metachron {
namespace {

constexpr double kPi = std::numbers::pi;

FieldSource dipole_source(Vec3 moment_t_mm3, Vec3 at = {}) {
  FieldSource s;
  s.name = "dipole";
  s.kind = FieldSourceKind::kDipole;
  s.moment = moment_t_mm3;
  s.position = at;
  return s;
}

FieldSource block_source(Vec3 remanence, Vec3 size, Vec3 at = {}) {
  FieldSource s;
  s.name = "block";
  s.kind = FieldSourceKind::kBlockMagnet;
  s.moment = remanence;
  s.size = size;
  s.position = at;
  return s;
}

FieldSource coil_source(double radius, double sep, double current, bool anti, Vec3 axis = {0, 0, 1}) {
  FieldSource s;
  s.name = "coils";
  s.kind = FieldSourceKind::kCoilPair;
  s.radius = radius;
  s.separation = sep;
  s.current_turns = current;
  s.anti_helmholtz = anti;
  s.axis = axis;
  return s;
}

double rel(const Vec3& a, const Vec3& b) { return norm(a - b) / std::max(norm(b), 1e-300); }

// grad[i][j] = dB_j/dx_i against central differences of B, and curl B = 0, div B = 0.
void expect_consistent_gradient(const FieldSource& s, const Vec3& x, double tol) {
  const FieldValue v = source_field_local(s, x);
  double scale = 0, div = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) scale = std::max(scale, std::abs(v.grad[i][j]));
  const double h = 1e-4 * std::max(1.0, norm(x));
  for (int i = 0; i < 3; ++i) {
    Vec3 e;
    e[i] = h;
    const Vec3 d = (source_field_local(s, x + e).b - source_field_local(s, x - e).b) * (1 / (2 * h));
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(v.grad[i][j], d[j], tol * scale) << s.name << " dB" << j << "/dx" << i;
    div += v.grad[i][i];
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(v.grad[i][j], v.grad[j][i], tol * scale) << s.name << " curl";
  }
  EXPECT_NEAR(div, 0, tol * scale) << s.name << " div";
}

TEST(DipoleField, GradientIsTheDerivativeAndTheFieldIsCurlAndDivergenceFree) {
  const FieldSource d = dipole_source({0.3, -0.2, 1.0});
  for (Vec3 x : {Vec3{3, 1, -2}, Vec3{0.5, 0.2, 0.1}, Vec3{-8, 4, 6}}) expect_consistent_gradient(d, x, 1e-6);
  // On the axis: B = 2 m / r^3.
  EXPECT_LT(rel(source_field_local(dipole_source({0, 0, 2}), {0, 0, 5}).b, {0, 0, 2 * 2 / 125.0}), 1e-14);
}

TEST(BlockMagnetField, FarFieldIsTheDipoleOfItsMoment) {
  const Vec3 br{0.2, -0.5, 1.3}, size{1.0, 2.0, 1.5};
  const double volume = size.x * size.y * size.z;
  // mu0/4pi m = Br V / 4pi (T mm^3).
  const FieldSource far = dipole_source(br * (volume / (4 * kPi)));
  const FieldSource block = block_source(br, size);
  for (Vec3 dir : {Vec3{0, 0, 1}, Vec3{1, 0, 0}, Vec3{0.6, -0.48, 0.64}}) {
    const Vec3 x = dir * 200.0;
    EXPECT_LT(rel(source_field_local(block, x).b, source_field_local(far, x).b), 1e-4) << "at " << x.x << "," << x.y << "," << x.z;
  }
}

TEST(BlockMagnetField, NearFieldMatchesAQuadratureOfItsSurfaceCharges) {
  const Vec3 br{0.4, 0.0, 1.2}, size{2.0, 1.0, 1.0};
  const FieldSource block = block_source(br, size);
  // H = 1/4pi sum over faces of sigma (x - x') / |x - x'|^3, midpoint rule on a fine grid.
  auto quadrature = [&](const Vec3& x) {
    Vec3 b;
    const int n = 400;
    for (int axis = 0; axis < 3; ++axis) {
      const int p = (axis + 1) % 3, q = (axis + 2) % 3;
      for (int side = -1; side <= 1; side += 2) {
        const double sigma = side * br[axis], da = size[p] / n * size[q] / n;
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            Vec3 xp;
            xp[axis] = side * size[axis] / 2;
            xp[p] = -size[p] / 2 + (i + 0.5) * size[p] / n;
            xp[q] = -size[q] / 2 + (j + 0.5) * size[q] / n;
            const Vec3 r = x - xp;
            const double r3 = std::pow(dot(r, r), 1.5);
            b += r * (sigma * da / (4 * kPi * r3));
          }
      }
    }
    return b;
  };
  for (Vec3 x : {Vec3{0.3, 0.2, 1.4}, Vec3{2.1, -0.4, 0.2}, Vec3{-0.5, 1.3, -1.1}})
    EXPECT_LT(rel(source_field_local(block, x).b, quadrature(x)), 2e-4) << x.x << "," << x.y << "," << x.z;
  for (Vec3 x : {Vec3{0.3, 0.2, 1.4}, Vec3{2.1, -0.4, 0.2}, Vec3{4, 3, -2}, Vec3{0, 0, 0.50001 + 1e-3}})
    expect_consistent_gradient(block, x, 1e-5);
}

TEST(CoilPairField, OnTheAxisEqualsTheClosedForm) {
  const double a = 20, mu0 = 4e-4 * kPi;  // mm, T mm / A
  for (bool anti : {false, true}) {
    const double I = 150, sep = anti ? 0.8 * a : a;
    const FieldSource s = coil_source(a, sep, I, anti);
    for (double z : {0.0, 3.0, -7.5, 25.0}) {
      const double up = std::pow(a * a + (z - sep / 2) * (z - sep / 2), 1.5), down = std::pow(a * a + (z + sep / 2) * (z + sep / 2), 1.5);
      const double bz = mu0 * I * a * a / 2 * (1 / down + (anti ? -1 : 1) / up);
      const FieldValue v = source_field_local(s, {0, 0, z});
      EXPECT_NEAR(v.b.z, bz, 1e-12 * std::abs(mu0 * I / a)) << (anti ? "anti " : "") << "z = " << z;
      EXPECT_NEAR(v.b.x, 0, 1e-15);
    }
    // Helmholtz: (4/5)^(3/2) mu0 I / a at the centre; anti-Helmholtz: zero there, with a gradient.
    const FieldValue c = source_field_local(s, {0, 0, 0});
    if (!anti) {
      EXPECT_NEAR(c.b.z, std::pow(0.8, 1.5) * mu0 * I / a, 1e-12 * mu0 * I / a);
    } else {
      EXPECT_NEAR(c.b.z, 0, 1e-15);
      const double d = 1e-3;
      const double dz = (source_field_local(s, {0, 0, d}).b.z - source_field_local(s, {0, 0, -d}).b.z) / (2 * d);
      EXPECT_NEAR(c.grad[2][2], dz, 1e-6 * std::abs(dz));
      EXPECT_NEAR(c.grad[0][0], -dz / 2, 1e-6 * std::abs(dz));
    }
    for (Vec3 x : {Vec3{5, 2, 3}, Vec3{12, -9, -4}, Vec3{0.01, 0, 6}}) expect_consistent_gradient(s, x, 1e-6);
  }
}

// The gradient is carried through the closed form (forward-mode derivatives, the elliptic
// integrals' own derivative formulas): it must hold where those formulas switch to their series
// (k < 1e-3: near the axis and far away), on the axis branch of B_rho/rho, and off a tilted axis.
TEST(CoilPairField, TheGradientHoldsNearTheAxisFarAwayAndOffATiltedAxis) {
  FieldSource s = coil_source(20, 16, 150, true);
  for (Vec3 x : {Vec3{1e-5, 0, 3}, Vec3{4e-3, 3e-3, -2}, Vec3{0.3, 0, 8}, Vec3{900, -400, 1500}, Vec3{17, 0, 6}})
    expect_consistent_gradient(s, x, 1e-6);
  s.axis = Vec3{0.6, 0, 0.8};
  for (Vec3 x : {Vec3{5, 2, 3}, Vec3{-3, 1, 4}}) expect_consistent_gradient(s, x, 1e-6);
}

TEST(TabulatedField, TrilinearIsExactForALinearField) {
  FieldSource t;
  t.name = "table";
  t.kind = FieldSourceKind::kTable;
  t.grid.origin = {-2, -1, 0};
  t.grid.spacing = {0.5, 0.25, 1.0};
  t.grid.count = {9, 9, 4};
  auto linear = [](const Vec3& x) { return Vec3{0.01 + 0.002 * x.x - 0.001 * x.z, 0.003 * x.y, -0.001 * x.x - 0.005 * x.z}; };
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i) t.grid.b.push_back(linear(t.grid.origin + Vec3{i * 0.5, j * 0.25, k * 1.0}));
  const Vec3 x{0.37, 0.61, 1.7};
  const FieldValue v = source_field_local(t, x);
  EXPECT_LT(rel(v.b, linear(x)), 1e-14);
  EXPECT_NEAR(v.grad[0][0], 0.002, 1e-14);
  EXPECT_NEAR(v.grad[2][0], -0.001, 1e-14);
  EXPECT_NEAR(v.grad[2][2], -0.005, 1e-14);
  EXPECT_TRUE(std::isnan(source_field_local(t, {2.5, 0, 0}).b.x)) << "outside the grid";
  FieldSources sources({t});
  EXPECT_NE(sources.diagnose({2.5, 0, 0}, 0).find("outside the table's grid"), std::string::npos);
  EXPECT_EQ(sources.diagnose(x, 0), "");
}

// A block of n^3 elements, side `side` mm, centred at `centre`.
HexMesh cube_mesh(int n, double side, Vec3 centre) {
  HexMesh m;
  const double h = side / n;
  auto id = [&](int i, int j, int k) { return (k * (n + 1) + j) * (n + 1) + i; };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) m.nodes.push_back(centre + Vec3{i * h - side / 2, j * h - side / 2, k * h - side / 2});
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        m.elements.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                              id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  m.element_part.assign(m.elements.size(), 0);
  return m;
}

std::vector<double> positions(const HexMesh& m) {
  std::vector<double> x;
  for (const Vec3& p : m.nodes) x.insert(x.end(), {p.x, p.y, p.z});
  return x;
}

std::vector<double> load(const FieldLoad& L, const FieldSnapshot& f, const std::vector<double>& x, int nodes) {
  std::vector<double> scratch(24 * L.element_count()), out(3 * nodes, 0.0);
  int bad = -1;
  L.element_forces(f, x.data(), scratch.data(), bad);
  EXPECT_EQ(bad, -1);
  for (int i = 0; i < nodes; ++i) {
    const Xyz g = L.gather(i, scratch.data());
    for (int d = 0; d < 3; ++d) out[3 * i + d] = g[d];
  }
  return out;
}

TEST(NonUniformField, ASmallMagnetFeelsTheGradientForceAndTheTorqueOfItsMoment) {
  const FieldSources field({dipole_source({0.2, 0.1, 1.0}, {0, 0, 0})});
  const FieldSnapshot snap = field.at(0);
  const double side = 0.05;  // mm
  for (Vec3 centre : {Vec3{0, 0, 3}, Vec3{2, -1, 4}, Vec3{-6, 3, 8}})
    for (Vec3 M : {Vec3{0, 0, 8e4}, Vec3{5e4, 0, -3e4}, Vec3{1e4, 6e4, 2e4}}) {
      const HexMesh mesh = cube_mesh(2, side, centre);
      const FieldLoad L(mesh, std::vector<Vec3>(mesh.element_count(), M));
      const std::vector<double> x = positions(mesh);
      const std::vector<double> f = load(L, snap, x, mesh.node_count());
      Vec3 force, torque;
      for (int i = 0; i < mesh.node_count(); ++i) {
        const Vec3 fi{f[3 * i], f[3 * i + 1], f[3 * i + 2]};
        force += fi;
        torque += cross(mesh.nodes[i] - centre, fi);
      }
      // m = V M (here in kPa mm^3 / T, the core's mN per T/mm); F = grad(m . B) by central
      // differences of B, T = m x B.
      const Vec3 m = M * (side * side * side * units::kStressPerPa);
      Vec3 expected_force;
      const double h = 1e-4;
      for (int i = 0; i < 3; ++i) {
        Vec3 e;
        e[i] = h;
        expected_force[i] = (dot(m, snap.sample(centre + e).b) - dot(m, snap.sample(centre - e).b)) / (2 * h);
      }
      const Vec3 expected_torque = cross(m, snap.sample(centre).b);
      EXPECT_LT(rel(force, expected_force), 1e-3) << "at z " << centre.z;
      EXPECT_LT(rel(torque, expected_torque), 1e-3) << "at z " << centre.z;
    }
}

// A deformed 2x2x2 block in the superposed field of a dipole, a magnet and a coil pair.
struct Deformed {
  HexMesh mesh = cube_mesh(2, 1.0, {0.5, 0.3, 2.5});
  std::vector<double> x;
  FieldSources field;
  FieldLoad load;
  Deformed() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    x = positions(mesh);
    for (double& q : x) q += u(rng);
    FieldSource magnet = block_source({0, 0.3, 1.2}, {2, 2, 1}, {0, 0, -1.0});
    field = FieldSources({dipole_source({0.5, 0, 2}, {3, 2, 6}), magnet, coil_source(15, 15, 200, true, {0.6, 0, 0.8})});
    std::vector<Vec3> M;
    for (int e = 0; e < mesh.element_count(); ++e) M.push_back(Vec3{3e4 * (e % 3), 1e4, 7e4 - 1e4 * e});
    load = FieldLoad(mesh, M);
  }
};

TEST(NonUniformField, NodalForcesAreMinusTheGradientOfTheMagneticEnergy) {
  const Deformed d;
  const FieldSnapshot snap = d.field.at(0);
  const std::vector<double> f = load(d.load, snap, d.x, d.mesh.node_count());
  double scale = 0;
  for (double q : f) scale = std::max(scale, std::abs(q));
  ASSERT_GT(scale, 0);
  std::vector<double> x = d.x;
  const double h = 1e-5;
  for (size_t q = 0; q < x.size(); ++q) {
    x[q] = d.x[q] + h;
    const double up = d.load.energy(snap, x.data());
    x[q] = d.x[q] - h;
    const double down = d.load.energy(snap, x.data());
    x[q] = d.x[q];
    EXPECT_NEAR(f[q], -(up - down) / (2 * h), 1e-6 * scale) << "dof " << q;
  }
}

TEST(NonUniformField, TangentIsMinusTheDerivativeOfTheForces) {
  const Deformed d;
  const FieldSnapshot snap = d.field.at(0);
  double K[576];
  for (int k = 0; k < d.load.element_count(); ++k) {
    d.load.element_stiffness(k, snap, d.x.data(), K);
    std::vector<double> x = d.x;
    const Hex& nodes = d.mesh.elements[d.load.element(k)];
    double forces_up[24], forces_down[24], scale = 0;
    for (int q = 0; q < 576; ++q) scale = std::max(scale, std::abs(K[q]));
    const double h = 1e-5;
    for (int c = 0; c < 24; ++c) {
      const int dof = 3 * nodes[c / 3] + c % 3;
      x[dof] = d.x[dof] + h;
      d.load.element_force(k, snap, x.data(), forces_up);
      x[dof] = d.x[dof] - h;
      d.load.element_force(k, snap, x.data(), forces_down);
      x[dof] = d.x[dof];
      for (int r = 0; r < 24; ++r)
        EXPECT_NEAR(K[24 * r + c], -(forces_up[r] - forces_down[r]) / (2 * h), 1e-5 * scale) << "slot " << k << " (" << r << ", " << c << ")";
    }
  }
}

TEST(NonUniformField, AUniformTableGivesTheDeadLoadOfTheUniformField) {
  const Deformed d;
  const Vec3 B{0.012, -0.004, 0.031};
  FieldSource t;
  t.kind = FieldSourceKind::kTable;
  t.grid.origin = {-5, -5, -5};
  t.grid.spacing = {5, 5, 5};
  t.grid.count = {3, 3, 3};
  t.grid.b.assign(27, B);
  std::vector<Vec3> M(d.mesh.element_count(), Vec3{2e4, -1e4, 6e4});
  const FieldLoad L(d.mesh, M);
  const MagneticLoad dead(d.mesh, M);
  const std::vector<double> f = load(L, FieldSources({t}).at(0), d.x, d.mesh.node_count());
  std::vector<double> expected(f.size(), 0.0);
  dead.add_forces(B, expected.data());
  double scale = 0;
  for (double q : expected) scale = std::max(scale, std::abs(q));
  for (size_t q = 0; q < f.size(); ++q) EXPECT_NEAR(f[q], expected[q], 1e-12 * scale) << "dof " << q;
}

// The explicit solvers' cache (FieldCache): a point moved within its reach gets B carried by the
// field's gradient, the gradient as sampled (an error of about reach / distance in the gradient
// force: 5e-4 mm against sources 1-4 mm away here); a point moved beyond it, and every point after
// a turn, gets the exact field; a source dragged along a path carries the cache's frame with it.
std::vector<double> cached_load(const FieldLoad& L, FieldCache& c, const FieldSnapshot& f,
                                const std::vector<double>& x, int nodes) {
  std::vector<double> scratch(24 * L.element_count()), out(3 * nodes, 0.0);
  int bad = -1;
  c.begin(f);
  L.element_forces(f, x.data(), scratch.data(), bad, &c);
  EXPECT_EQ(bad, -1);
  for (int i = 0; i < nodes; ++i) {
    const Xyz g = L.gather(i, scratch.data());
    for (int dd = 0; dd < 3; ++dd) out[3 * i + dd] = g[dd];
  }
  return out;
}

double largest_gap(const std::vector<double>& a, const std::vector<double>& b) {
  double gap = 0;
  for (size_t q = 0; q < a.size(); ++q) gap = std::max(gap, std::abs(a[q] - b[q]));
  return gap;
}

TEST(FieldCache, CarriesTheFieldWithinItsReachAndFollowsADraggedSource) {
  const Deformed d;
  const int nodes = d.mesh.node_count();
  FieldCache c;
  c.enabled = true;
  c.reach = 5e-3;  // mm: field.source_reach_m 5e-6
  c.points.resize(d.load.point_count());
  const FieldSnapshot snap = d.field.at(0);
  const std::vector<double> exact = load(d.load, snap, d.x, nodes);
  double scale = 0;
  for (double q : exact) scale = std::max(scale, std::abs(q));
  EXPECT_EQ(largest_gap(cached_load(d.load, c, snap, d.x, nodes), exact), 0.0) << "first: sampled";

  std::mt19937 rng(3);
  std::uniform_real_distribution<double> within(-0.4 * c.reach, 0.4 * c.reach), beyond(3 * c.reach, 4 * c.reach);
  std::vector<double> near = d.x, far = d.x;
  for (double& q : near) q += within(rng);
  for (double& q : far) q += beyond(rng);
  const double near_gap = largest_gap(cached_load(d.load, c, snap, near, nodes), load(d.load, snap, near, nodes));
  std::printf("[ field cache ] within reach (%.1e mm): largest force off by %.2e of the largest force\n", c.reach,
              near_gap / scale);
  EXPECT_GT(near_gap, 0.0) << "carried, not sampled";
  EXPECT_LT(near_gap, 1e-3 * scale);
  EXPECT_EQ(largest_gap(cached_load(d.load, c, snap, far, nodes), load(d.load, snap, far, nodes)), 0.0)
      << "beyond reach: sampled";

  // A dipole dragged 2 mm along x in 1 s, and the body moved with it: the field relative to the
  // dipole is unchanged, and so are the cached forces (the frame moved, nothing was sampled).
  FieldSource dragged = dipole_source({0.5, 0, 2}, {0.5, 0.3, 0.5});
  dragged.program.segments = {{1000, 0, false, 1, true, {2.5, 0.3, 0.5}}};
  const FieldSources moving({dragged});
  const FieldLoad& L = d.load;
  FieldCache m;
  m.enabled = true;
  m.reach = c.reach;
  m.points.resize(L.point_count());
  const std::vector<double> at0 = cached_load(L, m, moving.at(0), d.x, nodes);
  const std::uint64_t epoch = m.epoch;
  std::vector<double> carried = d.x;
  const Vec3 shift = moving.at(400).posed[0].centre - moving.at(0).posed[0].centre;
  ASSERT_GT(norm(shift), 0.5);
  for (int i = 0; i < nodes; ++i)
    for (int k = 0; k < 3; ++k) carried[3 * i + k] += shift[k];
  const std::vector<double> at400 = cached_load(L, m, moving.at(400), carried, nodes);
  EXPECT_EQ(m.epoch, epoch) << "a translation is not a new epoch";
  double s0 = 0;
  for (double q : at0) s0 = std::max(s0, std::abs(q));
  EXPECT_LT(largest_gap(at400, load(L, moving.at(400), carried, nodes)), 1e-9 * s0);

  // Turned: a new epoch, the exact field.
  FieldSource turning = dipole_source({0.5, 0, 2}, {0.5, 0.3, 0.5});
  turning.program.segments = {{1000, kPi / 2, false, 1, false, {}}};
  const FieldSources turns({turning});
  FieldCache t;
  t.enabled = true;
  t.reach = c.reach;
  t.points.resize(L.point_count());
  cached_load(L, t, turns.at(0), d.x, nodes);
  EXPECT_EQ(largest_gap(cached_load(L, t, turns.at(300), d.x, nodes), load(L, turns.at(300), d.x, nodes)), 0.0);
  EXPECT_EQ(t.epoch, 2u);
  // A checkpoint: the next evaluation samples afresh.
  t.stale = true;
  cached_load(L, t, turns.at(300), d.x, nodes);
  EXPECT_EQ(t.epoch, 3u);
}

TEST(FieldProgram, SegmentsTurnHoldRampAndMoveAndRepeat) {
  MotionProgram p;
  p.segments = {{6000, kPi, false, 1, false, {}}, {2000, 0, true, 0.5, true, {10, 0, 0}}};
  p.repeat = true;
  const MotionState own{0, 1, {0, 0, 0}};
  EXPECT_NEAR(motion_at(p, own, 3000).angle_rad, kPi / 2, 1e-15);
  const MotionState mid = motion_at(p, own, 7000);
  EXPECT_NEAR(mid.angle_rad, kPi, 1e-15);
  EXPECT_NEAR(mid.scale, 0.75, 1e-15);
  EXPECT_NEAR(mid.position.x, 5, 1e-12);
  const MotionState again = motion_at(p, own, 8000 + 3000);  // second cycle: the angle goes on
  EXPECT_NEAR(again.angle_rad, 1.5 * kPi, 1e-12);
  EXPECT_NEAR(again.scale, 1, 1e-15);
  MotionProgram t;
  t.table.time_ms = {0, 1000, 3000};
  t.table.scale = {0, 1, 1};
  t.table.angle_rad = {0, 0, 1};
  EXPECT_NEAR(motion_at(t, own, 500).scale, 0.5, 1e-15);
  EXPECT_NEAR(motion_at(t, own, 2000).angle_rad, 0.5, 1e-15);
  EXPECT_NEAR(motion_at(t, own, 9000).angle_rad, 1, 1e-15);  // held after the table
}

TEST(FieldProgram, AUniformFieldThatPausesEachHalfCycle) {
  FieldProgram f;
  f.magnitude_t = 0.02;
  f.initial_angle_rad = kPi / 2;
  f.clockwise = true;
  f.program.segments = {{6000, kPi, false, 1, false, {}}, {3000, 0, false, 1, false, {}}};
  f.program.repeat = true;
  EXPECT_NEAR(field_angle(f, 3000), 0, 1e-15);
  EXPECT_NEAR(field_angle(f, 7500), -kPi / 2, 1e-15);  // holding
  EXPECT_NEAR(field_angle(f, 12000), -kPi, 1e-12);
  EXPECT_NEAR(norm(field_vector(f, 7500)), 0.02, 1e-15);
}

TEST(FieldProgram, ASourcePosedByItsProgram) {
  FieldSource d = dipole_source({0, 0, 1}, {0, 0, -5});
  d.program.segments = {{1000, kPi / 2, false, 1, true, {4, 0, -5}}};  // turn +z toward -x... about -y
  d.start_ms = 100;
  const FieldSources sources({d});
  EXPECT_EQ(sources.at(50).count, 0) << "off before its start";
  const FieldSnapshot s = sources.at(1100);
  ASSERT_EQ(s.count, 1);
  // Moved to (4, 0, -5); the moment +z turned a quarter about -y: +z -> -x.
  const Vec3 x{4, 0, 0};
  const FieldValue v = s.sample(x);
  const FieldValue expected = source_field_local(dipole_source({-1, 0, 0}), x - Vec3{4, 0, -5});
  EXPECT_LT(rel(v.b, expected.b), 1e-12);
}

}  // namespace
}  // namespace metachron

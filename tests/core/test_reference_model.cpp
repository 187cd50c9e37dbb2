// The compiled model against the reference decks' files (docs/model.md §11, T1-T15).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <numeric>

#include "core/io_export.h"
#include "core/model/compile.h"
#include "core/mesh/hex8.h"
#include "core/solver/forces.h"
#include "reference.h"

namespace metachron {
namespace {
using testing::DeckOptions;
using testing::deck_scene;
using testing::ref;

struct Mesh {
  const char* lam;
  int nodes, elements, bonds, bond_types, atom_types;
  double rho_cilia, magnetic_zmax;
};
const Mesh kSingle{"single_cilium/cilium.lam", 567, 400, 5786, 75, 7, 2.39, INFINITY};
const Mesh kCarpet{"metachronal_antiplectic/carpet_8x1.lam", 3187, 1856, 28962, 158, 9, 4.0, 4.0};
const Mesh kRobot{"crawling/robot_20x1.lam", 7603, 4448, 69306, 158, 9, 3.0, 4.0};

class ReferenceMesh : public ::testing::TestWithParam<Mesh> {};

TEST_P(ReferenceMesh, T1_CountsAndConnectivity) {
  const Mesh& p = GetParam();
  REQUIRE_REFERENCE(ref(p.lam));
  const LammpsData d = read_lammps_data(ref(p.lam));
  EXPECT_EQ(d.mesh.node_count(), p.nodes);
  EXPECT_EQ(d.mesh.element_count(), p.elements);
  EXPECT_EQ(static_cast<int>(d.bonds.size()), p.bonds);
  EXPECT_EQ(static_cast<int>(d.bond_coeff_k.size()), p.bond_types);
  EXPECT_EQ(static_cast<int>(d.type_mass.size()), p.atom_types);
  for (int i = 0; i < d.mesh.node_count(); ++i) ASSERT_EQ(d.mesh.node_id[i], i + 1);  // contiguous ids
  EXPECT_NO_THROW(check_mesh(d.mesh));  // every hex right-handed with positive volume
}

TEST_P(ReferenceMesh, T2_T3_T4_SpringsFromShapeFunctions) {
  const Mesh& p = GetParam();
  REQUIRE_REFERENCE(ref(p.lam));
  const LammpsData d = read_lammps_data(ref(p.lam));
  std::vector<double> mu(d.mesh.element_count());
  for (int e = 0; e < d.mesh.element_count(); ++e) mu[e] = d.element_coeff[e].shear_modulus;
  const auto springs = derive_springs(d.mesh, mu);
  // T2: identical bond list (the file's rows are sorted by (i, j)).
  ASSERT_EQ(springs.size(), d.bonds.size());
  for (size_t b = 0; b < springs.size(); ++b) {
    ASSERT_EQ(springs[b].i, d.bonds[b].i) << "bond " << b + 1;
    ASSERT_EQ(springs[b].j, d.bonds[b].j) << "bond " << b + 1;
  }
  // T3: clustering reproduces every bond's type and coefficient.
  std::vector<double> k(springs.size());
  for (size_t b = 0; b < springs.size(); ++b) k[b] = springs[b].k;
  const Clustering c = cluster_uniquetol(k, 1e-3);
  ASSERT_EQ(c.representatives.size(), d.bond_coeff_k.size());
  double max_rep = 0, max_exact = 0, maxabs = 0;
  for (double v : k) maxabs = std::max(maxabs, std::abs(v));
  for (size_t b = 0; b < springs.size(); ++b) {
    ASSERT_EQ(c.cluster_of[b] + 1, d.bonds[b].type) << "bond " << b + 1;
    const double file_k = d.bond_coeff_k[d.bonds[b].type - 1];
    max_rep = std::max(max_rep, std::abs(c.representatives[c.cluster_of[b]] - file_k));
    max_exact = std::max(max_exact, std::abs(k[b] - file_k));
  }
  EXPECT_LE(max_rep, 5.1e-10);  // the file prints 9 decimals: half a unit is 5e-10
  // T4: unclustered coefficients lie within the clustering tolerance of the file's.
  EXPECT_LE(max_exact, 1e-3 * maxabs);
}

TEST_P(ReferenceMesh, T7_VolumesEqualFileV0) {
  const Mesh& p = GetParam();
  REQUIRE_REFERENCE(ref(p.lam));
  const LammpsData d = read_lammps_data(ref(p.lam));
  for (int e = 0; e < d.mesh.element_count(); ++e) {
    hex8::Nodes x;
    for (int a = 0; a < 8; ++a) x[a] = d.mesh.nodes[d.mesh.elements[e][a]];
    const double V = hex8::volume(x);
    ASSERT_NEAR(V, d.element_coeff[e].v0, 5e-10) << "element " << e + 1;
    ASSERT_NEAR(V, hex8::gauss_integrals(x).volume, 1e-12 * V);
  }
}

TEST_P(ReferenceMesh, T10_LumpedMassesAndTypes) {
  const Mesh& p = GetParam();
  REQUIRE_REFERENCE(ref(p.lam));
  const LammpsData d = read_lammps_data(ref(p.lam));
  std::vector<double> m(d.mesh.node_count(), 0.0);
  for (int e = 0; e < d.mesh.element_count(); ++e) {
    hex8::Nodes x;
    for (int a = 0; a < 8; ++a) x[a] = d.mesh.nodes[d.mesh.elements[e][a]];
    const double rho = d.mesh.centroid(e).z <= p.magnetic_zmax ? p.rho_cilia : 1.07;
    const auto gi = hex8::gauss_integrals(x);
    for (int a = 0; a < 8; ++a) m[d.mesh.elements[e][a]] += rho * gi.shape[a];
  }
  const Clustering c = cluster_uniquetol(m, 0.1);
  ASSERT_EQ(c.representatives.size(), d.type_mass.size());
  for (size_t t = 0; t < d.type_mass.size(); ++t) EXPECT_NEAR(c.representatives[t], d.type_mass[t], 5e-9);
  for (int i = 0; i < d.mesh.node_count(); ++i) ASSERT_EQ(c.cluster_of[i] + 1, d.atom_type[i]) << "node " << i + 1;
  // hybrid files: LAMMPS' rmass from diameter and density equals the type mass.
  const auto rm = d.node_masses();
  for (int i = 0; i < d.mesh.node_count(); ++i)
    ASSERT_NEAR(rm[i], d.type_mass[d.atom_type[i] - 1], 1e-9 * rm[i]);
}

INSTANTIATE_TEST_SUITE_P(Reference, ReferenceMesh, ::testing::Values(kSingle, kCarpet, kRobot),
                         [](const auto& info) {
                           return std::string(info.param.nodes == 567 ? "single" : info.param.nodes == 3187 ? "carpet" : "robot");
                         });

// T11 + T12: gravity and magnetic force files recomputed through the compiled model and the
// export convention (field 40 mT along +x), for every shared force file.
struct ForceCase {
  const char* lam;
  const char* prefix;  // <prefix>forcex.txt
  const char* gravity;
  double magnetization;  // A/m, so that M * 40 mT is the file's product
  double zmax;
  double theta0, step;   // alpha_i = theta0 + step * i
  int cilia;
};

class ForceFiles : public ::testing::TestWithParam<ForceCase> {};

TEST_P(ForceFiles, T11_T12_T13_RecomputedEqualFiles) {
  const ForceCase& p = GetParam();
  REQUIRE_REFERENCE(ref(p.lam));
  DeckOptions o;
  o.lam = ref(p.lam);
  o.magnetic_zmax = p.zmax;
  for (int i = 0; i < p.cilia; ++i) o.angles_deg.push_back(p.theta0 + p.step * i);
  o.magnetization = p.magnetization;
  o.field_t = kReferenceFieldT;
  Scene s = deck_scene(o);
  ASSERT_EQ(s.mesh.cilium_count(), p.cilia);
  const Model m = compile(s);
  const std::string dir = ::testing::TempDir() + "/export_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + p.prefix;
  const ExportedFiles out = export_lammps(s, m, dir);
  const std::string base = std::string(p.prefix);
  const auto want_x = atom_file_values(read_atom_file(testing::ref(base + "forcex.txt")), m.mesh, "forcex");
  const auto want_z = atom_file_values(read_atom_file(testing::ref(base + "forcez.txt")), m.mesh, "forcez");
  const auto got_x = atom_file_values(read_atom_file(out.forcex), m.mesh, "export");
  const auto& q = m.magnetic.weight();
  for (int i = 0; i < m.node_count; ++i) {
    ASSERT_NEAR(q[i] * kReferenceFieldT, want_x[i], 1e-9) << "node " << i + 1;
    ASSERT_NEAR(got_x[i], want_x[i], 1e-9) << "node " << i + 1;  // as written (%15.10f)
    ASSERT_EQ(want_z[i], 0.0);
  }
  const auto want_g = atom_file_values(read_atom_file(testing::ref(p.gravity)), m.mesh, "gravity");
  for (int i = 0; i < m.node_count; ++i) ASSERT_NEAR(m.gravity_force[3 * i + 2], want_g[i], 1e-10) << i + 1;
  // T13: per cilium, zero net force and torque_y = V (M B) sin(alpha) for a field along +x.
  const double MB = p.magnetization * kReferenceFieldT * 1e-3;  // kPa
  for (int c = 0; c < p.cilia; ++c) {
    double sum = 0, torque = 0, vol = 0;
    for (int i : m.cilia[c].nodes) {
      sum += want_x[i];
      torque += m.mesh.nodes[i].z * want_x[i];
    }
    for (int e = 0; e < m.mesh.element_count(); ++e)
      if (m.mesh.element_part[e] == c) vol += m.volume.elements()[e].v0;
    const double alpha = (p.theta0 + p.step * c) * std::numbers::pi / 180;
    EXPECT_NEAR(sum, 0.0, 1e-8);
    EXPECT_NEAR(torque, vol * MB * std::sin(alpha), 1e-7 + 1e-6 * vol * MB) << "cilium " << c + 1;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Reference, ForceFiles,
    ::testing::Values(
        ForceCase{"single_cilium/cilium.lam", "single_cilium/angle0_", "single_cilium/gravity.txt", 20000, INFINITY, 0, 0, 1},
        ForceCase{"single_cilium/cilium.lam", "single_cilium/angle90_", "single_cilium/gravity.txt", 20000, INFINITY, 90, 0, 1},
        ForceCase{"metachronal_antiplectic/carpet_8x1.lam", "metachronal_antiplectic/", "metachronal_antiplectic/gravity.txt", 40000, 4.0, 225, -42.5, 8},
        ForceCase{"crawling/robot_20x1.lam", "crawling/anti_0d_", "crawling/gravity.txt", 40000, 4.0, 90, 0, 20},
        ForceCase{"crawling/robot_20x1.lam", "crawling/anti_6d_", "crawling/gravity.txt", 40000, 4.0, 90, -30, 20},
        ForceCase{"crawling/robot_20x1.lam", "crawling/sym_6d_", "crawling/gravity.txt", 40000, 4.0, 0, 30, 20}),
    [](const auto& info) {
      std::string s = info.param.prefix;
      for (char& ch : s) {
        if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return s;
    });

// T14: residual force at the reference state with the file's (clustered) coefficients.
double max_residual(const Model& m, double* rms = nullptr) {
  ForceWorkspace ws(m);
  std::vector<double> x(3 * m.node_count), f(3 * m.node_count);
  for (int i = 0; i < m.node_count; ++i)
    for (int d = 0; d < 3; ++d) x[3 * i + d] = m.mesh.nodes[i][d];
  internal_forces(m, ws, x.data(), f.data());
  // T14's figures are per component (docs/model.md §11): max |f_i,d| and rms over all 3N.
  double mx = 0, ss = 0;
  for (double q : f) {
    mx = std::max(mx, std::abs(q));
    ss += q * q;
  }
  if (rms) *rms = std::sqrt(ss / f.size());
  return mx;
}

TEST(ReferenceModel, T14_ResidualAtReference) {
  REQUIRE_REFERENCE(ref(kCarpet.lam));
  DeckOptions o;
  o.lam = ref(kCarpet.lam);
  o.magnetic_zmax = 4.0;
  o.angles_deg = {0};
  double rms = 0;
  EXPECT_NEAR(max_residual(compile(deck_scene(o)), &rms), 0.04392, 1e-4);
  EXPECT_NEAR(rms, 0.0123, 1e-4);
  o.lam = ref(kSingle.lam);
  o.magnetic_zmax = INFINITY;
  EXPECT_NEAR(max_residual(compile(deck_scene(o))), 0.00106, 1e-5);
  // Exact (derived) coefficients: stress-free to the file's print precision.
  o.file_coefficients = false;
  EXPECT_LT(max_residual(compile(deck_scene(o))), 2e-5);
}

// T15: largest frequency of the linearised, unconstrained lattice with the file masses.
TEST(ReferenceModel, T15_OmegaMax) {
  struct C { Mesh mesh; double omega; };
  for (const C& c : {C{kSingle, 597.0}, C{kCarpet, 341.4}, C{kRobot, 470.2}}) {
    REQUIRE_REFERENCE(ref(c.mesh.lam));
    DeckOptions o;
    o.lam = ref(c.mesh.lam);
    o.magnetic_zmax = c.mesh.magnetic_zmax;
    o.angles_deg = {0};
    const Model m = compile(deck_scene(o));
    EXPECT_NEAR(2.0 / m.stable_time_step, c.omega, 0.01 * c.omega) << c.mesh.lam;
    if (c.mesh.nodes == kRobot.nodes) {
      EXPECT_GE(m.time_step, 5 * 3e-4);  // >= 5x the deck's 0.3 us
    }
  }
}

}  // namespace
}  // namespace metachron

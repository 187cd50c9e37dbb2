// The implicit solver's split factorization (core/solver/split_ldlt.h): the cut through the body
// (bisect_nodes) must leave two uncoupled halves and a small separator, and the factorization
// must solve like a dense one, with the same bits at one and two threads. The tangent's
// assembly and product (core/solver/tangent_matrix.h) must not depend on the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "core/mesh/generators.h"
#include "core/model/compile.h"
#include "core/solver/split_ldlt.h"
#include "core/solver/tangent_factor.h"
#include "core/solver/tangent_matrix.h"
#include "reference.h"

namespace metachron {
namespace {

// Node graph of a hex mesh: nodes that share an element (CSR, without the node itself).
void element_graph(const std::vector<Hex>& elements, int n, std::vector<int>& start, std::vector<int>& nbr) {
  std::vector<std::set<int>> adj(n);
  for (const auto& e : elements)
    for (int a : e)
      for (int b : e)
        if (a != b) adj[a].insert(b);
  start.assign(n + 1, 0);
  nbr.clear();
  for (int a = 0; a < n; ++a) {
    nbr.insert(nbr.end(), adj[a].begin(), adj[a].end());
    start[a + 1] = static_cast<int>(nbr.size());
  }
}

// A bar of nx x ny x nz nodes (unit spacing) as hex elements.
struct Bar {
  std::vector<Vec3> nodes;
  std::vector<Hex> elements;
};
Bar make_bar(int nx, int ny, int nz) {
  Bar b;
  auto id = [&](int i, int j, int k) { return (k * ny + j) * nx + i; };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) b.nodes.push_back(Vec3(i, j, k));
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        b.elements.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                              id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
      }
  return b;
}

// A symmetric tangent-like matrix on the node graph (3 dofs per node, full storage): weighted
// graph Laplacian blocks plus a diagonal shift (negative: indefinite but nonsingular).
Eigen::SparseMatrix<double> graph_matrix(const std::vector<int>& start, const std::vector<int>& nbr, double shift) {
  const int n = static_cast<int>(start.size()) - 1;
  std::vector<Eigen::Triplet<double>> t;
  for (int a = 0; a < n; ++a) {
    double deg = 0;
    for (int q = start[a]; q < start[a + 1]; ++q) {
      const int b = nbr[q];
      const double w = 1.0 + 0.1 * ((a + b) % 5);
      deg += w;
      for (int d = 0; d < 3; ++d) t.emplace_back(3 * a + d, 3 * b + d, -w);
      t.emplace_back(3 * a, 3 * b + 1, 0.05), t.emplace_back(3 * a + 1, 3 * b, 0.05);  // some coupling
    }
    for (int d = 0; d < 3; ++d) t.emplace_back(3 * a + d, 3 * a + d, deg + shift + 0.01 * d);
  }
  Eigen::SparseMatrix<double> A(3 * n, 3 * n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

std::vector<std::uint8_t> dofs_of(const std::vector<std::uint8_t>& node) {
  std::vector<std::uint8_t> d(3 * node.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = node[i / 3];
  return d;
}

TEST(SplitLDLT, BisectsABarThroughOnePlaneOfNodes) {
  const Bar bar = make_bar(20, 3, 3);
  std::vector<int> start, nbr;
  element_graph(bar.elements, static_cast<int>(bar.nodes.size()), start, nbr);
  const auto part = bisect_nodes(bar.nodes, start, nbr);
  int count[3] = {0, 0, 0};
  for (auto p : part) ++count[p];
  EXPECT_EQ(count[2], 9);                  // one 3 x 3 plane across the long axis
  EXPECT_LE(std::abs(count[0] - count[1]), 9);  // the middle plane
  for (int a = 0; a < static_cast<int>(part.size()); ++a)
    for (int q = start[a]; q < start[a + 1]; ++q)
      EXPECT_FALSE((part[a] == 0 && part[nbr[q]] == 1) || (part[a] == 1 && part[nbr[q]] == 0)) << a << " " << nbr[q];
  // A cube has no cut under 10 % of its nodes: no split.
  const Bar cube = make_bar(4, 4, 4);
  element_graph(cube.elements, 64, start, nbr);
  const auto none = bisect_nodes(cube.nodes, start, nbr);
  EXPECT_TRUE(std::all_of(none.begin(), none.end(), [](std::uint8_t p) { return p == 0; }));
}

TEST(SplitLDLT, CutsACarpetsSubstrateBetweenTheMiddleCilia) {
  CarpetParams p;  // the paper's 8 cilia in a row
  const GeneratedMesh g = generate_carpet(p);
  std::vector<int> start, nbr;
  element_graph(g.mesh.elements, g.mesh.node_count(), start, nbr);
  const auto part = bisect_nodes(g.mesh.nodes, start, nbr);
  int count[3] = {0, 0, 0};
  for (auto v : part) ++count[v];
  ASSERT_GT(count[2], 0);
  EXPECT_LT(count[2], g.mesh.node_count() / 20);
  EXPECT_NEAR(count[0], count[1], 0.1 * g.mesh.node_count());
  // The separator lies in the substrate (below the cilia roots), between cilia 4 and 5.
  const double mid_x = 0.5 * (g.root_centres[3].x + g.root_centres[4].x);
  for (int a = 0; a < g.mesh.node_count(); ++a) {
    if (part[a] != 2) continue;
    EXPECT_LE(g.mesh.nodes[a].z, g.root_centres[0].z + 1e-9);
    EXPECT_NEAR(g.mesh.nodes[a].x, mid_x, p.pitch / 2);
  }
}

TEST(SplitLDLT, SolvesLikeADenseFactorizationWithTheSameBitsOnTwoThreads) {
  const Bar bar = make_bar(16, 3, 2);
  const int n = static_cast<int>(bar.nodes.size());
  std::vector<int> start, nbr;
  element_graph(bar.elements, n, start, nbr);
  const auto part = dofs_of(bisect_nodes(bar.nodes, start, nbr));
  ASSERT_TRUE(std::count(part.begin(), part.end(), 2) > 0);
  for (double shift : {0.5, -0.37}) {  // positive definite, then indefinite
    const Eigen::SparseMatrix<double> A = graph_matrix(start, nbr, shift);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -1.0, 2.0);
    const Eigen::VectorXd exact = Eigen::MatrixXd(A).fullPivLu().solve(b);
    Eigen::VectorXd x1(A.rows()), x2(A.rows()), xu(A.rows());
    SplitLDLT<double> split, unsplit;
    split.analyze(A, part);
    unsplit.analyze(A, {});
    EXPECT_GT(split.separator_size(), 0);
    EXPECT_EQ(unsplit.separator_size(), 0);
    ASSERT_TRUE(split.factorize(A, 1));
    split.solve(b.data(), x1.data(), 1);
    ASSERT_TRUE(split.factorize(A, 2));
    split.solve(b.data(), x2.data(), 2);
    ASSERT_TRUE(unsplit.factorize(A, 2));
    unsplit.solve(b.data(), xu.data(), 2);
    EXPECT_LE((x1 - exact).norm(), 1e-10 * exact.norm()) << shift;
    EXPECT_LE((xu - exact).norm(), 1e-10 * exact.norm()) << shift;
    EXPECT_EQ(x1, x2) << "thread count changed the arithmetic (shift " << shift << ")";
    // Single precision through the wrapper: the rounding of float, nothing worse.
    TangentFactor f1(true, part, 1), f2(true, part, 2);
    ASSERT_TRUE(f1.factorize(A));
    ASSERT_TRUE(f2.factorize(A));
    Eigen::VectorXd s1, s2;
    f1.solve(b, s1);
    f2.solve(b, s2);
    EXPECT_LE((s1 - exact).norm(), 1e-4 * exact.norm());
    EXPECT_EQ(s1, s2);
  }
}

TEST(TangentMatrix, AssemblyAndProductDoNotDependOnTheThreadCount) {
  REQUIRE_REFERENCE(testing::ref("single_cilium/cilium.lam"));
  testing::DeckOptions o;
  o.lam = testing::ref("single_cilium/cilium.lam");
  o.angles_deg = {90};
  o.clamp_zmax = 1.0;
  const Model m = compile(testing::deck_scene(o));
  std::vector<double> x(3 * m.node_count), v(3 * m.node_count), blocks(9 * m.node_count);
  for (int i = 0; i < m.node_count; ++i)
    for (int d = 0; d < 3; ++d) {
      x[3 * i + d] = m.reference[i][d] * (1 + 0.01 * d) + 0.003 * std::sin(i + d);  // deformed
      v[3 * i + d] = std::cos(0.7 * i + d);
    }
  for (int k = 0; k < 9 * m.node_count; k += 9) blocks[k] = blocks[k + 4] = blocks[k + 8] = 0.25;
  TangentMatrix one(m), two(m);
  one.assemble(m, x.data(), 3.0, blocks.data(), 1);
  two.assemble(m, x.data(), 3.0, blocks.data(), 2);
  const auto& A = one.matrix();
  ASSERT_EQ(A.nonZeros(), two.matrix().nonZeros());
  EXPECT_TRUE(std::equal(A.valuePtr(), A.valuePtr() + A.nonZeros(), two.matrix().valuePtr()));
  // Symmetric (the product reads columns as rows).
  const Eigen::SparseMatrix<double> At = A.transpose();
  EXPECT_LE((Eigen::SparseMatrix<double>(A - At)).norm(), 1e-12 * A.norm());
  Eigen::VectorXd p1(A.rows()), p2(A.rows());
  one.multiply(v.data(), p1.data(), 1);
  two.multiply(v.data(), p2.data(), 2);
  const Eigen::VectorXd want = A * Eigen::Map<const Eigen::VectorXd>(v.data(), A.rows());
  EXPECT_LE((p1 - want).norm(), 1e-12 * want.norm());
  EXPECT_EQ(p1, p2);
}

}  // namespace
}  // namespace metachron

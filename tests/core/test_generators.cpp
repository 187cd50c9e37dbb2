// Native hex8 generators (core/mesh/generators.h): counts, element quality, volume,
// conformity (no hanging nodes), numbering and parameter validation.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "core/mesh/generators.h"
#include "core/mesh/hex8.h"

namespace metachron {
namespace {

hex8::Nodes element_nodes(const HexMesh& m, int e) {
  hex8::Nodes x;
  for (int a = 0; a < 8; ++a) x[a] = m.nodes[m.elements[e][a]];
  return x;
}

Vec3 element_centroid(const HexMesh& m, int e) {
  Vec3 c;
  for (int n : m.elements[e]) c += m.nodes[n];
  return c * 0.125;
}

// Sum of exact element volumes; fails on any element with a non-positive Jacobian.
double checked_volume(const HexMesh& m) {
  double v = 0;
  for (int e = 0; e < m.element_count(); ++e) {
    const auto x = element_nodes(m, e);
    const auto gi = hex8::gauss_integrals(x);
    EXPECT_GT(gi.min_det_j, 0.0) << "element " << e;
    EXPECT_GT(hex8::min_corner_jacobian(x), 0.0) << "element " << e;
    v += gi.volume;
  }
  return v;
}

double min_node_distance(const HexMesh& m) {
  std::vector<Vec3> p = m.nodes;
  std::sort(p.begin(), p.end(), [](const Vec3& a, const Vec3& b) { return a.x < b.x; });
  double best = INFINITY;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size() && p[j].x - p[i].x < best; ++j)
      best = std::min(best, norm(p[j] - p[i]));
  return best;
}

// Faces of a hex, each listed counter-clockwise seen from outside (outward normal).
constexpr int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                              {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

// Every face is shared by at most two hexes; the faces used once form a closed, consistently
// oriented surface (each directed edge exactly once, with its reverse once). A hanging node
// or a non-conforming junction breaks one of these.
void expect_conforming(const HexMesh& m) {
  std::map<std::array<int, 4>, std::vector<std::array<int, 4>>> faces;
  for (const Hex& h : m.elements)
    for (const auto& f : kFaces) {
      std::array<int, 4> cyc{h[f[0]], h[f[1]], h[f[2]], h[f[3]]};
      std::array<int, 4> key = cyc;
      std::sort(key.begin(), key.end());
      faces[key].push_back(cyc);
    }
  std::map<std::pair<int, int>, int> directed;
  for (const auto& [key, uses] : faces) {
    ASSERT_LE(uses.size(), 2u) << "face shared by " << uses.size() << " hexes";
    if (uses.size() == 2) continue;
    for (int i = 0; i < 4; ++i) ++directed[{uses[0][i], uses[0][(i + 1) % 4]}];
  }
  for (const auto& [edge, count] : directed) {
    ASSERT_EQ(count, 1) << "boundary edge " << edge.first << "-" << edge.second;
    ASSERT_EQ(directed.count({edge.second, edge.first}), 1u)
        << "open boundary edge " << edge.first << "-" << edge.second;
  }
}

void expect_all_nodes_used(const HexMesh& m) {
  std::vector<char> used(m.nodes.size(), 0);
  for (const Hex& h : m.elements)
    for (int n : h) {
      ASSERT_GE(n, 0);
      ASSERT_LT(n, m.node_count());
      used[n] = 1;
    }
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
}

// Full structural check of a generated mesh against its parameters' predicted counts.
void expect_valid_mesh(const GeneratedMesh& g, const MeshCounts& predicted) {
  const HexMesh& m = g.mesh;
  EXPECT_EQ(m.node_count(), predicted.nodes);
  EXPECT_EQ(m.element_count(), predicted.elements);
  ASSERT_EQ(m.element_part.size(), m.elements.size());
  EXPECT_TRUE(m.node_id.empty());
  expect_all_nodes_used(m);
  EXPECT_GT(min_node_distance(m), 1e-9);
  expect_conforming(m);
}

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

// Polygon-vs-circle area ratio: the only volume discretisation error (outer nodes on the circle).
double polygon_ratio(int around) {
  const double t = 2 * std::numbers::pi / around;
  return std::sin(t) / t;
}

// The conformity check itself: a cube against two half cubes (hanging nodes on the shared
// face) must fail, the same three boxes without the split must pass.
void add_box(HexMesh& m, std::map<std::array<double, 3>, int>& ids, Vec3 lo, Vec3 hi) {
  Hex h;
  for (int a = 0; a < 8; ++a) {
    const Vec3 p{hex8::kSign[a][0] < 0 ? lo.x : hi.x, hex8::kSign[a][1] < 0 ? lo.y : hi.y,
                 hex8::kSign[a][2] < 0 ? lo.z : hi.z};
    const auto [it, fresh] = ids.try_emplace({p.x, p.y, p.z}, m.node_count());
    if (fresh) m.nodes.push_back(p);
    h[a] = it->second;
  }
  m.elements.push_back(h);
  m.element_part.push_back(0);
}

HexMesh boxes_with_hanging_nodes(bool split) {
  HexMesh m;
  std::map<std::array<double, 3>, int> ids;
  add_box(m, ids, {0, 0, 0}, {1, 1, 1});
  if (split) {
    add_box(m, ids, {1, 0, 0}, {2, 0.5, 1});
    add_box(m, ids, {1, 0.5, 0}, {2, 1, 1});
  } else {
    add_box(m, ids, {1, 0, 0}, {2, 1, 1});
  }
  return m;
}

void check_split_boxes() { expect_conforming(boxes_with_hanging_nodes(true)); }

TEST(Generators, ConformityCheckDetectsHangingNodes) {
  expect_conforming(boxes_with_hanging_nodes(false));
  EXPECT_FATAL_FAILURE(check_split_boxes(), "boundary edge");
}

// ---- single cilium ---------------------------------------------------------------------------

TEST(Generators, SingleCiliumDefaultCounts) {
  const SingleCiliumParams p;
  const auto cs = meshgen::cross_section(p.diameter, p.mesh_size);
  // pi * 0.8 / 0.2 = 12.6 -> 12 around (m = 3), one ring, 20 layers of 0.2 mm.
  EXPECT_EQ(cs.around, 12);
  EXPECT_EQ(cs.per_side, 3);
  EXPECT_EQ(cs.rings, 1);
  EXPECT_EQ(cs.nodes(), 28);  // 4x4 centre grid + 12 on the circle
  EXPECT_EQ(cs.quads(), 21);  // 9 + 12
  const GeneratedMesh g = generate_single_cilium(p);
  EXPECT_EQ(g.mesh.node_count(), 588);  // 28 x 21 planes
  EXPECT_EQ(g.mesh.element_count(), 420);
  expect_valid_mesh(g, predicted_counts(p));
  for (int part : g.mesh.element_part) EXPECT_EQ(part, 0);
}

TEST(Generators, SingleCiliumGeometry) {
  const SingleCiliumParams p;
  const GeneratedMesh g = generate_single_cilium(p);
  const double r = 0.5 * p.diameter;
  ASSERT_EQ(g.root_nodes.size(), 1u);
  ASSERT_EQ(g.tip_nodes.size(), 1u);
  EXPECT_EQ(g.root_nodes[0].size(), 28u);
  EXPECT_EQ(g.tip_nodes[0].size(), 28u);
  for (int n : g.root_nodes[0]) EXPECT_EQ(g.mesh.nodes[n].z, 0.0);
  for (int n : g.tip_nodes[0]) EXPECT_EQ(g.mesh.nodes[n].z, p.length);
  int on_circle = 0;
  for (const Vec3& x : g.mesh.nodes) {
    const double rho = std::hypot(x.x, x.y);
    EXPECT_LE(rho, r + 1e-12);
    EXPECT_GE(x.z, 0.0);
    EXPECT_LE(x.z, p.length);
    if (std::abs(rho - r) < 1e-12) ++on_circle;
  }
  EXPECT_EQ(on_circle, 12 * 21);
}

TEST(Generators, SingleCiliumVolume) {
  const SingleCiliumParams p;
  const GeneratedMesh g = generate_single_cilium(p);
  const auto cs = meshgen::cross_section(p.diameter, p.mesh_size);
  const double v = checked_volume(g.mesh);
  // Exact: the 12-gon prism. Analytic: pi r^2 L, short by at most 1 - sin(2pi/n)/(2pi/n).
  EXPECT_LT(relative(v, cs.polygon_area() * p.length), 1e-12);
  const double cylinder = std::numbers::pi * 0.16 * p.length;
  EXPECT_LE(cylinder - v, (1 - polygon_ratio(12)) * cylinder + 1e-12);
  EXPECT_GE(cylinder - v, 0.0);
}

TEST(Generators, SingleCiliumFineAndCoarse) {
  for (double h : {0.04, 0.1, 0.8}) {  // diameter/20 .. diameter
    SingleCiliumParams p;
    p.mesh_size = h;
    p.length = 2.0;
    const GeneratedMesh g = generate_single_cilium(p);
    const auto cs = meshgen::cross_section(p.diameter, h);
    EXPECT_EQ(cs.around % 4, 0);
    EXPECT_GE(cs.around, 8);
    EXPECT_EQ(g.mesh.node_count(), predicted_counts(p).nodes);
    EXPECT_LT(relative(checked_volume(g.mesh), cs.polygon_area() * p.length), 1e-12) << h;
    if (g.mesh.element_count() < 5000) expect_valid_mesh(g, predicted_counts(p));
  }
}

// ---- carpets ---------------------------------------------------------------------------------

double slab_volume(const CarpetParams& p) {
  const double y = p.rows == 1 ? p.substrate_width : p.rows * p.pitch;
  return (2 * p.substrate_margin + p.cilia_count * p.pitch) * y * p.substrate_thickness;
}

// Volume is exact (slab + polygon prisms) and within the polygon bound of the cylinders.
void expect_carpet_volume(const GeneratedMesh& g, const CarpetParams& p) {
  const auto cs = meshgen::cross_section(p.cilium_diameter, p.mesh_size);
  const double cilia = static_cast<double>(p.cilia_count) * p.rows;
  const double v = checked_volume(g.mesh);
  const double exact = slab_volume(p) + cilia * cs.polygon_area() * p.cilium_length;
  EXPECT_LT(relative(v, exact), 1e-11);
  const double r = 0.5 * p.cilium_diameter;
  const double cylinders = cilia * std::numbers::pi * r * r * p.cilium_length;
  const double analytic = slab_volume(p) + cylinders;
  EXPECT_LE(std::abs(v - analytic), (1 - polygon_ratio(cs.around)) * cylinders + 1e-9);
}

// Cilia numbered by increasing x then y; each cilium's elements surround its root centre.
void expect_cilia_layout(const GeneratedMesh& g, const CarpetParams& p) {
  const int cilia = p.cilia_count * p.rows;
  ASSERT_EQ(static_cast<int>(g.root_centres.size()), cilia);
  ASSERT_EQ(static_cast<int>(g.root_nodes.size()), cilia);
  ASSERT_EQ(static_cast<int>(g.tip_nodes.size()), cilia);
  for (int c = 1; c < cilia; ++c) {
    const Vec3 &a = g.root_centres[c - 1], &b = g.root_centres[c];
    EXPECT_TRUE(a.x < b.x || (a.x == b.x && a.y < b.y)) << c;
  }
  std::vector<int> per_part(cilia, 0);
  for (int e = 0; e < g.mesh.element_count(); ++e) {
    const int part = g.mesh.element_part[e];
    const Vec3 x = element_centroid(g.mesh, e);
    if (part == kSubstratePart) {
      EXPECT_TRUE(g.substrate_box.contains(x)) << e;
      continue;
    }
    ASSERT_GE(part, 0);
    ASSERT_LT(part, cilia);
    ++per_part[part];
    const Vec3& c = g.root_centres[part];
    EXPECT_LT(std::hypot(x.x - c.x, x.y - c.y), 0.5 * p.cilium_diameter) << e;
    EXPECT_FALSE(g.substrate_box.contains(x, -1e-12)) << e;
  }
  const auto cs = meshgen::cross_section(p.cilium_diameter, p.mesh_size);
  const long long layers = meshgen::layer_count(p.cilium_length, p.mesh_size);
  for (int c = 0; c < cilia; ++c) EXPECT_EQ(per_part[c], cs.quads() * layers);
}

// Roots are slab nodes on the face toward the cilia; tips are at the far end.
void expect_roots_and_tips(const GeneratedMesh& g, const CarpetParams& p) {
  const bool upright = p.orientation == CarpetParams::kUprightClamped;
  const double root_z = upright ? 0.0 : p.cilium_length;
  const double tip_z = upright ? p.cilium_length : 0.0;
  const auto& face = upright ? g.substrate_top_nodes : g.substrate_bottom_nodes;
  const std::set<int> face_set(face.begin(), face.end());
  const auto cs = meshgen::cross_section(p.cilium_diameter, p.mesh_size);
  for (size_t c = 0; c < g.root_nodes.size(); ++c) {
    EXPECT_EQ(static_cast<long long>(g.root_nodes[c].size()), cs.nodes());
    EXPECT_EQ(static_cast<long long>(g.tip_nodes[c].size()), cs.nodes());
    for (int n : g.root_nodes[c]) {
      EXPECT_EQ(g.mesh.nodes[n].z, root_z);
      EXPECT_EQ(face_set.count(n), 1u) << "root node " << n << " is not a slab node";
    }
    for (int n : g.tip_nodes[c]) EXPECT_EQ(g.mesh.nodes[n].z, tip_z);
  }
  double zmin = INFINITY, zmax = -INFINITY;
  for (const Vec3& x : g.mesh.nodes) {
    zmin = std::min(zmin, x.z);
    zmax = std::max(zmax, x.z);
  }
  EXPECT_EQ(zmin, upright ? -p.substrate_thickness : 0.0);
  EXPECT_DOUBLE_EQ(zmax, upright ? p.cilium_length : p.cilium_length + p.substrate_thickness);
  for (int n : g.substrate_bottom_nodes) EXPECT_EQ(g.mesh.nodes[n].z, g.substrate_box.lo.z);
  for (int n : g.substrate_top_nodes) EXPECT_EQ(g.mesh.nodes[n].z, g.substrate_box.hi.z);
}

void expect_valid_carpet(const CarpetParams& p) {
  ASSERT_EQ(validate(p), "");
  const GeneratedMesh g = generate_carpet(p);
  expect_valid_mesh(g, predicted_counts(p));
  expect_carpet_volume(g, p);
  expect_cilia_layout(g, p);
  expect_roots_and_tips(g, p);
}

TEST(Generators, CarpetDefaultCounts) {
  const CarpetParams p;
  const auto plan = meshgen::carpet_plan(p);
  // Cross-section: 8 around (m = 2), 1 ring: 17 nodes, 12 quads. Root cell 0.8 + 2 x 0.2 mm,
  // one ring out to it.
  EXPECT_EQ(plan.cs.nodes(), 17);
  EXPECT_DOUBLE_EQ(plan.cell_half, 0.6);
  EXPECT_EQ(plan.cs.quads(), 12);
  EXPECT_EQ(plan.cell_rings, 1);
  EXPECT_EQ(plan.axis_nodes_x(), 84);  // 9 + 8 x 2 + 7 x 7 + 9 intervals
  EXPECT_EQ(plan.axis_nodes_y(), 11);  // 4 + 2 + 4
  EXPECT_EQ(plan.plane_nodes(), 1052);
  EXPECT_EQ(plan.plane_quads(), 958);
  EXPECT_EQ(plan.slab_layers, 2);
  EXPECT_EQ(plan.cilium_layers, 10);
  const GeneratedMesh g = generate_carpet(p);
  EXPECT_EQ(g.mesh.node_count(), 4516);     // 3 x 1052 slab + 8 x 10 x 17 cilia
  EXPECT_EQ(g.mesh.element_count(), 2876);  // 2 x 958 slab + 8 x 10 x 12 cilia
  EXPECT_EQ(std::set<int>(g.mesh.element_part.begin(), g.mesh.element_part.end()),
            (std::set<int>{kSubstratePart, 0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(g.substrate_box.hi.x, 36.0);
  EXPECT_EQ(g.substrate_box.hi.y, 4.0);
  for (int c = 0; c < 8; ++c) {
    EXPECT_DOUBLE_EQ(g.root_centres[c].x, 4.0 + 4.0 * c);
    EXPECT_DOUBLE_EQ(g.root_centres[c].y, 2.0);
  }
}

TEST(Generators, CarpetDefaultIsValid) { expect_valid_carpet(CarpetParams{}); }

TEST(Generators, CarpetInvertedOnFloor) {
  CarpetParams p;
  p.orientation = CarpetParams::kInvertedOnFloor;
  expect_valid_carpet(p);
  const GeneratedMesh g = generate_carpet(p);
  EXPECT_EQ(g.substrate_box.lo.z, p.cilium_length);
  EXPECT_EQ(g.mesh.element_count(), predicted_counts(CarpetParams{}).elements);
}

TEST(Generators, CarpetTwoDimensional) {
  CarpetParams p;
  p.cilia_count = 4;
  p.rows = 3;
  p.cilium_length = 2.0;
  expect_valid_carpet(p);
  const GeneratedMesh g = generate_carpet(p);
  EXPECT_DOUBLE_EQ(g.substrate_box.hi.y, 12.0);
  EXPECT_DOUBLE_EQ(g.root_centres[0].y, 2.0);
  EXPECT_DOUBLE_EQ(g.root_centres[2].y, 10.0);
  EXPECT_DOUBLE_EQ(g.root_centres[3].x, 8.0);  // cilium 3 = column 1, row 0
  p.orientation = CarpetParams::kInvertedOnFloor;
  expect_valid_carpet(p);
}

TEST(Generators, CarpetTouchingCellsAndNoMargin) {
  // pitch < 1.3 d: the root cells fill the pitch and touch (no strip between them).
  CarpetParams p;
  p.cilia_count = 3;
  p.rows = 2;
  p.pitch = 0.9;
  p.substrate_margin = 0.0;
  p.cilium_length = 1.2;
  p.mesh_size = 0.2;
  expect_valid_carpet(p);
  // Narrow single-row slab: the cell spans the width.
  CarpetParams q;
  q.cilia_count = 2;
  q.substrate_width = 0.9;
  expect_valid_carpet(q);
}

TEST(Generators, CarpetFinerCrossSections) {
  for (double h : {0.05, 0.1, 0.27}) {
    CarpetParams p;
    p.cilia_count = 2;
    p.rows = 2;
    p.cilium_length = 1.0;
    p.substrate_thickness = 0.3;
    p.substrate_width = 3.0;
    p.pitch = 2.0;
    p.substrate_margin = 0.5;
    p.mesh_size = h;
    expect_valid_carpet(p);
  }
}

// ---- validation ------------------------------------------------------------------------------

void expect_rejected(const CarpetParams& p, const std::string& word) {
  const std::string e = validate(p);
  EXPECT_NE(e.find(word), std::string::npos) << "reason: '" << e << "', expected '" << word << "'";
  EXPECT_THROW(generate_carpet(p), std::invalid_argument);
}

TEST(Generators, ValidationAcceptsDefaults) {
  EXPECT_EQ(validate(SingleCiliumParams{}), "");
  EXPECT_EQ(validate(CarpetParams{}), "");
}

TEST(Generators, ValidationRejectsBadCarpets) {
  auto with = [](auto edit) {
    CarpetParams p;
    edit(p);
    return p;
  };
  expect_rejected(with([](CarpetParams& p) { p.cilia_count = 0; }), "cilia_count = 0");
  expect_rejected(with([](CarpetParams& p) { p.cilia_count = 201; }), "1..200");
  expect_rejected(with([](CarpetParams& p) { p.rows = 51; }), "rows = 51");
  expect_rejected(with([](CarpetParams& p) { p.pitch = 0.8; }), "pitch");
  expect_rejected(with([](CarpetParams& p) { p.pitch = 0.8; }), "overlap");
  expect_rejected(with([](CarpetParams& p) { p.substrate_width = 0.5; }), "substrate_width");
  expect_rejected(with([](CarpetParams& p) { p.cilium_length = -1; }), "cilium_length");
  expect_rejected(with([](CarpetParams& p) { p.cilium_diameter = 1000; }), "< 1000 mm");
  expect_rejected(with([](CarpetParams& p) { p.substrate_thickness = 0; }), "substrate_thickness");
  expect_rejected(with([](CarpetParams& p) { p.substrate_margin = -0.1; }), "substrate_margin");
  expect_rejected(with([](CarpetParams& p) { p.mesh_size = NAN; }), "mesh_size");
  expect_rejected(with([](CarpetParams& p) { p.mesh_size = 0.01; }), "cilium_diameter/20");
  expect_rejected(with([](CarpetParams& p) { p.mesh_size = 0.9; }), "mesh_size");
  expect_rejected(with([](CarpetParams& p) {
                    p.cilia_count = 200;
                    p.rows = 50;
                  }),
                  "nodes, limit 200000");
  // Raising the limit admits the same carpet (checked without building it).
  CarpetParams big = with([](CarpetParams& p) {
    p.cilia_count = 200;
    p.rows = 50;
  });
  big.max_nodes = 100000000;
  EXPECT_EQ(validate(big), "");
}

TEST(Generators, ValidationRejectsBadSingleCilia) {
  SingleCiliumParams p;
  p.mesh_size = 0.01;
  EXPECT_NE(validate(p).find("diameter/20 = 0.04 mm"), std::string::npos) << validate(p);
  EXPECT_THROW(generate_single_cilium(p), std::invalid_argument);
  p = {};
  p.length = 0;
  EXPECT_NE(validate(p).find("length = 0 mm"), std::string::npos) << validate(p);
  p = {};
  p.diameter = -2;
  EXPECT_NE(validate(p).find("diameter"), std::string::npos);
  p = {};
  p.length = 999;
  p.mesh_size = 0.04;
  EXPECT_NE(validate(p).find("nodes, limit 200000"), std::string::npos) << validate(p);
}

}  // namespace
}  // namespace metachron

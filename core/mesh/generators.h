#pragma once
// Native hex8 mesh generators: a single straight cilium and N x M cilia carpets on a substrate
// slab (docs/model.md §2.2 describes the reference meshes these stand in for). All lengths in mm.
//
// Cross-section of a cilium: an O-grid ("butterfly") of a circle of radius r = diameter/2:
//   * around = pi * diameter / mesh_size rounded to a multiple of 4, at least 8; m = around/4;
//   * a centre square of half side s split into a uniform m x m grid;
//   * `rings` = max(1, ceil(r/2 / mesh_size)) layers of `around` quads from the square to the
//     circle: ring nodes blend linearly from square perimeter node j to circle node j, the
//     circle nodes at uniform polar angles -135 + j * 360/around deg (mirror-symmetric in x
//     and y);
//   * s = r / (sqrt2 + 2 rings/m) (0.414 r for m = 2, 1 ring; always < r/sqrt2): balances the
//     centre-square edge 2s/m against the thinnest ring step (r - s sqrt2)/rings.
// The outer nodes lie on the circle, so the cross-section is the regular `around`-gon of
// circumradius r, area (around/2) r^2 sin(2 pi/around) (0.955 pi r^2 for 12, 0.900 for 8).
// Layers along the cilium: max(1, ceil(length / mesh_size)) (ceil: edges <= mesh_size).
//
// Carpet substrate (in-plane): every cilium root sits in a square cell of side
//   c = min(diameter + 2 max(0.15 diameter, mesh_size / 2), pitch, substrate_width [rows == 1]),
// meshed as the cilium's O-grid continued by max(1, ceil((c/2 - r)/mesh_size)) rings out to the
// cell square (uniform nodes on its sides, blended the same way). The rest of the slab is a
// structured (tensor) grid whose lines through a cell end at that cell's boundary nodes, so the
// footprint is conforming (the root cross-section nodes ARE substrate nodes; no hanging nodes).
// Uniform strips between cells get max(1, ceil(length / mesh_size)) intervals (none where cells
// touch); slab layers max(1, ceil(thickness / mesh_size)).
//
// Carpet placement (matches the reference 8x1 robot: 36 x 4 mm slab, centres 4 mm apart):
//   slab x in [0, 2 margin + cilia_count * pitch], cilium column i centred at
//   x = margin + (i + 1/2) pitch; y in [0, substrate_width] with centre y = width/2 for rows = 1,
//   y in [0, rows * pitch] with row j at y = (j + 1/2) pitch for rows > 1.
//   kUprightClamped: slab z in [-thickness, 0], roots at z = 0, tips at z = cilium_length.
//   kInvertedOnFloor: tips at z = 0, roots at z = cilium_length, slab up to length + thickness.
//
// Numbering. Cilia by increasing x, then y: index = column * rows + row; element_part is the
// cilium index for cilium elements, kSubstratePart for the slab. Carpet nodes: slab node planes
// first (lowest z first, in-plane order inside a plane), then each cilium's nodes cilium-major,
// plane by plane from the root outward (root plane excluded: those are slab nodes). Elements:
// cilia first (cilium-major, root layer to tip layer), then the slab (lowest layer first).
// Single cilium: node planes from z = 0 upward; elements layer by layer from the root.
// Every hex lists its lower-z face first, counter-clockwise seen from +z (positive Jacobian).
#include <array>
#include <string>
#include <vector>

#include "core/mesh/hex_mesh.h"
#include "core/util/vec3.h"

namespace metachron {

inline constexpr long long kDefaultMaxGeneratedNodes = 200000;

struct SingleCiliumParams {
  double length = 4.0;     // root z = 0 to tip z = length, axis x = y = 0
  double diameter = 0.8;
  double mesh_size = 0.2;  // target element edge, in [diameter/20, diameter]
  long long max_nodes = kDefaultMaxGeneratedNodes;  // validate() refuses larger meshes
};

struct CarpetParams {
  enum Orientation { kUprightClamped, kInvertedOnFloor };
  int cilia_count = 8;  // cilia along x, 1..200
  int rows = 1;         // cilia along y (N x M carpet), 1..50
  double cilium_length = 4.0;
  double cilium_diameter = 0.8;
  double pitch = 4.0;  // centre distance, along x and (rows > 1) along y
  double substrate_thickness = 0.8;
  double substrate_width = 4.0;  // y extent for rows == 1 (rows > 1: rows * pitch)
  double substrate_margin = 2.0; // slab beyond the outer cilia cells' pitch strips, along x
  double mesh_size = 0.4;
  Orientation orientation = kUprightClamped;
  long long max_nodes = kDefaultMaxGeneratedNodes;
};

// A generated mesh plus the node sets a scene needs. Node lists are sorted ascending.
struct GeneratedMesh {
  HexMesh mesh;
  std::vector<std::vector<int>> root_nodes;  // per cilium: root cross-section (clamp the single
                                             // cilium here; carpet roots are slab nodes)
  std::vector<std::vector<int>> tip_nodes;   // per cilium: free-end cross-section
  std::vector<Vec3> root_centres;            // per cilium: axis point at the root
  std::vector<int> substrate_bottom_nodes;   // slab face at its lowest z (empty: single cilium)
  std::vector<int> substrate_top_nodes;      // slab face at its highest z
  Box substrate_box;                         // slab bounds (unbounded default: single cilium)
};

struct MeshCounts {
  long long nodes = 0;
  long long elements = 0;
};

// "" when the parameters are usable, else a reason naming the parameter and its allowed range:
// cilia_count 1..200, rows 1..50, lengths > 0 and < 1000 mm (substrate_margin may be 0),
// mesh_size in [diameter/20, diameter], pitch (and substrate_width when rows == 1) >= 1.05 x
// diameter (else cilia overlap or the substrate ring between roots degenerates), and at most
// max_nodes nodes ("mesh would have ~N nodes, limit M").
std::string validate(const SingleCiliumParams& p);
std::string validate(const CarpetParams& p);

// Exact node/element counts the generator will produce, computed without building the mesh.
// Meaningful once the size checks of validate() pass (validate uses them for the node limit).
MeshCounts predicted_counts(const SingleCiliumParams& p);
MeshCounts predicted_counts(const CarpetParams& p);

// Throw ModelError (core/util/errors.h) with validate()'s reason when the parameters are not usable.
GeneratedMesh generate_single_cilium(const SingleCiliumParams& p);
GeneratedMesh generate_carpet(const CarpetParams& p);

// Building blocks shared by the generators (gen_plane.cpp); exposed for tests.
namespace meshgen {

struct CrossSection {
  int around = 8;    // quads around the circle: multiple of 4, >= 8
  int per_side = 2;  // m = around / 4: quads per side of the centre square
  int rings = 1;     // quad rings between the centre square and the circle
  double radius = 0.4;
  double core_half = 0.2;  // half side s of the centre square (see the top of this file)
  long long nodes() const { return 1LL * (per_side + 1) * (per_side + 1) + 1LL * around * rings; }
  long long quads() const { return 1LL * per_side * per_side + 1LL * around * rings; }
  double polygon_area() const;  // area of the regular around-gon: the exact mesh area
};
CrossSection cross_section(double diameter, double mesh_size);
long long layer_count(double length, double mesh_size);  // max(1, ceil(length / mesh_size))

// Quads in the z = 0 plane, each counter-clockwise seen from +z.
struct PlaneMesh {
  std::vector<Vec3> points;
  std::vector<std::array<int, 4>> quads;
  std::vector<int> quad_cilium;  // cilium whose footprint holds the quad, or -1
};

// One cilium's cross-section centred at the origin (all quads tagged cilium 0).
PlaneMesh disc_plane(const CrossSection& cs);

// One axis of the carpet's tensor grid: consecutive segments, uniform or a cell.
struct AxisSegment {
  double start = 0, length = 0;
  long long intervals = 0;  // 0 for an empty strip (cells that touch)
  int cell = -1;            // cell column/row index, -1 for a uniform strip
};

struct CarpetPlan {
  CrossSection cs;
  double cell_half = 0;  // c / 2
  int cell_rings = 1;    // rings from the circle to the cell square
  std::vector<AxisSegment> x_axis, y_axis;
  std::vector<double> centre_x, centre_y;  // cell centres per column / row
  double extent_x = 0, extent_y = 0;
  long long slab_layers = 1, cilium_layers = 1;
  long long axis_nodes_x() const;
  long long axis_nodes_y() const;
  long long plane_nodes() const;
  long long plane_quads() const;
};
CarpetPlan carpet_plan(const CarpetParams& p);  // cheap: no per-node work
PlaneMesh carpet_plane(const CarpetPlan& plan);  // cilium index = column * rows + row

}  // namespace meshgen
}  // namespace metachron

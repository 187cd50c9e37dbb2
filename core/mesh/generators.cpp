// Parameter validation, predicted counts, and the extrusion of the in-plane layouts
// (gen_plane.cpp) into hex8 meshes. Layout and numbering conventions: generators.h.
#include "core/mesh/generators.h"
#include "core/util/errors.h"

#include <algorithm>
#include <initializer_list>
#include <sstream>
#include <stdexcept>

namespace metachron {
namespace {

constexpr double kMaxSize = 1000.0;          // mm, exclusive
constexpr double kMinMeshPerDiameter = 20;   // mesh_size >= diameter / 20
constexpr double kMinSpacingFactor = 1.05;   // pitch, width >= 1.05 diameter

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// `name` must lie in (0, 1000) mm (or [0, 1000) when zero_ok); NaN fails too.
std::string check_size(const char* name, double v, bool zero_ok = false) {
  const bool low_ok = zero_ok ? v >= 0 : v > 0;
  if (low_ok && v < kMaxSize) return "";
  return std::string(name) + " = " + fmt(v) + " mm is out of range: must be " +
         (zero_ok ? ">= 0" : "> 0") + " and < " + fmt(kMaxSize) + " mm";
}

std::string check_count(const char* name, int v, int lo, int hi) {
  if (v >= lo && v <= hi) return "";
  return std::string(name) + " = " + std::to_string(v) + " is out of range: must be " +
         std::to_string(lo) + ".." + std::to_string(hi);
}

std::string check_mesh_size(double mesh_size, double diameter, const char* diameter_name) {
  const double lo = diameter / kMinMeshPerDiameter;
  if (mesh_size >= lo && mesh_size <= diameter) return "";
  return "mesh_size = " + fmt(mesh_size) + " mm is out of range: must be between " +
         diameter_name + "/20 = " + fmt(lo) + " mm and " + diameter_name + " = " +
         fmt(diameter) + " mm";
}

// Cilia closer than this overlap, or leave a degenerate substrate ring between their roots.
std::string check_spacing(const char* name, double v, double diameter) {
  const double lo = kMinSpacingFactor * diameter;
  if (v >= lo) return "";
  return std::string(name) + " = " + fmt(v) + " mm is too small: must be >= 1.05 * " +
         "cilium_diameter = " + fmt(lo) + " mm (else cilia overlap)";
}

std::string check_node_limit(const MeshCounts& c, long long limit) {
  if (limit <= 0) return "max_nodes = " + std::to_string(limit) + " must be > 0";
  if (c.nodes <= limit) return "";
  return "mesh would have ~" + std::to_string(c.nodes) + " nodes, limit " +
         std::to_string(limit) + " (increase mesh_size or reduce the cilia count)";
}

std::string first_error(std::initializer_list<std::string> checks) {
  for (const auto& c : checks)
    if (!c.empty()) return c;
  return "";
}

std::vector<int> iota_range(int first, int count) {
  std::vector<int> v(count);
  for (int i = 0; i < count; ++i) v[i] = first + i;
  return v;
}

// Adds one hex per quad between two node planes; lo/hi map a plane node to the mesh node of
// the lower-z and upper-z plane (lower face first keeps the Jacobian positive).
template <class Lo, class Hi>
void add_hex_layer(HexMesh& mesh, const std::vector<std::array<int, 4>>& quads, int part, Lo lo,
                   Hi hi) {
  for (const auto& q : quads) {
    mesh.elements.push_back({lo(q[0]), lo(q[1]), lo(q[2]), lo(q[3]), hi(q[0]), hi(q[1]),
                             hi(q[2]), hi(q[3])});
    mesh.element_part.push_back(part);
  }
}

void add_plane_nodes(HexMesh& mesh, const std::vector<Vec3>& points, double z) {
  for (const auto& p : points) mesh.nodes.push_back({p.x, p.y, z});
}

// The quads of each cilium footprint and their nodes (in first-use order).
struct Footprint {
  std::vector<std::array<int, 4>> quads;
  std::vector<int> plane_nodes;
};

std::vector<Footprint> footprints(const meshgen::PlaneMesh& pm, int cilia) {
  std::vector<Footprint> fp(cilia);
  std::vector<char> seen(pm.points.size(), 0);
  for (size_t q = 0; q < pm.quads.size(); ++q) {
    const int c = pm.quad_cilium[q];
    if (c < 0) continue;
    fp[c].quads.push_back(pm.quads[q]);
    for (int n : pm.quads[q])
      if (!seen[n]) {
        seen[n] = 1;
        fp[c].plane_nodes.push_back(n);
      }
  }
  return fp;
}

// z of node plane k = 0..layers from the root (upright: upward from 0; inverted: down to 0).
double cilium_plane_z(const CarpetParams& p, long long k, long long layers) {
  const double L = p.cilium_length;
  if (p.orientation == CarpetParams::kUprightClamped) return k == layers ? L : L * k / layers;
  return k == layers ? 0.0 : L * static_cast<double>(layers - k) / layers;
}

double slab_plane_z(const CarpetParams& p, long long l, long long layers) {
  const double t = p.substrate_thickness;
  const double bottom = p.orientation == CarpetParams::kUprightClamped ? -t : p.cilium_length;
  if (l == 0) return bottom;
  if (l == layers) return bottom + t;
  return bottom + t * static_cast<double>(l) / layers;
}

// Cilium c's nodes above the root plane, plus its hexes; records root/tip node sets.
void add_carpet_cilium(GeneratedMesh& g, const CarpetParams& p, const meshgen::CarpetPlan& plan,
                       const Footprint& fp, int c, int attach_base, std::vector<int>& local) {
  HexMesh& mesh = g.mesh;
  const int F = static_cast<int>(fp.plane_nodes.size());
  const int base = mesh.node_count();
  const long long layers = plan.cilium_layers;
  for (int f = 0; f < F; ++f) local[fp.plane_nodes[f]] = f;
  for (long long k = 1; k <= layers; ++k)
    for (int n : fp.plane_nodes) {
      mesh.nodes.push_back({mesh.nodes[attach_base + n].x, mesh.nodes[attach_base + n].y,
                            cilium_plane_z(p, k, layers)});
    }
  auto node = [&](long long k, int n) {
    return k == 0 ? attach_base + n : base + static_cast<int>(k - 1) * F + local[n];
  };
  const bool upright = p.orientation == CarpetParams::kUprightClamped;
  for (long long k = 0; k < layers; ++k) {
    const long long lo = upright ? k : k + 1, hi = upright ? k + 1 : k;
    add_hex_layer(mesh, fp.quads, c, [&](int n) { return node(lo, n); },
                  [&](int n) { return node(hi, n); });
  }
  std::vector<int> root, tip;
  for (int n : fp.plane_nodes) {
    root.push_back(node(0, n));
    tip.push_back(node(layers, n));
  }
  std::sort(root.begin(), root.end());
  std::sort(tip.begin(), tip.end());
  g.root_nodes.push_back(std::move(root));
  g.tip_nodes.push_back(std::move(tip));
  g.root_centres.push_back({plan.centre_x[c / plan.centre_y.size()],
                            plan.centre_y[c % plan.centre_y.size()], cilium_plane_z(p, 0, layers)});
}

}  // namespace

std::string validate(const SingleCiliumParams& p) {
  std::string e = first_error({check_size("length", p.length), check_size("diameter", p.diameter),
                               check_size("mesh_size", p.mesh_size)});
  if (e.empty()) e = check_mesh_size(p.mesh_size, p.diameter, "diameter");
  if (e.empty()) e = check_node_limit(predicted_counts(p), p.max_nodes);
  return e;
}

std::string validate(const CarpetParams& p) {
  std::string e = first_error({
      check_count("cilia_count", p.cilia_count, 1, 200),
      check_count("rows", p.rows, 1, 50),
      check_size("cilium_length", p.cilium_length),
      check_size("cilium_diameter", p.cilium_diameter),
      check_size("pitch", p.pitch),
      check_size("substrate_thickness", p.substrate_thickness),
      check_size("substrate_width", p.substrate_width),
      check_size("substrate_margin", p.substrate_margin, /*zero_ok=*/true),
      check_size("mesh_size", p.mesh_size),
  });
  if (e.empty() && p.orientation != CarpetParams::kUprightClamped &&
      p.orientation != CarpetParams::kInvertedOnFloor)
    e = "orientation = " + std::to_string(static_cast<int>(p.orientation)) +
        " is not kUprightClamped or kInvertedOnFloor";
  if (e.empty()) e = check_spacing("pitch", p.pitch, p.cilium_diameter);
  if (e.empty() && p.rows == 1)
    e = check_spacing("substrate_width", p.substrate_width, p.cilium_diameter);
  if (e.empty()) e = check_mesh_size(p.mesh_size, p.cilium_diameter, "cilium_diameter");
  if (e.empty()) e = check_node_limit(predicted_counts(p), p.max_nodes);
  return e;
}

MeshCounts predicted_counts(const SingleCiliumParams& p) {
  const auto cs = meshgen::cross_section(p.diameter, p.mesh_size);
  const long long layers = meshgen::layer_count(p.length, p.mesh_size);
  return {(layers + 1) * cs.nodes(), layers * cs.quads()};
}

MeshCounts predicted_counts(const CarpetParams& p) {
  const auto plan = meshgen::carpet_plan(p);
  const double cilia = static_cast<double>(p.cilia_count) * p.rows;
  const double layers = static_cast<double>(plan.cilium_layers);
  const double slab = static_cast<double>(plan.slab_layers);
  const double nodes = (slab + 1) * plan.plane_nodes() + cilia * layers * plan.cs.nodes();
  const double elements = slab * plan.plane_quads() + cilia * layers * plan.cs.quads();
  return {static_cast<long long>(std::min(nodes, 9e18)),
          static_cast<long long>(std::min(elements, 9e18))};
}

GeneratedMesh generate_single_cilium(const SingleCiliumParams& p) {
  if (const std::string e = validate(p); !e.empty()) throw ModelError(e);
  const auto cs = meshgen::cross_section(p.diameter, p.mesh_size);
  const int layers = static_cast<int>(meshgen::layer_count(p.length, p.mesh_size));
  const meshgen::PlaneMesh pm = meshgen::disc_plane(cs);
  const int np = static_cast<int>(pm.points.size());

  GeneratedMesh g;
  for (int k = 0; k <= layers; ++k)
    add_plane_nodes(g.mesh, pm.points, k == layers ? p.length : p.length * k / layers);
  for (int k = 0; k < layers; ++k)
    add_hex_layer(g.mesh, pm.quads, 0, [&](int n) { return k * np + n; },
                  [&](int n) { return (k + 1) * np + n; });
  g.root_nodes = {iota_range(0, np)};
  g.tip_nodes = {iota_range(layers * np, np)};
  g.root_centres = {{0.0, 0.0, 0.0}};
  return g;
}

GeneratedMesh generate_carpet(const CarpetParams& p) {
  if (const std::string e = validate(p); !e.empty()) throw ModelError(e);
  const meshgen::CarpetPlan plan = meshgen::carpet_plan(p);
  const meshgen::PlaneMesh pm = meshgen::carpet_plane(plan);
  const int np = static_cast<int>(pm.points.size());
  const int slab_layers = static_cast<int>(plan.slab_layers);
  const int cilia = p.cilia_count * p.rows;

  GeneratedMesh g;
  for (int l = 0; l <= slab_layers; ++l)
    add_plane_nodes(g.mesh, pm.points, slab_plane_z(p, l, slab_layers));
  // Roots attach to the slab face that faces the cilia.
  const int attach = p.orientation == CarpetParams::kUprightClamped ? slab_layers : 0;
  const std::vector<Footprint> fp = footprints(pm, cilia);
  std::vector<int> local(np, -1);
  for (int c = 0; c < cilia; ++c) add_carpet_cilium(g, p, plan, fp[c], c, attach * np, local);
  for (int l = 0; l < slab_layers; ++l)
    add_hex_layer(g.mesh, pm.quads, kSubstratePart, [&](int n) { return l * np + n; },
                  [&](int n) { return (l + 1) * np + n; });

  g.substrate_bottom_nodes = iota_range(0, np);
  g.substrate_top_nodes = iota_range(slab_layers * np, np);
  g.substrate_box.lo = {0.0, 0.0, slab_plane_z(p, 0, slab_layers)};
  g.substrate_box.hi = {plan.extent_x, plan.extent_y, slab_plane_z(p, slab_layers, slab_layers)};
  return g;
}

}  // namespace metachron

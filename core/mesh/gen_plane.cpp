// In-plane (z = 0) quad layouts for the generators: the cilium cross-section O-grid and the
// carpet substrate plane with one conforming O-grid cell per cilium root (generators.h).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/mesh/generators.h"

namespace metachron::meshgen {
namespace {

// The substrate ring around a root is at least 0.15 diameter and half a mesh size thick at its
// thinnest (mid-side): thinner rings would set the smallest edge, hence the stable time step.
constexpr double kMinRingPerDiameter = 0.15;
constexpr double kEmptyStrip = 1e-12;   // mm: a strip this short means the cells touch
constexpr double kMaxIntervals = 1e15;  // clamps counts for absurd inputs (validate rejects them)

// Intervals for a uniform strip: the fewest with edges <= mesh_size (a 1e-6 slack keeps exact
// multiples such as 4 / 0.2 from gaining an interval to rounding), one at least unless empty.
long long strip_intervals(double length, double mesh_size) {
  if (length <= kEmptyStrip) return 0;
  const double n = std::ceil(length / mesh_size - 1e-6);
  return static_cast<long long>(std::clamp(n, 1.0, kMaxIntervals));
}

// Uniform positions -1 .. 1 of the m + 1 grid lines of a square, made exactly antisymmetric so
// that mirrored cells and the tensor grid lines they share agree bit for bit.
std::vector<double> square_spacing(int m) {
  std::vector<double> u(m + 1);
  for (int a = 0; a <= m; ++a) u[a] = -1.0 + 2.0 * a / m;
  for (int a = 0; a <= m / 2; ++a) u[m - a] = -u[a];
  if (m % 2 == 0) u[m / 2] = 0.0;
  return u;
}

// Grid index (a, b) in [0, m]^2 of perimeter position j, counter-clockwise from corner (0, 0).
std::array<int, 2> perimeter(int j, int m) {
  if (j < m) return {j, 0};
  if (j < 2 * m) return {m, j - m};
  if (j < 3 * m) return {3 * m - j, m};
  return {0, 4 * m - j};
}

int add_point(PlaneMesh& pm, double x, double y) {
  pm.points.push_back({x, y, 0.0});
  return static_cast<int>(pm.points.size()) - 1;
}

void add_quad(PlaneMesh& pm, std::array<int, 4> q, int cilium) {
  pm.quads.push_back(q);
  pm.quad_cilium.push_back(cilium);
}

// The O-grid of one cell. Rings 1..cs.rings run from the centre square to the circle (the
// cilium footprint, tagged `cilium`); rings cs.rings+1..cs.rings+outer_rings continue to the
// square of half side outer_half, whose nodes are `boundary` (perimeter order) when given.
// Ring nodes blend linearly between square perimeter node j (uniform along the sides) and
// circle node j (uniform in angle, starting at the -135 deg corner). That blend has a positive
// Jacobian everywhere as long as core_half < radius cos 45 deg and outer_half > radius, which
// cross_section() and carpet_plan() guarantee.
struct CellSpec {
  Vec3 centre;
  int cilium = 0;
  int outer_rings = 0;
  double outer_half = 0;
  std::vector<int> boundary;  // empty: no outer rings (a bare cross-section)
};

std::vector<int> add_centre_square(PlaneMesh& pm, const CrossSection& cs, const CellSpec& cell,
                                   const std::vector<double>& u) {
  const int m = cs.per_side;
  const int base = static_cast<int>(pm.points.size());
  for (int b = 0; b <= m; ++b)
    for (int a = 0; a <= m; ++a)
      add_point(pm, cell.centre.x + cs.core_half * u[a], cell.centre.y + cs.core_half * u[b]);
  auto id = [&](int a, int b) { return base + b * (m + 1) + a; };
  for (int b = 0; b < m; ++b)
    for (int a = 0; a < m; ++a)
      add_quad(pm, {id(a, b), id(a + 1, b), id(a + 1, b + 1), id(a, b + 1)}, cell.cilium);
  std::vector<int> ring(cs.around);
  for (int j = 0; j < cs.around; ++j) {
    const auto [a, b] = perimeter(j, m);
    ring[j] = id(a, b);
  }
  return ring;
}

// Node of ring level l (1-based) between square direction (ua, ub) and circle node j.
Vec3 ring_point(const CrossSection& cs, const CellSpec& cell, double ua, double ub, int j, int l) {
  const Vec3 square{ua, ub, 0.0};
  const double angle = -0.75 * std::numbers::pi + 2 * std::numbers::pi * j / cs.around;
  const Vec3 unit{std::cos(angle), std::sin(angle), 0.0};
  Vec3 offset;
  if (l <= cs.rings) {
    const double t = static_cast<double>(l) / cs.rings;
    offset = square * ((1 - t) * cs.core_half) + unit * (t * cs.radius);
  } else {
    const double t = static_cast<double>(l - cs.rings) / cell.outer_rings;
    offset = unit * ((1 - t) * cs.radius) + square * (t * cell.outer_half);
  }
  return cell.centre + offset;
}

void add_cell(PlaneMesh& pm, const CrossSection& cs, const CellSpec& cell) {
  const std::vector<double> u = square_spacing(cs.per_side);
  std::vector<int> inner = add_centre_square(pm, cs, cell, u);
  const int levels = cs.rings + cell.outer_rings;
  for (int l = 1; l <= levels; ++l) {
    std::vector<int> outer(cs.around);
    if (l == levels && !cell.boundary.empty()) {
      outer = cell.boundary;
    } else {
      for (int j = 0; j < cs.around; ++j) {
        const auto [a, b] = perimeter(j, cs.per_side);
        const Vec3 p = ring_point(cs, cell, u[a], u[b], j, l);
        outer[j] = add_point(pm, p.x, p.y);
      }
    }
    const int tag = l <= cs.rings ? cell.cilium : -1;
    for (int j = 0; j < cs.around; ++j) {
      const int k = (j + 1) % cs.around;
      add_quad(pm, {inner[j], outer[j], outer[k], inner[k]}, tag);
    }
    inner = std::move(outer);
  }
}

// Segments of one carpet axis: end strip, cells separated by gaps, end strip. `space` is the
// centre distance (or the whole width for a single cell), `margin` the extra end length.
std::vector<AxisSegment> axis_segments(int cells, double space, double margin, double cell_side,
                                       double mesh_size, int per_side,
                                       std::vector<double>& centres) {
  std::vector<AxisSegment> segs;
  const double end_strip = margin + 0.5 * (space - cell_side);
  const double gap = space - cell_side;
  double x = 0;
  auto push_strip = [&](double length) {
    segs.push_back({x, length, strip_intervals(length, mesh_size), -1});
    x += length;
  };
  centres.clear();
  push_strip(end_strip);
  for (int i = 0; i < cells; ++i) {
    if (i > 0) push_strip(gap);
    centres.push_back(margin + (i + 0.5) * space);
    segs.push_back({x, cell_side, per_side, i});
    x += cell_side;
  }
  push_strip(end_strip);
  return segs;
}

long long axis_nodes(const std::vector<AxisSegment>& segs) {
  double n = 1;
  for (const auto& s : segs) n += static_cast<double>(s.intervals);
  return static_cast<long long>(std::min(n, kMaxIntervals));
}

// Grid coordinates of one axis, and the index of each cell's first grid line.
std::vector<double> axis_coordinates(const std::vector<AxisSegment>& segs,
                                     const std::vector<double>& centres, double half,
                                     const std::vector<double>& u, std::vector<int>& cell_start) {
  std::vector<double> xs{0.0};
  cell_start.assign(centres.size(), 0);
  for (const auto& s : segs) {
    if (s.cell >= 0) cell_start[s.cell] = static_cast<int>(xs.size()) - 1;
    for (long long k = 1; k <= s.intervals; ++k) {
      const double x = s.cell >= 0 ? centres[s.cell] + half * u[k]
                                   : s.start + s.length * static_cast<double>(k) / s.intervals;
      xs.push_back(x);
    }
  }
  return xs;
}

// Per grid line: the cell it passes strictly inside, or -1. Per interval: the cell it lies in.
void cell_membership(size_t lines, const std::vector<int>& cell_start, int m,
                     std::vector<int>& line_inside, std::vector<int>& interval_inside) {
  line_inside.assign(lines, -1);
  interval_inside.assign(lines - 1, -1);
  for (size_t c = 0; c < cell_start.size(); ++c) {
    for (int a = 1; a < m; ++a) line_inside[cell_start[c] + a] = static_cast<int>(c);
    for (int a = 0; a < m; ++a) interval_inside[cell_start[c] + a] = static_cast<int>(c);
  }
}

}  // namespace

double CrossSection::polygon_area() const {
  return 0.5 * around * radius * radius * std::sin(2 * std::numbers::pi / around);
}

CrossSection cross_section(double diameter, double mesh_size) {
  CrossSection cs;
  cs.radius = 0.5 * diameter;
  const double quarter = std::round(std::numbers::pi * diameter / mesh_size / 4);
  cs.per_side = static_cast<int>(std::clamp(quarter, 2.0, 1e6));
  cs.around = 4 * cs.per_side;
  cs.rings = static_cast<int>(std::min(layer_count(0.5 * cs.radius, mesh_size), 1000000LL));
  // Balance the centre-square edge 2 s / m against the thinnest ring step, at the corner
  // rays, (r - s sqrt2) / rings: the smaller of the two sets the stable time step.
  // s < r / sqrt2 always, which keeps the square-to-circle blend positive (add_cell).
  cs.core_half = cs.radius / (std::numbers::sqrt2 + 2.0 * cs.rings / cs.per_side);
  return cs;
}

long long layer_count(double length, double mesh_size) {
  return std::max(1LL, strip_intervals(length, mesh_size));
}

PlaneMesh disc_plane(const CrossSection& cs) {
  PlaneMesh pm;
  add_cell(pm, cs, CellSpec{});
  return pm;
}

long long CarpetPlan::axis_nodes_x() const { return axis_nodes(x_axis); }
long long CarpetPlan::axis_nodes_y() const { return axis_nodes(y_axis); }

long long CarpetPlan::plane_nodes() const {
  const double cells = static_cast<double>(centre_x.size() * centre_y.size());
  const double m = cs.per_side;
  const double grid = static_cast<double>(axis_nodes_x()) * static_cast<double>(axis_nodes_y());
  const double cell_inner = (m + 1) * (m + 1) + cs.around * (cs.rings + cell_rings - 1.0);
  return static_cast<long long>(std::min(grid + cells * (cell_inner - (m - 1) * (m - 1)), 9e18));
}

long long CarpetPlan::plane_quads() const {
  const double cells = static_cast<double>(centre_x.size() * centre_y.size());
  const double grid =
      static_cast<double>(axis_nodes_x() - 1) * static_cast<double>(axis_nodes_y() - 1);
  // Each cell replaces m x m grid quads by its centre square (m x m) plus its rings.
  return static_cast<long long>(std::min(grid + cells * cs.around * (cs.rings + cell_rings), 9e18));
}

CarpetPlan carpet_plan(const CarpetParams& p) {
  CarpetPlan plan;
  const double h = p.mesh_size;
  plan.cs = cross_section(p.cilium_diameter, h);
  const double y_space = p.rows == 1 ? p.substrate_width : p.pitch;
  const double ring = std::max(kMinRingPerDiameter * p.cilium_diameter, 0.5 * h);
  const double side = std::min({p.cilium_diameter + 2 * ring, p.pitch, y_space});
  plan.cell_half = 0.5 * side;
  plan.cell_rings = static_cast<int>(std::min(layer_count(plan.cell_half - plan.cs.radius, h),
                                              1000000LL));
  plan.x_axis = axis_segments(p.cilia_count, p.pitch, p.substrate_margin, side, h,
                              plan.cs.per_side, plan.centre_x);
  plan.y_axis = axis_segments(p.rows, y_space, 0.0, side, h, plan.cs.per_side, plan.centre_y);
  plan.extent_x = 2 * p.substrate_margin + p.cilia_count * p.pitch;
  plan.extent_y = p.rows * y_space;
  plan.slab_layers = layer_count(p.substrate_thickness, h);
  plan.cilium_layers = layer_count(p.cilium_length, h);
  return plan;
}

PlaneMesh carpet_plane(const CarpetPlan& plan) {
  const int m = plan.cs.per_side;
  const std::vector<double> u = square_spacing(m);
  std::vector<int> col_start, row_start;
  const auto xs = axis_coordinates(plan.x_axis, plan.centre_x, plan.cell_half, u, col_start);
  const auto ys = axis_coordinates(plan.y_axis, plan.centre_y, plan.cell_half, u, row_start);
  std::vector<int> x_line, x_interval, y_line, y_interval;
  cell_membership(xs.size(), col_start, m, x_line, x_interval);
  cell_membership(ys.size(), row_start, m, y_line, y_interval);

  PlaneMesh pm;
  // Tensor grid, minus the nodes and quads strictly inside a root cell (every column x row
  // crossing is a cell, since the carpet is a full N x M array).
  const size_t nx = xs.size();
  std::vector<int> grid(nx * ys.size(), -1);
  for (size_t k = 0; k < ys.size(); ++k)
    for (size_t i = 0; i < nx; ++i)
      if (x_line[i] < 0 || y_line[k] < 0) grid[k * nx + i] = add_point(pm, xs[i], ys[k]);
  for (size_t k = 0; k + 1 < ys.size(); ++k)
    for (size_t i = 0; i + 1 < nx; ++i)
      if (x_interval[i] < 0 || y_interval[k] < 0)
        add_quad(pm, {grid[k * nx + i], grid[k * nx + i + 1], grid[(k + 1) * nx + i + 1],
                      grid[(k + 1) * nx + i]}, -1);

  const int rows = static_cast<int>(plan.centre_y.size());
  for (size_t c = 0; c < plan.centre_x.size(); ++c) {
    for (int r = 0; r < rows; ++r) {
      CellSpec cell{{plan.centre_x[c], plan.centre_y[r], 0.0}, static_cast<int>(c) * rows + r,
                    plan.cell_rings, plan.cell_half, std::vector<int>(plan.cs.around)};
      for (int j = 0; j < plan.cs.around; ++j) {
        const auto [a, b] = perimeter(j, m);
        cell.boundary[j] = grid[(row_start[r] + b) * nx + col_start[c] + a];
      }
      add_cell(pm, plan.cs, cell);
    }
  }
  return pm;
}

}  // namespace metachron::meshgen

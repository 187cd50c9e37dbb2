// The mesh of a spec: imported from a LAMMPS data file (path or content) with its cilia found
// from the magnetic region, or generated natively (core/mesh/generators.h).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "spec/defaults.h"
#include "spec/geometry_params.h"
#include "spec/translate_internal.h"
#include "core/util/units.h"

namespace metachron::spec::detail {

namespace fs = std::filesystem;
using units::kLengthPerM;

namespace {

constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{1} << 30;  // a 1 GiB mesh is a mistake

// Absent components are unbounded (Vec3 fields are proto3 optional).
Vec3 bound(const v1::Vec3& v, double unbounded) {
  return {v.has_x() ? v.x() * kLengthPerM : unbounded, v.has_y() ? v.y() * kLengthPerM : unbounded,
          v.has_z() ? v.z() * kLengthPerM : unbounded};
}

bool inside(const fs::path& p, const fs::path& root) {
  const fs::path a = fs::weakly_canonical(p), b = fs::weakly_canonical(root);
  auto ai = a.begin();
  for (auto bi = b.begin(); bi != b.end(); ++bi, ++ai) {
    if (bi->empty()) continue;  // trailing separator of the root
    if (ai == a.end() || *ai != *bi) return false;
  }
  return true;
}

}  // namespace

std::optional<std::string> read_spec_file(const std::string& spec_path, const std::string& field,
                                          const TranslateOptions& o, std::string& resolved,
                                          std::vector<FieldError>& errors) {
  fs::path p(spec_path);
  if (p.is_relative()) {
    if (!o.allowed_root.empty()) p = fs::path(o.allowed_root) / p;
    else if (!o.base_dir.empty()) p = fs::path(o.base_dir) / p;
  }
  resolved = p.lexically_normal().string();
  std::error_code ec;
  if (!o.allowed_root.empty() && !inside(p, o.allowed_root)) {
    errors.push_back({field, "'" + spec_path + "' is outside the allowed data directory"});
    return std::nullopt;
  }
  if (!fs::is_regular_file(p, ec)) {
    errors.push_back({field, "cannot read '" + resolved + "': " +
                                 (fs::exists(p, ec) ? "not a regular file" : "no such file")});
    return std::nullopt;
  }
  if (fs::file_size(p, ec) > kMaxFileBytes) {
    errors.push_back({field, "'" + resolved + "' is larger than 1 GiB"});
    return std::nullopt;
  }
  std::ifstream in(p, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) {
    errors.push_back({field, "cannot read '" + resolved + "': " + std::strerror(errno)});
    return std::nullopt;
  }
  return text.str();
}

namespace {

// Cilium wave positions of an imported mesh: (i - 1) d with d the mean x spacing of
// consecutive cilia centroids (cilia are numbered by increasing x).
std::vector<double> imported_wave_positions(const HexMesh& mesh) {
  const int nc = mesh.cilium_count();
  std::vector<double> sum(nc, 0.0);
  std::vector<int> count(nc, 0);
  for (int e = 0; e < mesh.element_count(); ++e)
    if (const int p = mesh.element_part[e]; p >= 0) sum[p] += mesh.centroid(e).x, ++count[p];
  std::vector<double> pos(nc, 0.0);
  if (nc < 2) return pos;
  const double d = (sum[nc - 1] / count[nc - 1] - sum[0] / count[0]) / (nc - 1);
  for (int i = 0; i < nc; ++i) pos[i] = i * d;
  return pos;
}

GeometryOut import_lammps(const v1::LammpsData& g, const TranslateOptions& o,
                          std::vector<FieldError>& errors) {
  GeometryOut out;
  const bool from_path = !g.path().empty();
  out.source_path = from_path ? "geometry.lammps_data.path" : "geometry.lammps_data.content";
  std::string source = "<content>";
  std::optional<std::string> text;
  if (from_path) text = read_spec_file(g.path(), "geometry.lammps_data.path", o, source, errors);
  else text = g.content();
  if (!text) return out;

  LammpsData data;
  try {
    data = parse_lammps_data(*text, source);  // ParseError: "<file>:<line>: <reason>"
    check_mesh(data.mesh);
  } catch (const std::exception& e) {
    errors.push_back({out.source_path, e.what()});
    return out;
  }

  // Magnetic = element centroid inside the region (inclusive, same tolerance as node boxes).
  Box region{bound(g.magnetic_region_min_m(), -INFINITY), bound(g.magnetic_region_max_m(), INFINITY)};
  const double tol = defaults::kSelectToleranceM * kLengthPerM;
  std::vector<bool> magnetic(data.mesh.element_count());
  for (int e = 0; e < data.mesh.element_count(); ++e)
    magnetic[e] = region.contains(data.mesh.centroid(e), tol);
  assign_cilia(data.mesh, magnetic);

  out.mesh = data.mesh;
  out.wave_position = imported_wave_positions(out.mesh);
  out.file_coefficients =
      g.has_use_file_coefficients() ? g.use_file_coefficients() : defaults::kUseFileCoefficients;
  out.file = std::move(data);
  out.ok = true;
  return out;
}

// Native meshes. The generator validates its own parameters (in mm); validate() has already
// checked the same rules in spec terms, so a message from here is a backstop.
GeometryOut generate(const v1::Geometry& g, std::vector<FieldError>& errors) {
  GeometryOut out;
  GeneratedMesh gen;
  try {
    if (g.has_carpet()) {
      out.source_path = "geometry.carpet";
      const CarpetParams p = carpet_params(g.carpet());
      gen = generate_carpet(p);
      for (int i = 0; i < gen.mesh.cilium_count(); ++i)
        out.wave_position.push_back((i / p.rows) * p.pitch);  // column index times the pitch
      if (p.orientation == CarpetParams::kUprightClamped) {
        NodeSelector bottom;  // the slab's bottom face
        bottom.box.hi.z = gen.substrate_box.lo.z;
        out.clamps.push_back(bottom);
      }
    } else {
      out.source_path = "geometry.single_cilium";
      gen = generate_single_cilium(single_cilium_params(g.single_cilium()));
      out.wave_position.assign(gen.mesh.cilium_count(), 0.0);
      NodeSelector root;  // the root plane z = 0
      root.box.hi.z = 0;
      out.clamps.push_back(root);
    }
    check_mesh(gen.mesh);
  } catch (const std::exception& e) {
    errors.push_back({out.source_path, std::string("mesh generator: ") + e.what()});
    return out;
  }
  out.mesh = std::move(gen.mesh);
  out.ok = true;
  return out;
}

}  // namespace

GeometryOut translate_geometry(const v1::JobSpec& spec, const TranslateOptions& options,
                               std::vector<FieldError>& errors) {
  const auto& g = spec.geometry();
  if (g.has_lammps_data()) return import_lammps(g.lammps_data(), options, errors);
  return generate(g, errors);
}

Box to_box(const v1::NodeBox& box) {
  return {bound(box.min_m(), -INFINITY), bound(box.max_m(), INFINITY)};
}

}  // namespace metachron::spec::detail

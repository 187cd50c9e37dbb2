// Geometry checks. The native generators' rules (core/mesh/generators.h) are restated here in
// the spec's SI terms so that every problem names its spec field; the exact predicted node
// count comes from the generator itself.
#include <cmath>

#include "spec/checks.h"
#include "spec/geometry_params.h"
#include "spec/validate.h"

namespace metachron::spec::detail {

namespace {

constexpr double kMaxSizeM = 1.0;  // generators: lengths < 1000 mm

bool check_mesh_size(const std::string& path, double h, double diameter, bool diameter_ok,
                     Checker& c) {
  if (!c.require(path, h, {0, kMaxSizeM, true, true}, "target hex edge length in m")) return false;
  if (!diameter_ok) return false;
  if (h >= diameter / 20 && h <= diameter) return true;
  c.add(path, format_number(h) + " must lie in [diameter/20, diameter] = [" +
                  format_number(diameter / 20) + ", " + format_number(diameter) + "]");
  return false;
}

void check_node_budget(const std::string& path, const MeshCounts& n, Checker& c) {
  if (n.nodes > kDefaultMaxGeneratedNodes)
    c.add(path, "the mesh would have " + std::to_string(n.nodes) + " nodes, at most " +
                    std::to_string(kDefaultMaxGeneratedNodes) +
                    " (increase mesh_size_m or reduce the cilia count)");
}

bool check_spacing(const std::string& path, double v, double diameter, Checker& c) {
  if (v >= 1.05 * diameter) return true;
  c.add(path, format_number(v) + " must be >= 1.05 cilium_diameter_m = " +
                  format_number(1.05 * diameter) + " (else neighbouring cilia overlap)");
  return false;
}

void validate_carpet(const v1::Carpet& g, Checker& c) {
  const std::string p = "geometry.carpet";
  const Range size{0, kMaxSizeM, true, true};
  // `ok` gates the size prediction: it must only see finite, in-range parameters.
  bool ok = g.cilia_count() >= 1 && g.cilia_count() <= 200 && g.rows() <= 50;
  if (g.cilia_count() < 1 || g.cilia_count() > 200)
    c.add(p + ".cilia_count", g.cilia_count() == 0
                                  ? "missing: the number of cilia, allowed 1..200"
                                  : std::to_string(g.cilia_count()) + " must be <= 200 (allowed 1..200)");
  if (g.rows() > 50) c.add(p + ".rows", std::to_string(g.rows()) + " must be <= 50 (allowed 0..50)");
  ok &= c.require(p + ".cilium_length_m", g.cilium_length_m(), size, "cilium length in m");
  const bool d_ok = c.require(p + ".cilium_diameter_m", g.cilium_diameter_m(), size, "cilium diameter in m");
  ok &= d_ok;
  if (c.require(p + ".pitch_m", g.pitch_m(), size, "centre-to-centre spacing in m") && d_ok)
    ok &= check_spacing(p + ".pitch_m", g.pitch_m(), g.cilium_diameter_m(), c);
  else
    ok = false;
  ok &= c.require(p + ".substrate_thickness_m", g.substrate_thickness_m(), size, "substrate thickness in m");
  if (g.rows() <= 1) {
    if (c.require(p + ".substrate_width_m", g.substrate_width_m(), size, "substrate width (y) in m") && d_ok)
      ok &= check_spacing(p + ".substrate_width_m", g.substrate_width_m(), g.cilium_diameter_m(), c);
    else
      ok = false;
  }
  ok &= c.check(p + ".substrate_margin_m", g.substrate_margin_m(), {0, kMaxSizeM, false, true});
  ok &= check_mesh_size(p + ".mesh_size_m", g.mesh_size_m(), g.cilium_diameter_m(), d_ok, c);
  if (ok) check_node_budget(p + ".mesh_size_m", predicted_counts(carpet_params(g)), c);
}

void validate_single(const v1::SingleCilium& g, Checker& c) {
  const std::string p = "geometry.single_cilium";
  const Range size{0, kMaxSizeM, true, true};
  bool ok = c.require(p + ".length_m", g.length_m(), size, "cilium length in m");
  const bool d_ok = c.require(p + ".diameter_m", g.diameter_m(), size, "cilium diameter in m");
  ok &= check_mesh_size(p + ".mesh_size_m", g.mesh_size_m(), g.diameter_m(), d_ok, c);
  if (ok) check_node_budget(p + ".mesh_size_m", predicted_counts(single_cilium_params(g)), c);
}

void validate_lammps(const v1::LammpsData& g, Checker& c) {
  const std::string p = "geometry.lammps_data";
  const bool has_path = !g.path().empty(), has_content = !g.content().empty();
  if (has_path == has_content)
    c.add(p, has_path ? "set only one of path and content" : "missing: set path or content");
  if (g.path().size() > kMaxPathChars)
    c.add(p + ".path", std::to_string(g.path().size()) + " characters, at most " + std::to_string(kMaxPathChars));
  if (g.content().size() > kMaxContentBytes)
    c.add(p + ".content", std::to_string(g.content().size()) + " bytes, at most " +
                              std::to_string(kMaxContentBytes) + " (64 MiB); use path instead");
  check_bounds(g.magnetic_region_min_m(), g.magnetic_region_max_m(), p + ".magnetic_region_min_m",
               p + ".magnetic_region_max_m", c);
  using MS = v1::LammpsData;
  const bool file_coefficients = !g.has_use_file_coefficients() || g.use_file_coefficients();
  const auto ms = g.mass_source();
  if (!file_coefficients && ms != MS::MASS_SOURCE_UNSPECIFIED)
    c.add(p + ".mass_source", MS::MassSource_Name(ms) +
                                  " needs use_file_coefficients = true (derived coefficients "
                                  "always lump the densities of `materials`)");
}

}  // namespace

void validate_geometry(const v1::JobSpec& spec, std::vector<FieldError>& out) {
  Checker c(out);
  const auto& g = spec.geometry();
  switch (g.source_case()) {
    case v1::Geometry::SOURCE_NOT_SET:
      c.add("geometry", "missing: set one of geometry.carpet, geometry.single_cilium, geometry.lammps_data");
      break;
    case v1::Geometry::kCarpet: validate_carpet(g.carpet(), c); break;
    case v1::Geometry::kSingleCilium: validate_single(g.single_cilium(), c); break;
    case v1::Geometry::kLammpsData: validate_lammps(g.lammps_data(), c); break;
  }
  const auto& o = g.placement_offset_m();
  c.check("geometry.placement_offset_m.x", o.x(), magnitude(10));
  c.check("geometry.placement_offset_m.y", o.y(), magnitude(10));
  c.check("geometry.placement_offset_m.z", o.z(), magnitude(10));
}

}  // namespace metachron::spec::detail

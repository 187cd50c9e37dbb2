#include "spec/field_sources.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>

#include "core/util/units.h"
#include "spec/translate_internal.h"
#include "spec/validate.h"

namespace metachron::spec::detail {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;
constexpr double kMaxCoordM = 10;
constexpr size_t kMaxSegments = 1000, kMaxTableRows = 100000, kMaxGridPoints = 10000000;

Vec3 get(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }
bool is_set(const v1::Vec3& v) { return v.has_x() || v.has_y() || v.has_z(); }

void check_coords(const v1::Vec3& v, const std::string& path, Checker& c) {
  c.check(path + ".x", v.x(), magnitude(kMaxCoordM));
  c.check(path + ".y", v.y(), magnitude(kMaxCoordM));
  c.check(path + ".z", v.z(), magnitude(kMaxCoordM));
}

void check_axis(const v1::Vec3& v, const std::string& path, Checker& c) {
  if (!is_set(v)) return;
  check_coords(v, path, c);
  if (norm(get(v)) == 0) c.add(path, "zero vector: an axis needs a direction");
}

void validate_table(const v1::TimeTable& t, const std::string& path, bool source, Checker& c) {
  const int n = t.time_s_size();
  if (n < 2 || static_cast<size_t>(n) > kMaxTableRows)
    c.add(path + ".time_s", std::to_string(n) + " times; 2 to " + std::to_string(kMaxTableRows) + " required");
  for (int i = 0; i < n; ++i) {
    c.check(path + ".time_s[" + std::to_string(i) + "]", t.time_s(i), non_negative(kMaxDurationS));
    if (i > 0 && !(t.time_s(i) > t.time_s(i - 1)))
      c.add(path + ".time_s[" + std::to_string(i) + "]", "times must increase strictly (" + format_number(t.time_s(i)) +
                                                            " after " + format_number(t.time_s(i - 1)) + ")");
  }
  auto column = [&](int size, const char* name) {
    if (size != 0 && size != n)
      c.add(path + "." + name, std::to_string(size) + " values for " + std::to_string(n) + " times (one per time, or none)");
  };
  column(t.angle_deg_size(), "angle_deg");
  column(t.scale_size(), "scale");
  column(t.x_m_size(), "x_m");
  column(t.y_m_size(), "y_m");
  column(t.z_m_size(), "z_m");
  for (int i = 0; i < t.angle_deg_size(); ++i) c.check(path + ".angle_deg[" + std::to_string(i) + "]", t.angle_deg(i), magnitude(1e6));
  for (int i = 0; i < t.scale_size(); ++i) c.check(path + ".scale[" + std::to_string(i) + "]", t.scale(i), magnitude(1e3));
  const bool any_position = t.x_m_size() || t.y_m_size() || t.z_m_size();
  if (any_position && !source) c.add(path, "x_m, y_m, z_m move a source; the uniform field has no position");
  if (any_position && !(t.x_m_size() && t.y_m_size() && t.z_m_size()))
    c.add(path, "give all three position columns x_m, y_m, z_m, or none");
  for (int i = 0; i < t.x_m_size(); ++i) c.check(path + ".x_m[" + std::to_string(i) + "]", t.x_m(i), magnitude(kMaxCoordM));
  for (int i = 0; i < t.y_m_size(); ++i) c.check(path + ".y_m[" + std::to_string(i) + "]", t.y_m(i), magnitude(kMaxCoordM));
  for (int i = 0; i < t.z_m_size(); ++i) c.check(path + ".z_m[" + std::to_string(i) + "]", t.z_m(i), magnitude(kMaxCoordM));
  if (!t.angle_deg_size() && !t.scale_size() && !any_position)
    c.add(path, "no column: give angle_deg, scale or x_m/y_m/z_m beside time_s");
}

void validate_program(const v1::TimeProgram& p, const std::string& path, bool source, Checker& c) {
  const bool segments = p.segments_size() > 0, table = p.has_table();
  if (segments && table) c.add(path, "both segments and a table: give one");
  if (!segments && !table) c.add(path, "empty: give segments or a table");
  if (static_cast<size_t>(p.segments_size()) > kMaxSegments)
    c.add(path + ".segments", std::to_string(p.segments_size()) + " segments; at most " + std::to_string(kMaxSegments));
  double period = 0;
  for (int i = 0; i < p.segments_size(); ++i) {
    const auto& s = p.segments(i);
    const std::string sp = path + ".segments[" + std::to_string(i) + "]";
    c.check(sp + ".duration_s", s.duration_s(), non_negative(kMaxDurationS));
    c.check(sp + ".turn_deg", s.turn_deg(), magnitude(1e6));
    if (s.has_scale_to()) c.check(sp + ".scale_to", s.scale_to(), magnitude(1e3));
    if (is_set(s.move_to_m())) {
      if (!source) c.add(sp + ".move_to_m", "moves a source; the uniform field has no position");
      check_coords(s.move_to_m(), sp + ".move_to_m", c);
    }
    if (std::isfinite(s.duration_s())) period += s.duration_s();
  }
  if (p.repeat() && !segments) c.add(path + ".repeat", "repeats segments; a table has none");
  if (p.repeat() && segments && !(period > 0)) c.add(path + ".repeat", "the segments last 0 s in all: nothing to repeat");
  if (table) validate_table(p.table(), path + ".table", source, c);
  if (is_set(p.axis()) && !source) c.add(path + ".axis", "turns a source; the uniform field turns in the plane set by tilt_deg");
  check_axis(p.axis(), path + ".axis", c);
}

void validate_source(const v1::FieldSource& s, const std::string& path, Checker& c) {
  c.check(path + ".start_time_s", s.start_time_s(), non_negative(kMaxDurationS));
  if (s.has_program()) validate_program(s.program(), path + ".program", true, c);
  using K = v1::FieldSource::KindCase;
  switch (s.kind_case()) {
    case K::KIND_NOT_SET:
      c.add(path, "names no source: set one of dipole, block_magnet, coil_pair, table");
      break;
    case K::kDipole: {
      const auto& d = s.dipole();
      const std::string p = path + ".dipole";
      if (c.check(p + ".moment_a_m2.x", d.moment_a_m2().x(), magnitude(1e3)) &&
          c.check(p + ".moment_a_m2.y", d.moment_a_m2().y(), magnitude(1e3)) &&
          c.check(p + ".moment_a_m2.z", d.moment_a_m2().z(), magnitude(1e3)))
        c.require(p + ".moment_a_m2", norm(get(d.moment_a_m2())), positive(1e3), "the magnet's moment (A m^2)");
      check_coords(d.position_m(), p + ".position_m", c);
      break;
    }
    case K::kBlockMagnet: {
      const auto& b = s.block_magnet();
      const std::string p = path + ".block_magnet";
      c.require(p + ".size_m.x", b.size_m().x(), positive(kMaxCoordM), "the magnet's edge length along x (m)");
      c.require(p + ".size_m.y", b.size_m().y(), positive(kMaxCoordM), "the magnet's edge length along y (m)");
      c.require(p + ".size_m.z", b.size_m().z(), positive(kMaxCoordM), "the magnet's edge length along z (m)");
      check_coords(b.center_m(), p + ".center_m", c);
      check_coords(b.remanence_t(), p + ".remanence_t", c);
      c.require(p + ".remanence_t", norm(get(b.remanence_t())), positive(10), "the remanence mu0 M (T)");
      break;
    }
    case K::kCoilPair: {
      const auto& k = s.coil_pair();
      const std::string p = path + ".coil_pair";
      c.require(p + ".radius_m", k.radius_m(), positive(kMaxCoordM), "the coils' radius (m)");
      c.check(p + ".separation_m", k.separation_m(), non_negative(kMaxCoordM));
      c.require(p + ".current_a", std::abs(k.current_a()), positive(1e5), "the current per turn (A)");
      c.check(p + ".turns", k.turns(), non_negative(1e6));
      check_coords(k.center_m(), p + ".center_m", c);
      check_axis(k.axis(), p + ".axis", c);
      break;
    }
    case K::kTable:
      if (s.table().file().empty()) c.add(path + ".table.file", "missing: the CSV file of the sampled field");
      check_coords(s.table().offset_m(), path + ".table.offset_m", c);
      break;
  }
}

// --- translation

Vec3 mm(const v1::Vec3& v) { return get(v) * units::kLengthPerM; }

Vec3 unit_or(const v1::Vec3& v, Vec3 fallback) {
  if (!is_set(v)) return fallback;
  const Vec3 u = get(v);
  return u * (1 / norm(u));
}

std::string where(const Vec3& p_mm) {
  const Vec3 p = p_mm * units::kMPerLength;
  std::string s = "(";
  s += format_number(p.x) + ", " + format_number(p.y) + ", " + format_number(p.z) + ") m";
  return s;
}

std::string box_text(const Box& b) {
  const char* axis = "xyz";
  std::string s;
  for (int k = 0; k < 3; ++k)
    s += std::string(k ? ", " : "") + axis[k] + " [" + format_number(b.lo[k] * units::kMPerLength) + ", " +
         format_number(b.hi[k] * units::kMPerLength) + "]";
  return s + " m";
}

bool overlaps(const Box& a, const Box& b) {
  for (int k = 0; k < 3; ++k)
    if (a.hi[k] <= b.lo[k] || b.hi[k] <= a.lo[k]) return false;
  return true;
}

// Where a source's centre goes: its own position, each segment's target, each table row.
std::vector<Vec3> centres(const FieldSource& s) {
  std::vector<Vec3> out{s.position};
  for (const auto& seg : s.program.segments)
    if (seg.moves) out.push_back(seg.move_to);
  for (const Vec3& p : s.program.table.position) out.push_back(p);
  return out;
}

// The CSV grid: header x_m,y_m,z_m,bx_t,by_t,bz_t, one row per point of a regular grid.
bool parse_grid(const std::string& text, const std::string& path, FieldGrid& grid, std::vector<FieldError>& errors) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::string header;
  for (char ch : line)
    if (!std::isspace(static_cast<unsigned char>(ch))) header += ch;
  if (header != "x_m,y_m,z_m,bx_t,by_t,bz_t") {
    errors.push_back({path, "the first line must be the header x_m,y_m,z_m,bx_t,by_t,bz_t"});
    return false;
  }
  std::vector<std::array<double, 6>> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::array<double, 6> r{};
    std::istringstream ls(line);
    bool ok = true;
    for (int k = 0; k < 6 && ok; ++k) {
      std::string cell;
      ok = static_cast<bool>(std::getline(ls, cell, ','));
      char* end = nullptr;
      if (ok) r[k] = std::strtod(cell.c_str(), &end);
      ok = ok && end != cell.c_str() && std::isfinite(r[k]);
    }
    if (!ok) {
      errors.push_back({path, "line " + std::to_string(number) + ": six finite numbers required"});
      return false;
    }
    if (rows.size() >= kMaxGridPoints) {
      errors.push_back({path, "more than " + std::to_string(kMaxGridPoints) + " grid points"});
      return false;
    }
    rows.push_back(r);
  }
  std::array<std::vector<double>, 3> axes;
  for (int d = 0; d < 3; ++d) {
    for (const auto& r : rows) axes[d].push_back(r[d]);
    std::sort(axes[d].begin(), axes[d].end());
    axes[d].erase(std::unique(axes[d].begin(), axes[d].end()), axes[d].end());
    const char* name = d == 0 ? "x_m" : d == 1 ? "y_m" : "z_m";
    if (axes[d].size() < 2) {
      errors.push_back({path, std::string("fewer than two distinct ") + name + " values: not a 3-D grid"});
      return false;
    }
    const double h = (axes[d].back() - axes[d].front()) / static_cast<double>(axes[d].size() - 1);
    for (size_t i = 0; i < axes[d].size(); ++i)
      if (std::abs(axes[d][i] - (axes[d].front() + h * static_cast<double>(i))) > 1e-6 * h) {
        errors.push_back({path, std::string("the ") + name + " values are not evenly spaced (" +
                                    format_number(axes[d][i]) + " is off the grid)"});
        return false;
      }
    grid.origin[d] = axes[d].front() * units::kLengthPerM;
    grid.spacing[d] = h * units::kLengthPerM;
    grid.count[d] = static_cast<int>(axes[d].size());
  }
  const size_t total = static_cast<size_t>(grid.count[0]) * grid.count[1] * grid.count[2];
  if (rows.size() != total) {
    errors.push_back({path, std::to_string(rows.size()) + " rows for a " + std::to_string(grid.count[0]) + " x " +
                                std::to_string(grid.count[1]) + " x " + std::to_string(grid.count[2]) + " grid (" +
                                std::to_string(total) + " points, each once)"});
    return false;
  }
  grid.b.assign(total, Vec3{NAN, NAN, NAN});
  for (const auto& r : rows) {
    size_t idx = 0;
    for (int d = 2; d >= 0; --d) {
      const double u = (r[d] * units::kLengthPerM - grid.origin[d]) / grid.spacing[d];
      idx = idx * grid.count[d] + static_cast<size_t>(std::lround(u));
    }
    if (!std::isnan(grid.b[idx].x)) {
      errors.push_back({path, "the point (" + format_number(r[0]) + ", " + format_number(r[1]) + ", " +
                                  format_number(r[2]) + ") m appears twice"});
      return false;
    }
    grid.b[idx] = {r[3], r[4], r[5]};
  }
  return true;
}

void check_against_body(const FieldSource& s, const std::string& path, const Box& body, std::vector<FieldError>& errors) {
  switch (s.kind) {
    case FieldSourceKind::kDipole:
      for (const Vec3& c : centres(s))
        if (body.contains(c)) {
          errors.push_back({path + ".dipole.position_m", "the dipole at " + where(c) + " lies within the body (" +
                                                             box_text(body) + "), where its field is singular"});
          return;
        }
      break;
    case FieldSourceKind::kBlockMagnet:
      for (const Vec3& c : centres(s)) {
        const Box magnet{c - s.size * 0.5, c + s.size * 0.5};
        if (overlaps(magnet, body)) {
          errors.push_back({path + ".block_magnet", "the magnet centred at " + where(c) + " overlaps the body (" +
                                                        box_text(body) + ")"});
          return;
        }
      }
      break;
    case FieldSourceKind::kTable: {
      Box grid;
      for (int d = 0; d < 3; ++d) {
        grid.lo[d] = s.position[d] + s.grid.origin[d];
        grid.hi[d] = grid.lo[d] + s.grid.spacing[d] * (s.grid.count[d] - 1);
      }
      bool covers = true;
      for (int d = 0; d < 3; ++d) covers = covers && grid.lo[d] <= body.lo[d] && grid.hi[d] >= body.hi[d];
      if (!covers && s.program.empty())
        errors.push_back({path + ".table.file", "the grid (" + box_text(grid) + ") does not cover the body (" +
                                                    box_text(body) + ")"});
      break;
    }
    case FieldSourceKind::kCoilPair:
      break;
  }
}

}  // namespace

void validate_field_program_and_sources(const v1::Field& f, Checker& c) {
  if (f.has_program()) {
    validate_program(f.program(), "field.program", false, c);
    if (f.rotation_rate_deg_per_s() != 0)
      c.add("field.rotation_rate_deg_per_s", format_number(f.rotation_rate_deg_per_s()) +
                                                 " must be 0 when field.program is set (the program turns the field)");
  }
  if (f.sources_size() > kMaxFieldSources)
    c.add("field.sources", std::to_string(f.sources_size()) + " sources; at most " + std::to_string(kMaxFieldSources));
  for (int i = 0; i < f.sources_size() && i < kMaxFieldSources; ++i)
    validate_source(f.sources(i), "field.sources[" + std::to_string(i) + "]", c);
}

MotionProgram translate_program(const v1::TimeProgram& p) {
  MotionProgram m;
  for (const auto& s : p.segments()) {
    MotionSegment seg;
    seg.duration_ms = s.duration_s() * units::kTimePerS;
    seg.turn_rad = s.turn_deg() * kRadPerDeg;
    seg.sets_scale = s.has_scale_to();
    seg.scale_to = s.scale_to();
    seg.moves = is_set(s.move_to_m());
    seg.move_to = mm(s.move_to_m());
    m.segments.push_back(seg);
  }
  const auto& t = p.table();
  for (double v : t.time_s()) m.table.time_ms.push_back(v * units::kTimePerS);
  for (double v : t.angle_deg()) m.table.angle_rad.push_back(v * kRadPerDeg);
  for (double v : t.scale()) m.table.scale.push_back(v);
  for (int i = 0; i < t.x_m_size() && i < t.y_m_size() && i < t.z_m_size(); ++i)
    m.table.position.push_back(Vec3{t.x_m(i), t.y_m(i), t.z_m(i)} * units::kLengthPerM);
  m.repeat = p.repeat();
  m.axis = unit_or(p.axis(), {0, -1, 0});
  return m;
}

std::vector<FieldSource> translate_field_sources(const v1::Field& f, const Box& body, const TranslateOptions& options,
                                                 std::vector<FieldError>& errors) {
  std::vector<FieldSource> out;
  for (int i = 0; i < f.sources_size(); ++i) {
    const v1::FieldSource& s = f.sources(i);
    const std::string path = "field.sources[" + std::to_string(i) + "]";
    FieldSource src;
    src.name = path;
    src.start_ms = s.start_time_s() * units::kTimePerS;
    if (s.has_program()) src.program = translate_program(s.program());
    switch (s.kind_case()) {
      case v1::FieldSource::kDipole:
        src.kind = FieldSourceKind::kDipole;
        src.position = mm(s.dipole().position_m());
        src.moment = get(s.dipole().moment_a_m2()) * 100.0;  // mu0/4pi m, T m^3 -> T mm^3
        break;
      case v1::FieldSource::kBlockMagnet:
        src.kind = FieldSourceKind::kBlockMagnet;
        src.position = mm(s.block_magnet().center_m());
        src.size = mm(s.block_magnet().size_m());
        src.moment = get(s.block_magnet().remanence_t());
        break;
      case v1::FieldSource::kCoilPair: {
        const auto& k = s.coil_pair();
        src.kind = FieldSourceKind::kCoilPair;
        src.position = mm(k.center_m());
        src.radius = k.radius_m() * units::kLengthPerM;
        src.separation = (k.separation_m() > 0 ? k.separation_m() : k.radius_m()) * units::kLengthPerM;
        src.current_turns = k.current_a() * std::max<std::uint32_t>(1, k.turns());
        src.anti_helmholtz = k.anti_helmholtz();
        src.axis = unit_or(k.axis(), {0, 0, 1});
        break;
      }
      case v1::FieldSource::kTable: {
        src.kind = FieldSourceKind::kTable;
        src.position = mm(s.table().offset_m());
        std::string resolved;
        const auto text = read_spec_file(s.table().file(), path + ".table.file", options, resolved, errors);
        if (!text || !parse_grid(*text, path + ".table.file", src.grid, errors)) continue;
        break;
      }
      case v1::FieldSource::KIND_NOT_SET:
        continue;
    }
    check_against_body(src, path, body, errors);
    out.push_back(std::move(src));
  }
  return out;
}

}  // namespace metachron::spec::detail

#include "core/observe/vtk.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace metachron {

namespace {

constexpr int kVtkHexahedron = 12;
constexpr double kMPerMm = 1e-3;

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// Cilium number (1..) of every node, 0 for the body; a root node counts to its cilium.
std::vector<int> node_parts(const Model& m) {
  std::vector<int> part(m.node_count, 0);
  for (size_t c = 0; c < m.cilia.size(); ++c)
    for (int i : m.cilia[c].nodes) part[i] = static_cast<int>(c) + 1;
  return part;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace

std::string vtu_text(const Model& m, const std::vector<double>& x, double time_s) {
  if (x.size() != 3 * static_cast<size_t>(m.node_count))
    throw std::invalid_argument("vtu_text: positions do not match the model's node count");
  const std::vector<int> part = node_parts(m);
  const int ne = m.mesh.element_count();
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<UnstructuredGrid>\n"
    << "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
       "format=\"ascii\">"
    << g(time_s) << "</DataArray></FieldData>\n"
    << "<Piece NumberOfPoints=\"" << m.node_count << "\" NumberOfCells=\"" << ne << "\">\n";
  o << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int i = 0; i < m.node_count; ++i)
    o << g(x[3 * i] * kMPerMm) << ' ' << g(x[3 * i + 1] * kMPerMm) << ' ' << g(x[3 * i + 2] * kMPerMm) << '\n';
  o << "</DataArray></Points>\n<PointData Vectors=\"displacement_m\" Scalars=\"part\">\n"
    << "<DataArray type=\"Float64\" Name=\"displacement_m\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int i = 0; i < m.node_count; ++i) {
    const Vec3& r = m.reference[i];
    o << g((x[3 * i] - r.x) * kMPerMm) << ' ' << g((x[3 * i + 1] - r.y) * kMPerMm) << ' '
      << g((x[3 * i + 2] - r.z) * kMPerMm) << '\n';
  }
  o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"part\" format=\"ascii\">\n";
  for (int i = 0; i < m.node_count; ++i) o << part[i] << (i % 20 == 19 ? '\n' : ' ');
  o << "\n</DataArray>\n</PointData>\n<CellData Scalars=\"part\">\n"
    << "<DataArray type=\"Int32\" Name=\"part\" format=\"ascii\">\n";
  for (int e = 0; e < ne; ++e) {
    const int p = m.mesh.element_part.empty() ? kSubstratePart : m.mesh.element_part[e];
    o << (p >= 0 ? p + 1 : 0) << (e % 20 == 19 ? '\n' : ' ');
  }
  o << "\n</DataArray>\n</CellData>\n<Cells>\n"
    << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  // Hex local order (4 nodes on one face, the 4 across, right-handed) is VTK's hexahedron order.
  for (const Hex& h : m.mesh.elements) {
    for (int a = 0; a < 8; ++a) o << h[a] << (a == 7 ? '\n' : ' ');
  }
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (int e = 0; e < ne; ++e) o << 8LL * (e + 1) << (e % 20 == 19 ? '\n' : ' ');
  o << "\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (int e = 0; e < ne; ++e) o << kVtkHexahedron << (e % 40 == 39 ? '\n' : ' ');
  o << "\n</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return o.str();
}

VtkWriter::VtkWriter(const std::string& dir, const Model& model) : dir_(dir), model_(model) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
}

void VtkWriter::resume_after(std::int64_t last_frame) {
  entries_.clear();
  std::ifstream in(dir_ + "/frames.pvd");
  std::string line;
  while (std::getline(in, line)) {
    const auto t = line.find("timestep=\""), f = line.find("file=\"frame_");
    if (t == std::string::npos || f == std::string::npos) continue;
    const std::string file = line.substr(f + 6, line.find('"', f + 6) - (f + 6));
    if (std::stoll(file.substr(6)) > last_frame) continue;
    entries_.push_back({std::stod(line.substr(t + 10)), file});
  }
}

bool VtkWriter::write_frame(const Frame& f) {
  if (f.positions.empty()) return false;
  char name[48];
  std::snprintf(name, sizeof name, "frame_%06lld.vtu", static_cast<long long>(f.index));
  const double t = f.time * 1e-3;
  write_text(dir_ + "/" + name, vtu_text(model_, f.positions, t));
  entries_.push_back({t, name});
  write_collection();
  return true;
}

void VtkWriter::write_collection() const {
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& e : entries_)
    o << "<DataSet timestep=\"" << g(e.time_s) << "\" part=\"0\" file=\"" << e.file << "\"/>\n";
  o << "</Collection>\n</VTKFile>\n";
  // Write-then-rename: a reader never sees a half-written collection.
  const std::string path = dir_ + "/frames.pvd", tmp = path + ".tmp";
  write_text(tmp, o.str());
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot replace: " + ec.message());
}

}  // namespace metachron

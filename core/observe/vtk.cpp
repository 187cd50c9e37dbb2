#include "core/observe/vtk.h"
#include "core/util/errors.h"
#include "core/util/units.h"

#include <bit>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace metachron {

namespace {

constexpr int kVtkHexahedron = 12;
constexpr double kMPerMm = units::kMPerLength;

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// Cilium number (1..) of every node, 0 for the body; a root node counts to its cilium.
std::vector<std::int32_t> node_parts(const Model& m) {
  std::vector<std::int32_t> part(m.node_count, 0);
  for (size_t c = 0; c < m.cilia.size(); ++c)
    for (int i : m.cilia[c].nodes) part[i] = static_cast<std::int32_t>(c) + 1;
  return part;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace

namespace {

// The arrays of one .vtu in VTK's raw appended form: the XML names each array with its offset
// into the <AppendedData> block, where it follows as a UInt64 byte count and its bytes.
class AppendedArrays {
 public:
  template <class T>
  std::string array(const char* type, const char* name, int components, const std::vector<T>& v) {
    std::ostringstream o;
    o << "<DataArray type=\"" << type << "\"";
    if (*name) o << " Name=\"" << name << "\"";
    if (components > 1) o << " NumberOfComponents=\"" << components << "\"";
    o << " format=\"appended\" offset=\"" << data_.size() << "\"/>\n";
    const std::uint64_t bytes = v.size() * sizeof(T);
    data_.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    data_.append(reinterpret_cast<const char*>(v.data()), bytes);
    return o.str();
  }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
};

}  // namespace

std::string vtu_file(const Model& m, const std::vector<double>& x, double time_s) {
  if (x.size() != 3 * static_cast<size_t>(m.node_count))
    throw ModelError("vtu_file: positions do not match the model's node count");
  const int n = m.node_count, ne = m.mesh.element_count();
  std::vector<double> points(3 * n), displacement(3 * n);
  // The displacement is taken from the positions in metres, so that a file written from
  // positions that came over the wire in metres (metachron results) has the same bytes.
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) {
      points[3 * i + d] = x[3 * i + d] * kMPerMm;
      displacement[3 * i + d] = points[3 * i + d] - m.reference[i][d] * kMPerMm;
    }
  const std::vector<std::int32_t> node_part = node_parts(m);
  std::vector<std::int32_t> cell_part(ne), connectivity(8 * static_cast<size_t>(ne)), offsets(ne);
  // Each element's moduli as the model has them (materials.regions show here), in Pa.
  std::vector<double> shear_pa(ne), lambda_pa(ne);
  const auto& volume = m.volume.elements();
  for (int e = 0; e < ne && e < static_cast<int>(volume.size()); ++e) {
    shear_pa[e] = volume[e].shear_modulus / units::kStressPerPa;
    lambda_pa[e] = volume[e].lame_lambda / units::kStressPerPa;
  }
  std::vector<std::uint8_t> types(ne, kVtkHexahedron);
  for (int e = 0; e < ne; ++e) {
    const int p = m.mesh.element_part.empty() ? kSubstratePart : m.mesh.element_part[e];
    cell_part[e] = p >= 0 ? p + 1 : 0;
    // Hex local order (4 nodes on one face, the 4 across, right-handed) is VTK's hexahedron order.
    for (int a = 0; a < 8; ++a) connectivity[8 * static_cast<size_t>(e) + a] = m.mesh.elements[e][a];
    offsets[e] = 8 * (e + 1);
  }
  AppendedArrays arrays;
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\""
    << (std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian") << "\" header_type=\"UInt64\">\n"
    << "<UnstructuredGrid>\n"
    << "<FieldData><DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">"
    << g(time_s) << "</DataArray></FieldData>\n"
    << "<Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << ne << "\">\n"
    << "<Points>\n" << arrays.array("Float64", "", 3, points) << "</Points>\n"
    << "<PointData Vectors=\"displacement_m\" Scalars=\"part\">\n"
    << arrays.array("Float64", "displacement_m", 3, displacement)
    << arrays.array("Int32", "part", 1, node_part)
    << "</PointData>\n<CellData Scalars=\"part\">\n"
    << arrays.array("Int32", "part", 1, cell_part) << arrays.array("Float64", "shear_modulus_pa", 1, shear_pa)
    << arrays.array("Float64", "lame_lambda_pa", 1, lambda_pa) << "</CellData>\n<Cells>\n"
    << arrays.array("Int32", "connectivity", 1, connectivity) << arrays.array("Int32", "offsets", 1, offsets)
    << arrays.array("UInt8", "types", 1, types) << "</Cells>\n</Piece>\n</UnstructuredGrid>\n"
    << "<AppendedData encoding=\"raw\">\n_";
  std::string out = o.str();
  out += arrays.data();
  out += "\n</AppendedData>\n</VTKFile>\n";
  return out;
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
  const double t = f.time * units::kSPerTime;
  write_file(dir_ + "/" + name, vtu_file(model_, f.positions, t));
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
  write_file(tmp, o.str());
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error(path + ": cannot replace: " + ec.message());
}

}  // namespace metachron

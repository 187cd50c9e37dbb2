// LAMMPS data and atom files: malformed input is an error naming the line; export round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/io_export.h"
#include "core/mesh/lammps_data.h"
#include "core/model/compile.h"
#include "reference.h"

namespace metachron {
namespace {
using testing::ref;

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces the n-th line (1-based) of a text.
std::string with_line(const std::string& text, int n, const std::string& line) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string l;
  for (int k = 1; std::getline(in, l); ++k) out << (k == n ? line : l) << '\n';
  return out.str();
}

TEST(LammpsIo, MalformedFilesNameTheLine) {
  REQUIRE_REFERENCE(ref("single_cilium/cilium.lam"));
  const std::string good = read(ref("single_cilium/cilium.lam"));
  EXPECT_NO_THROW(parse_lammps_data(good));
  struct Case { int line; std::string text, expect; };
  // cilium.lam: line 3 atoms count, 21 first mass, 31 first bond coeff, 109 first improper
  // coeffs, 512 first atom, 1082 first bond, 6871 first improper.
  for (const Case& c : {Case{21, "1 abc", "mass"}, Case{21, "1 -0.5", "mass must be > 0"},
                        Case{31, "1 0.5 0.1", "r0 must be 0"}, Case{109, "1 62.08 3042 0.0068", "8 numbers"},
                        Case{512, "1 1 2 3.6 nan 1.0", "finite"}, Case{1082, "1 20 1 99999", "not in the Atoms"},
                        Case{6871, "1 1 10 1 2", "improper line"}}) {
    try {
      parse_lammps_data(with_line(good, c.line, c.text), "cilium.lam");
      ADD_FAILURE() << "line " << c.line << " accepted";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cilium.lam:" + std::to_string(c.line)), std::string::npos) << e.what();
    }
  }
  // Truncated file: a section shorter than the header says.
  try {
    parse_lammps_data(good.substr(0, good.size() / 2), "half.lam");
    ADD_FAILURE() << "truncated file accepted";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("entries"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_lammps_data(""), ParseError);
}

// Found with hostile inputs to fuzz/fuzz_lammps_data (its memory limit): the type tables were sized by the header's counts
// before any section was read, so a six-line header could ask for 8-17 GB; ids and counts past
// the int range wrapped silently. Needs no reference data.
TEST(LammpsIo, HeaderCountsAndIdsAreBoundedBeforeAnythingIsAllocated) {
  const std::string head = "LAMMPS Description\n\n8 atoms\n1 impropers\n1 improper types\n";
  for (const auto& [line, expect] :
       {std::pair<std::string, std::string>{"1000000000 atom types", "1000000000 atom types but the file has only"},
        {"2147483647 bond types", "2147483647 bond types but the file has only"},
        {"9000000000000 bonds", "out of range"}}) {
    try {
      parse_lammps_data(head + line + "\n", "huge.lam");
      ADD_FAILURE() << line << " accepted";
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  }
  // An atom id past the int range, or below 1, is refused (it would have become another id).
  const std::string atoms_head =
      "LAMMPS Description\n\n1 atoms\n1 impropers\n1 atom types\n1 improper types\n\nMasses\n\n1 1.0\n\nAtoms\n\n";
  for (const auto& [id, expect] : {std::pair<std::string, std::string>{"4294967297", "out of range"},
                                   {"0", "ids start at 1"}}) {
    try {
      parse_lammps_data(atoms_head + id + " 1 1 0 0 0\n", "ids.lam");
      ADD_FAILURE() << "atom id " << id << " accepted";
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_EQ(e.line(), 14) << e.what();
    }
  }
}

TEST(LammpsIo, ExportOfDerivedSpringsStaysWithinTheClusteringTolerance) {
  REQUIRE_REFERENCE(ref("crawling/robot_20x1.lam"));
  testing::DeckOptions o;
  o.lam = ref("crawling/robot_20x1.lam");
  o.magnetic_zmax = 4.0;
  o.angles_deg = {90};
  o.file_coefficients = false;  // springs, v0 and masses derived from the mesh
  const Scene s = testing::deck_scene(o);
  const Model m = compile(s);
  const std::string dir = ::testing::TempDir() + "/export_derived";
  const auto files = export_lammps(s, m, dir);
  const LammpsData exported = read_lammps_data(files.data_file);
  const LammpsData file = read_lammps_data(ref("crawling/robot_20x1.lam"));
  ASSERT_EQ(exported.bonds.size(), file.bonds.size());
  double maxk = 0, worst = 0;
  for (double k : file.bond_coeff_k) maxk = std::max(maxk, std::abs(k));
  for (size_t b = 0; b < file.bonds.size(); ++b) {
    ASSERT_EQ(exported.mesh.external_id(exported.bonds[b].i), file.mesh.external_id(file.bonds[b].i));
    ASSERT_EQ(exported.mesh.external_id(exported.bonds[b].j), file.mesh.external_id(file.bonds[b].j));
    worst = std::max(worst, std::abs(exported.bond_coeff_k[exported.bonds[b].type - 1] -
                                     file.bond_coeff_k[file.bonds[b].type - 1]));
  }
  EXPECT_LE(worst, 1e-3 * maxk);
  // Same node ids and element order as the imported mesh.
  for (int e = 0; e < file.mesh.element_count(); ++e)
    for (int a = 0; a < 8; ++a)
      ASSERT_EQ(exported.mesh.external_id(exported.mesh.elements[e][a]), file.mesh.external_id(file.mesh.elements[e][a]));
}

}  // namespace
}  // namespace metachron

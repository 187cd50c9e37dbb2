#pragma once
// LAMMPS data files in the reference layout (docs/model.md §2.3): atom_style molecular or
// hybrid molecular sphere; Masses, Bond Coeffs, Bonds, Improper Coeffs with the four extra
// hex node ids (C5..C8), Impropers (C1..C4). Plus per-node "atom files" (N, then `id value`).
#include <stdexcept>
#include <string>
#include <vector>

#include "core/mesh/hex_mesh.h"

namespace metachron {

// A malformed file: message names the file (or "<content>") and the 1-based line number.
class ParseError : public std::runtime_error {
 public:
  ParseError(const std::string& source, int line, const std::string& what);
  int line() const { return line_; }
 private:
  int line_;
};

struct BondEntry {
  int i, j;   // 0-based node indices, i < j as in the file
  int type;   // 1-based bond type
};

struct ElementCoefficients {  // one improper type per element (octa): mu, lambda, v0
  double shear_modulus = 0, lame_lambda = 0, v0 = 0;
};

struct LammpsData {
  HexMesh mesh;                       // element_part left as all-substrate
  bool hybrid_sphere = false;         // atom_style hybrid molecular sphere
  std::vector<int> atom_type;         // per node, 1-based
  std::vector<double> type_mass;      // per type (index type-1)
  std::vector<double> diameter;       // per node (hybrid only)
  std::vector<double> density;        // per node (hybrid only)
  std::vector<double> bond_coeff_k;   // per bond type (index type-1): K of E = K (r - r0)^2
  std::vector<double> bond_coeff_r0;  // per bond type
  std::vector<BondEntry> bonds;       // file order
  std::vector<ElementCoefficients> element_coeff;  // per element (improper type = element)
  Box box;                            // box bounds (xlo..zhi)

  // The mass LAMMPS integrates with: rmass = density * pi/6 * d^3 for hybrid sphere files
  // (the per-type Masses are ignored there), the type mass otherwise.
  std::vector<double> node_masses() const;
};

LammpsData read_lammps_data(const std::string& path);
LammpsData parse_lammps_data(const std::string& content, const std::string& source = "<content>");

// Writes `data` in the reference layout (same sections, ordering and number formats).
void write_lammps_data(const LammpsData& data, const std::string& path);

// Atom-style per-node file: first line N, then N lines `id value`.
struct AtomFile {
  std::vector<int> id;
  std::vector<double> value;
};
AtomFile read_atom_file(const std::string& path);
// Values ordered by node index, matched through mesh.node_id; error if ids don't match the mesh.
std::vector<double> atom_file_values(const AtomFile& file, const HexMesh& mesh,
                                     const std::string& source);
void write_atom_file(const std::string& path, const HexMesh& mesh, const std::vector<double>& values);

}  // namespace metachron

#include "core/mesh/lammps_data.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <unordered_map>

namespace metachron {

ParseError::ParseError(const std::string& source, int line, const std::string& what)
    : std::runtime_error(source + ":" + std::to_string(line) + ": " + what), line_(line) {}

namespace {

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Line {
  int number;
  std::vector<std::string> tok;
};

std::vector<Line> tokenize(const std::string& content) {
  std::vector<Line> lines;
  std::istringstream in(content);
  std::string s;
  int no = 0;
  while (std::getline(in, s)) {
    ++no;
    if (auto h = s.find('#'); h != std::string::npos) s.resize(h);
    std::istringstream ls(s);
    Line l{no, {}};
    for (std::string t; ls >> t;) l.tok.push_back(t);
    lines.push_back(std::move(l));
  }
  return lines;
}

class Reader {
 public:
  Reader(const std::string& source) : source_(source) {}
  [[noreturn]] void fail(int line, const std::string& what) const { throw ParseError(source_, line, what); }
  long to_int(const Line& l, size_t k, const char* what) const {
    if (k >= l.tok.size()) fail(l.number, std::string("missing ") + what);
    const std::string& t = l.tok[k];
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0') fail(l.number, std::string(what) + ": '" + t + "' is not an integer");
    // Ids, types and node numbers are ints in the mesh: a larger value would wrap silently.
    if (errno == ERANGE || v > INT_MAX || v < -INT_MAX)
      fail(l.number, std::string(what) + ": " + t + " is out of range (at most " + std::to_string(INT_MAX) + ")");
    return v;
  }
  double to_real(const Line& l, size_t k, const char* what) const {
    if (k >= l.tok.size()) fail(l.number, std::string("missing ") + what);
    const std::string& t = l.tok[k];
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || !std::isfinite(v))
      fail(l.number, std::string(what) + ": '" + t + "' is not a finite number");
    return v;
  }
 private:
  std::string source_;
};

const char* kSections[] = {"Masses", "Bond Coeffs", "Improper Coeffs", "Atoms", "Bonds", "Impropers",
                           "Velocities", "Angles", "Dihedrals", "Pair Coeffs", "Angle Coeffs",
                           "Dihedral Coeffs"};

std::string section_name(const Line& l) {
  std::string joined;
  for (const auto& t : l.tok) joined += (joined.empty() ? "" : " ") + t;
  for (const char* s : kSections)
    if (joined == s) return s;
  return "";
}

}  // namespace

LammpsData read_lammps_data(const std::string& path) { return parse_lammps_data(read_whole(path), path); }

LammpsData parse_lammps_data(const std::string& content, const std::string& source) {
  Reader r(source);
  const auto lines = tokenize(content);
  LammpsData d;
  long n_atoms = -1, n_bonds = 0, n_impropers = 0, n_atom_types = 0, n_bond_types = 0, n_improper_types = 0;
  size_t k = 1;  // line 1 is the title
  if (lines.empty()) r.fail(1, "empty file");
  // Header: "<count> <keyword>" lines and box bounds, until the first section keyword.
  for (; k < lines.size(); ++k) {
    const Line& l = lines[k];
    if (l.tok.empty()) continue;
    if (!section_name(l).empty()) break;
    const auto& t = l.tok;
    auto kw = [&](size_t from) {
      std::string s;
      for (size_t q = from; q < t.size(); ++q) s += (q > from ? " " : "") + t[q];
      return s;
    };
    if (t.size() >= 4 && (t[2] == "xlo" || t[2] == "ylo" || t[2] == "zlo")) {
      const double lo = r.to_real(l, 0, "box bound"), hi = r.to_real(l, 1, "box bound");
      if (t[2] == "xlo") { d.box.lo.x = lo; d.box.hi.x = hi; }
      if (t[2] == "ylo") { d.box.lo.y = lo; d.box.hi.y = hi; }
      if (t[2] == "zlo") { d.box.lo.z = lo; d.box.hi.z = hi; }
      continue;
    }
    const long v = r.to_int(l, 0, "header count");
    if (v < 0) r.fail(l.number, "negative count");
    const std::string key = kw(1);
    if (key == "atoms") n_atoms = v;
    else if (key == "bonds") n_bonds = v;
    else if (key == "impropers") n_impropers = v;
    else if (key == "atom types") n_atom_types = v;
    else if (key == "bond types") n_bond_types = v;
    else if (key == "improper types") n_improper_types = v;
    else if (key == "angles" || key == "dihedrals" || key == "angle types" || key == "dihedral types") {
      if (v != 0) r.fail(l.number, "angles and dihedrals are not part of the lattice model");
    } else r.fail(l.number, "unknown header line '" + key + "'");
  }
  if (n_atoms <= 0) r.fail(k < lines.size() ? lines[k].number : 1, "header has no atom count");
  // The per-type tables are sized by the header's counts; every type needs a line of its own,
  // so no type count can exceed the file's lines (a one-line header must not be able to ask for
  // gigabytes). Atoms, bonds and elements are appended as read: a short section is reported as
  // such below.
  const long n_lines = static_cast<long>(lines.size());
  for (const auto& [count, what] : {std::pair{n_atom_types, "atom types"}, {n_bond_types, "bond types"},
                                    {n_improper_types, "improper types"}})
    if (count > n_lines)
      r.fail(1, "header says " + std::to_string(count) + " " + what + " but the file has only " +
                    std::to_string(n_lines) + " lines");
  if (n_impropers <= 0) r.fail(k < lines.size() ? lines[k].number : 1, "header has no impropers (hex elements)");
  if (n_improper_types != n_impropers)
    r.fail(1, "expected one improper type per element (" + std::to_string(n_impropers) + " impropers, " +
                  std::to_string(n_improper_types) + " improper types)");

  d.type_mass.assign(n_atom_types, NAN);
  d.bond_coeff_k.assign(n_bond_types, NAN);
  d.bond_coeff_r0.assign(n_bond_types, NAN);
  struct ImpCoeff { double mu = NAN, lambda = NAN, v0 = NAN; long n[4] = {0, 0, 0, 0}; bool set = false; };
  std::vector<ImpCoeff> imp_coeff(n_improper_types);
  struct AtomRow { long id; int type; Vec3 x; double diameter, density; int line; };
  std::vector<AtomRow> atoms;
  struct ImpRow { long id, type; long c[4]; int line; };
  std::vector<ImpRow> imps;
  struct BondRow { long id, type, i, j; int line; };
  std::vector<BondRow> bonds;
  std::map<std::string, bool> seen;

  while (k < lines.size()) {
    const Line& head = lines[k];
    if (head.tok.empty()) { ++k; continue; }
    const std::string sec = section_name(head);
    if (sec.empty()) r.fail(head.number, "expected a section keyword, found '" + head.tok[0] + "'");
    if (seen[sec]) r.fail(head.number, "section '" + sec + "' appears twice");
    seen[sec] = true;
    long expected = 0;
    if (sec == "Masses") expected = n_atom_types;
    else if (sec == "Bond Coeffs") expected = n_bond_types;
    else if (sec == "Improper Coeffs") expected = n_improper_types;
    else if (sec == "Atoms") expected = n_atoms;
    else if (sec == "Bonds") expected = n_bonds;
    else if (sec == "Impropers") expected = n_impropers;
    else r.fail(head.number, "section '" + sec + "' is not supported (the lattice model has zero initial "
                                                "velocities, no angles, no dihedrals)");
    ++k;
    long got = 0;
    for (; k < lines.size() && got < expected; ++k) {
      const Line& l = lines[k];
      if (l.tok.empty()) continue;
      if (!section_name(l).empty()) break;
      ++got;
      if (sec == "Masses") {
        const long t = r.to_int(l, 0, "atom type");
        if (t < 1 || t > n_atom_types) r.fail(l.number, "atom type " + std::to_string(t) + " out of range");
        const double m = r.to_real(l, 1, "mass");
        if (!(m > 0)) r.fail(l.number, "mass must be > 0");
        d.type_mass[t - 1] = m;
      } else if (sec == "Bond Coeffs") {
        const long t = r.to_int(l, 0, "bond type");
        if (t < 1 || t > n_bond_types) r.fail(l.number, "bond type " + std::to_string(t) + " out of range");
        d.bond_coeff_k[t - 1] = r.to_real(l, 1, "bond K");
        d.bond_coeff_r0[t - 1] = r.to_real(l, 2, "bond r0");
        if (d.bond_coeff_r0[t - 1] != 0.0)
          r.fail(l.number, "bond r0 must be 0 (zero-rest-length lattice springs)");
      } else if (sec == "Improper Coeffs") {
        const long t = r.to_int(l, 0, "improper type");
        if (t < 1 || t > n_improper_types) r.fail(l.number, "improper type " + std::to_string(t) + " out of range");
        if (l.tok.size() != 8) r.fail(l.number, "improper coeffs need 8 numbers: type mu lambda v0 n5 n6 n7 n8");
        ImpCoeff& c = imp_coeff[t - 1];
        c.mu = r.to_real(l, 1, "mu");
        c.lambda = r.to_real(l, 2, "lambda");
        c.v0 = r.to_real(l, 3, "v0");
        if (!(c.v0 > 0)) r.fail(l.number, "v0 must be > 0");
        for (int q = 0; q < 4; ++q) c.n[q] = r.to_int(l, 4 + q, "node id");
        c.set = true;
      } else if (sec == "Atoms") {
        AtomRow a{};
        a.line = l.number;
        a.id = r.to_int(l, 0, "atom id");
        if (a.id < 1) r.fail(l.number, "atom id " + std::to_string(a.id) + ": ids start at 1");
        const size_t nt = l.tok.size();
        if (nt == 8 || nt == 11) {  // hybrid molecular sphere: id type x y z mol diameter density
          d.hybrid_sphere = true;
          a.type = static_cast<int>(r.to_int(l, 1, "atom type"));
          a.x = {r.to_real(l, 2, "x"), r.to_real(l, 3, "y"), r.to_real(l, 4, "z")};
          r.to_int(l, 5, "molecule id");
          a.diameter = r.to_real(l, 6, "diameter");
          a.density = r.to_real(l, 7, "density");
          if (!(a.diameter > 0) || !(a.density > 0)) r.fail(l.number, "diameter and density must be > 0");
        } else if (nt == 6 || nt == 9) {  // molecular: id mol type x y z
          r.to_int(l, 1, "molecule id");
          a.type = static_cast<int>(r.to_int(l, 2, "atom type"));
          a.x = {r.to_real(l, 3, "x"), r.to_real(l, 4, "y"), r.to_real(l, 5, "z")};
        } else {
          r.fail(l.number, "atom line has " + std::to_string(nt) +
                               " columns; expected 6 (molecular) or 8 (hybrid molecular sphere)");
        }
        if (a.type < 1 || a.type > n_atom_types) r.fail(l.number, "atom type out of range");
        atoms.push_back(a);
      } else if (sec == "Bonds") {
        if (l.tok.size() != 4) r.fail(l.number, "bond line needs: id type i j");
        bonds.push_back({r.to_int(l, 0, "bond id"), r.to_int(l, 1, "bond type"), r.to_int(l, 2, "atom id"),
                         r.to_int(l, 3, "atom id"), l.number});
      } else if (sec == "Impropers") {
        if (l.tok.size() != 6) r.fail(l.number, "improper line needs: id type c1 c2 c3 c4");
        ImpRow im{r.to_int(l, 0, "improper id"), r.to_int(l, 1, "improper type"), {}, l.number};
        for (int q = 0; q < 4; ++q) im.c[q] = r.to_int(l, 2 + q, "atom id");
        imps.push_back(im);
      }
    }
    if (got != expected)
      r.fail(k < lines.size() ? lines[k].number : static_cast<int>(lines.size()),
             "section '" + sec + "' has " + std::to_string(got) + " entries, header says " + std::to_string(expected));
  }
  for (const char* need : {"Atoms", "Impropers", "Improper Coeffs", "Masses"})
    if (!seen[need]) r.fail(static_cast<int>(lines.size()), std::string("section '") + need + "' is missing");
  if (n_bonds > 0 && (!seen["Bonds"] || !seen["Bond Coeffs"]))
    r.fail(static_cast<int>(lines.size()), "sections 'Bonds' and 'Bond Coeffs' are required");

  // Nodes in ascending id order; ids must be unique.
  std::sort(atoms.begin(), atoms.end(), [](const AtomRow& a, const AtomRow& b) { return a.id < b.id; });
  std::unordered_map<long, int> index;
  for (size_t q = 0; q < atoms.size(); ++q) {
    if (!index.emplace(atoms[q].id, static_cast<int>(q)).second)
      r.fail(atoms[q].line, "atom id " + std::to_string(atoms[q].id) + " repeated");
    d.mesh.nodes.push_back(atoms[q].x);
    d.mesh.node_id.push_back(static_cast<int>(atoms[q].id));
    d.atom_type.push_back(atoms[q].type);
    if (d.hybrid_sphere) { d.diameter.push_back(atoms[q].diameter); d.density.push_back(atoms[q].density); }
  }
  auto node_of = [&](long id, int line) {
    auto it = index.find(id);
    if (it == index.end()) r.fail(line, "atom id " + std::to_string(id) + " is not in the Atoms section");
    return it->second;
  };
  for (size_t t = 0; t < d.type_mass.size(); ++t)
    if (std::isnan(d.type_mass[t])) r.fail(1, "Masses: type " + std::to_string(t + 1) + " has no mass");
  for (const auto& b : bonds) {
    if (b.type < 1 || b.type > n_bond_types) r.fail(b.line, "bond type out of range");
    int i = node_of(b.i, b.line), j = node_of(b.j, b.line);
    if (i == j) r.fail(b.line, "bond joins a node to itself");
    d.bonds.push_back({i, j, static_cast<int>(b.type)});
  }
  for (size_t t = 0; t < d.bond_coeff_k.size(); ++t)
    if (std::isnan(d.bond_coeff_k[t])) r.fail(1, "Bond Coeffs: type " + std::to_string(t + 1) + " missing");
  std::sort(imps.begin(), imps.end(), [](const ImpRow& a, const ImpRow& b) { return a.id < b.id; });
  for (const auto& im : imps) {
    if (im.type < 1 || im.type > n_improper_types) r.fail(im.line, "improper type out of range");
    const ImpCoeff& c = imp_coeff[im.type - 1];
    if (!c.set) r.fail(im.line, "improper type " + std::to_string(im.type) + " has no coefficients");
    Hex h;
    for (int q = 0; q < 4; ++q) h[q] = node_of(im.c[q], im.line);
    for (int q = 0; q < 4; ++q) h[4 + q] = node_of(c.n[q], im.line);
    d.mesh.elements.push_back(h);
    d.element_coeff.push_back({c.mu, c.lambda, c.v0});
  }
  d.mesh.element_part.assign(d.mesh.elements.size(), kSubstratePart);
  return d;
}

std::vector<double> LammpsData::node_masses() const {
  std::vector<double> m(mesh.nodes.size());
  for (size_t i = 0; i < m.size(); ++i) {
    if (hybrid_sphere) {
      const double r = 0.5 * diameter[i];  // LAMMPS atom_vec_sphere: 4/3 pi r^3 density
      m[i] = 4.0 * std::numbers::pi / 3.0 * r * r * r * density[i];
    } else {
      m[i] = type_mass[atom_type[i] - 1];
    }
  }
  return m;
}

namespace {
struct File {
  explicit File(const std::string& path) : f(std::fopen(path.c_str(), "w")), path_(path) {
    if (!f) throw std::runtime_error(path + ": cannot write");
  }
  ~File() { if (f) std::fclose(f); }
  void close() {
    if (std::fclose(f) != 0) { f = nullptr; throw std::runtime_error(path_ + ": write failed"); }
    f = nullptr;
  }
  std::FILE* f;
  std::string path_;
};
}  // namespace

void write_lammps_data(const LammpsData& d, const std::string& path) {
  File out(path);
  std::FILE* f = out.f;
  const HexMesh& m = d.mesh;
  std::fprintf(f, "LAMMPS Description\n\n%d\tatoms\n%zu\tbonds\n0\tangles\n0\tdihedrals\n%d\timpropers\n\n",
               m.node_count(), d.bonds.size(), m.element_count());
  std::fprintf(f, "%zu\tatom types\n%zu\tbond types\n0\tangle types\n0\tdihedral types\n%d\timproper types\n\n",
               d.type_mass.size(), d.bond_coeff_k.size(), m.element_count());
  std::fprintf(f, "%.8f\t%.8f\txlo xhi\n%.8f\t%.8f\tylo yhi\n%.8f\t%.8f\tzlo zhi\n\n", d.box.lo.x, d.box.hi.x,
               d.box.lo.y, d.box.hi.y, d.box.lo.z, d.box.hi.z);
  std::fprintf(f, "Masses\n\n");
  for (size_t t = 0; t < d.type_mass.size(); ++t) std::fprintf(f, "%zu %10.8f\n", t + 1, d.type_mass[t]);
  std::fprintf(f, "\nBond Coeffs\n\n");
  for (size_t t = 0; t < d.bond_coeff_k.size(); ++t)
    std::fprintf(f, "%zu %12.9f %12.9f\n", t + 1, d.bond_coeff_k[t], d.bond_coeff_r0[t]);
  std::fprintf(f, "\nImproper Coeffs\n\n");
  for (int e = 0; e < m.element_count(); ++e) {
    const auto& c = d.element_coeff[e];
    const Hex& h = m.elements[e];
    std::fprintf(f, "%d %12.9f %12.9f %12.9f %d %d %d %d\n", e + 1, c.shear_modulus, c.lame_lambda, c.v0,
                 m.external_id(h[4]), m.external_id(h[5]), m.external_id(h[6]), m.external_id(h[7]));
  }
  std::fprintf(f, "\nAtoms\n\n");
  for (int i = 0; i < m.node_count(); ++i) {
    const Vec3& x = m.nodes[i];
    if (d.hybrid_sphere)
      std::fprintf(f, "%d\t%d\t%.10E\t%.10f\t%.10f\t1\t%.10f\t%.10f\n", m.external_id(i), d.atom_type[i], x.x, x.y,
                   x.z, d.diameter[i], d.density[i]);
    else
      std::fprintf(f, "%d 1 %d %.10e %15.10f %15.10f\n", m.external_id(i), d.atom_type[i], x.x, x.y, x.z);
  }
  std::fprintf(f, "\nBonds\n\n");
  for (size_t b = 0; b < d.bonds.size(); ++b)
    std::fprintf(f, "%zu %d %d %d\n", b + 1, d.bonds[b].type, m.external_id(d.bonds[b].i),
                 m.external_id(d.bonds[b].j));
  std::fprintf(f, "\nImpropers\n\n");
  for (int e = 0; e < m.element_count(); ++e) {
    const Hex& h = m.elements[e];
    std::fprintf(f, "%d %d %d %d %d %d\n", e + 1, e + 1, m.external_id(h[0]), m.external_id(h[1]),
                 m.external_id(h[2]), m.external_id(h[3]));
  }
  out.close();
}

AtomFile read_atom_file(const std::string& path) {
  const auto lines = tokenize(read_whole(path));
  Reader r(path);
  AtomFile af;
  size_t k = 0;
  while (k < lines.size() && lines[k].tok.empty()) ++k;
  if (k == lines.size()) r.fail(1, "empty file");
  const long n = r.to_int(lines[k], 0, "count");
  if (n < 0) r.fail(lines[k].number, "negative count");
  for (++k; k < lines.size(); ++k) {
    const Line& l = lines[k];
    if (l.tok.empty()) continue;
    if (l.tok.size() != 2) r.fail(l.number, "expected 'id value'");
    af.id.push_back(static_cast<int>(r.to_int(l, 0, "atom id")));
    af.value.push_back(r.to_real(l, 1, "value"));
  }
  if (static_cast<long>(af.id.size()) != n)
    r.fail(static_cast<int>(lines.size()), "file has " + std::to_string(af.id.size()) + " entries, first line says " +
                                               std::to_string(n));
  return af;
}

std::vector<double> atom_file_values(const AtomFile& file, const HexMesh& mesh, const std::string& source) {
  std::unordered_map<int, int> index;
  for (int i = 0; i < mesh.node_count(); ++i) index[mesh.external_id(i)] = i;
  std::vector<double> v(mesh.node_count(), NAN);
  for (size_t q = 0; q < file.id.size(); ++q) {
    auto it = index.find(file.id[q]);
    if (it == index.end()) throw std::runtime_error(source + ": atom id " + std::to_string(file.id[q]) + " not in mesh");
    v[it->second] = file.value[q];
  }
  for (int i = 0; i < mesh.node_count(); ++i)
    if (std::isnan(v[i])) throw std::runtime_error(source + ": no value for atom id " + std::to_string(mesh.external_id(i)));
  return v;
}

void write_atom_file(const std::string& path, const HexMesh& mesh, const std::vector<double>& values) {
  File out(path);
  std::fprintf(out.f, "%d\n", mesh.node_count());
  for (int i = 0; i < mesh.node_count(); ++i) std::fprintf(out.f, "%d %15.10f\n", mesh.external_id(i), values[i]);
  out.close();
}

}  // namespace metachron

#include "core/io_export.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "core/model/lattice_springs.h"

namespace metachron {
namespace {

// Builds the data-file view of a model whose coefficients were derived (not read from a file).
// Bond types merge only coefficients equal to 1e-12 relative, so the file carries exactly the
// springs the model uses; masses go through the per-atom density column (hybrid sphere), so
// LAMMPS integrates the model's own masses; atom types are the reference's 10 % mass classes.
LammpsData derived_data(const Model& m) {
  LammpsData d;
  d.mesh = m.mesh;
  d.hybrid_sphere = true;
  const auto& rs = m.springs.row_start();
  const auto& col = m.springs.col();
  const auto& w = m.springs.weight();
  std::vector<double> k;
  std::vector<std::pair<int, int>> ij;
  for (int a = 0; a < m.node_count; ++a)
    for (int q = rs[a]; q < rs[a + 1]; ++q)
      if (col[q] > a) { ij.emplace_back(a, col[q]); k.push_back(0.5 * w[q]); }
  const Clustering bt = cluster_uniquetol(k, 1e-12);
  d.bond_coeff_k = bt.representatives;
  d.bond_coeff_r0.assign(bt.representatives.size(), 0.0);
  for (size_t b = 0; b < ij.size(); ++b) d.bonds.push_back({ij[b].first, ij[b].second, bt.cluster_of[b] + 1});
  const Clustering mt = cluster_uniquetol(m.mass, 0.1);
  d.type_mass = mt.representatives;
  constexpr double d_node = 0.3;  // contact diameter of a lattice node (decks)
  const double vol = std::numbers::pi / 6.0 * d_node * d_node * d_node;
  for (int i = 0; i < m.node_count; ++i) {
    d.atom_type.push_back(mt.cluster_of[i] + 1);
    d.diameter.push_back(d_node);
    d.density.push_back(m.mass[i] / vol);
  }
  for (const auto& el : m.volume.elements()) d.element_coeff.push_back({el.shear_modulus, el.lame_lambda, el.v0});
  Box b;
  b.lo = b.hi = m.mesh.nodes.empty() ? Vec3() : m.mesh.nodes[0];
  for (const auto& p : m.mesh.nodes)
    for (int q = 0; q < 3; ++q) { b.lo[q] = std::min(b.lo[q], p[q]); b.hi[q] = std::max(b.hi[q], p[q]); }
  for (int q = 0; q < 3; ++q) { b.lo[q] -= 1.0; b.hi[q] += 1.0; }
  d.box = b;
  return d;
}

void write_deck(const Scene& scene, const Model& m, const std::string& path, bool hybrid) {
  std::ofstream f(path);
  const double s = m.field.magnitude_t / kReferenceFieldT;
  const double rev_per_ms = m.field.rate_rad_per_ms / (2 * std::numbers::pi);
  const double phi0_deg = m.field.initial_angle_rad * 180.0 / std::numbers::pi;
  f << "# LAMMPS deck written by metachron export-lammps: the same model as the metachron job.\n"
    << "# Needs the MOLECULE package and the reference's improper_style octa.\n"
    << "units lj\n"
    << "atom_style " << (hybrid ? "hybrid molecular sphere" : "molecular") << "\n"
    << "boundary p p f\n"
    << "read_data data.lam\n"
    << "bond_style harmonic\nimproper_style octa\n"
    << "displace_atoms all move " << scene.placement_offset.x << " " << scene.placement_offset.y << " "
    << scene.placement_offset.z << "\n"
    << "variable mf1 atomfile forcex.txt\nvariable mf3 atomfile forcez.txt\nvariable mg atomfile gravity.txt\n"
    << "# field: angle phi0 " << (m.field.clockwise ? "-" : "+") << " 2 pi L, L = rev_per_ms * t; forces scaled by |B| / "
    << kReferenceFieldT << " T\n"
    << "variable L equal vdisplace(0," << rev_per_ms << ")\n"
    << "variable phi equal " << phi0_deg << "/180*PI" << (m.field.clockwise ? "-" : "+") << "2*PI*v_L\n"
    << "variable fx atom " << s << "*cos(v_phi)*v_mf1\n"
    << "variable fz atom " << s << "*sin(v_phi)*v_mf1+v_mg\n"
    << "timestep " << m.time_step << "\n"
    << "fix 1 all nve\n";
  if (m.solver.drag_time > 0)
    f << "fix 2 all langevin " << m.solver.temperature << " " << m.solver.temperature << " " << m.solver.drag_time
      << " " << m.solver.seed << "\n";
  f << "fix 3 all addforce v_fx 0.0 v_fz\n";
  auto ids = [&](const std::vector<int>& nodes) {
    std::string s;
    for (int i : nodes) {
      s += ' ';  // appended piecewise: "literal" + std::string trips GCC 12's -Wrestrict (PR 105329)
      s += std::to_string(m.mesh.external_id(i));
    }
    return s;
  };
  if (!m.clamped.empty()) f << "group clamped id" << ids(m.clamped) << "\nfix 5 clamped move linear 0 0 0\n";
  for (int d = 0; d < 3; ++d) {
    std::vector<int> sel;
    for (int i : m.locked)
      if (m.lock_mask[i] != 7 && (m.lock_mask[i] & (1 << d))) sel.push_back(i);
    if (sel.empty()) continue;
    const char* ax = "xyz";
    f << "group lock_" << ax[d] << " id" << ids(sel) << "\nfix " << 6 + d << " lock_" << ax[d] << " setforce "
      << (d == 0 ? "0.0" : "NULL") << " " << (d == 1 ? "0.0" : "NULL") << " " << (d == 2 ? "0.0" : "NULL") << "\n";
  }
  f << "run " << static_cast<long long>(std::ceil(m.solver.duration / m.time_step)) << "\n";
  if (!f) throw std::runtime_error(path + ": write failed");
}

}  // namespace

ExportedFiles export_lammps(const Scene& scene, const Model& m, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
  ExportedFiles out{dir + "/data.lam", dir + "/forcex.txt", dir + "/forcey.txt", dir + "/forcez.txt",
                    dir + "/gravity.txt", dir + "/in.metachron"};
  const bool from_file = scene.coefficients == CoefficientSource::kFile && scene.file;
  const LammpsData data = from_file ? *scene.file : derived_data(m);
  write_lammps_data(data, out.data_file);
  // Magnetic forces in the reference's convention: field of kReferenceFieldT along +x.
  const auto& q = m.magnetic.weight();
  std::vector<double> fx(m.node_count), zero(m.node_count, 0.0), grav(m.node_count);
  for (int i = 0; i < m.node_count; ++i) {
    fx[i] = q[i] * kReferenceFieldT;
    grav[i] = m.gravity_force[3 * i + 2];
  }
  write_atom_file(out.forcex, m.mesh, fx);
  write_atom_file(out.forcey, m.mesh, zero);
  write_atom_file(out.forcez, m.mesh, zero);
  write_atom_file(out.gravity, m.mesh, grav);
  write_deck(scene, m, out.deck, data.hybrid_sphere);
  return out;
}

}  // namespace metachron

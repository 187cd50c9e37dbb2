#include "spec/file_masses.h"

#include <algorithm>
#include <numbers>
#include <numeric>

#include "core/mesh/hex8.h"
#include "core/model/lattice_springs.h"

namespace metachron::spec {

namespace {
constexpr double kReferenceMassTolerance = 0.1;  // uniquetol(m, 0.1) in the reference generator
}

std::vector<double> lumped_masses(const HexMesh& mesh, const std::vector<Material>& mat) {
  std::vector<double> m(mesh.node_count(), 0.0);
  for (int e = 0; e < mesh.element_count(); ++e) {
    hex8::Nodes xs;
    for (int a = 0; a < 8; ++a) xs[a] = mesh.nodes[mesh.elements[e][a]];
    const auto gi = hex8::gauss_integrals(xs);
    for (int a = 0; a < 8; ++a) m[mesh.elements[e][a]] += mat[e].density * gi.shape[a];
  }
  return m;
}

void rederive_file_masses(LammpsData& d, const std::vector<Material>& mat, bool quantise) {
  const std::vector<double> lumped = lumped_masses(d.mesh, mat);
  std::vector<double> mass = lumped;
  std::vector<int> cluster(lumped.size());
  if (quantise) {
    const Clustering c = cluster_uniquetol(lumped, kReferenceMassTolerance);
    cluster = c.cluster_of;
    for (size_t i = 0; i < mass.size(); ++i) mass[i] = c.representatives[cluster[i]];
  } else {
    std::iota(cluster.begin(), cluster.end(), 0);  // one mass type per node
  }
  const int types = cluster.empty() ? 0 : *std::max_element(cluster.begin(), cluster.end()) + 1;
  d.type_mass.assign(types, 0.0);
  d.atom_type.resize(mass.size());
  for (size_t i = 0; i < mass.size(); ++i) {
    d.atom_type[i] = cluster[i] + 1;
    d.type_mass[cluster[i]] = mass[i];
  }
  if (d.hybrid_sphere)
    for (size_t i = 0; i < mass.size(); ++i) {
      // node_masses() = 4/3 pi r^3 density (LAMMPS' rmass of a sphere).
      const double r = 0.5 * d.diameter[i];
      d.density[i] = mass[i] / (4.0 * std::numbers::pi / 3.0 * r * r * r);
    }
}

}  // namespace metachron::spec

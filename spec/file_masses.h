#pragma once
// Node masses of an imported data file re-derived from densities (LammpsData.mass_source).
// One reference mesh file serves decks of different densities: the rolling robot runs the
// metachronal carpet's mesh with cilia density 2000 instead of 4000 (docs/model.md §2.2), so its
// masses are not the file's. The reference generator lumps rho * int N_a dV per node (2x2x2
// Gauss) and then quantises the masses with Matlab's uniquetol(m, 0.1) (docs/model.md §6); this
// repeats that recipe, which reproduces the decks' masses for their densities.
#include <vector>

#include "core/mesh/lammps_data.h"
#include "core/scene/scene.h"

namespace metachron::spec {

// rho_e * int N_a dV summed per node (core units: g/cm^3 * mm^3 = mg).
std::vector<double> lumped_masses(const HexMesh& mesh, const std::vector<Material>& element_material);

// Replaces the file's masses: atom types become the mass clusters (quantised with
// cluster_uniquetol(m, 0.1), core/model/lattice_springs.h) or one type per
// node (lumped), and hybrid-sphere densities are set so that LAMMPS' rmass equals the mass, so
// node_masses() and an exported data file carry the new masses.
void rederive_file_masses(LammpsData& data, const std::vector<Material>& element_material,
                          bool quantise);

}  // namespace metachron::spec

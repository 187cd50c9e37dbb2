// libFuzzer target: the LAMMPS data-file reader (core/mesh/lammps_data.h) on arbitrary text.
// A malformed file must end in a ParseError naming the line, never a crash, a sanitizer report
// or another exception; what parses must be a mesh the rest of the core can walk (every node
// index in range, a mass per node).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/mesh/lammps_data.h"
#include "core/util/errors.h"

using namespace metachron;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  LammpsData d;
  try {
    d = parse_lammps_data(text);
  } catch (const ParseError&) {
    return 0;
  }
  const int n = d.mesh.node_count();
  for (const Hex& hex : d.mesh.elements)
    for (int node : hex)
      if (node < 0 || node >= n) std::abort();
  for (const auto& b : d.bonds)
    if (b.i < 0 || b.i >= n || b.j < 0 || b.j >= n) std::abort();
  if (static_cast<int>(d.node_masses().size()) != n) std::abort();
  // What translation does next with an imported mesh (spec/translate_geometry.cpp).
  try {
    check_mesh(d.mesh);
  } catch (const ModelError&) {
    return 0;
  }
  for (int e = 0; e < d.mesh.element_count(); ++e) (void)d.mesh.centroid(e);
  return 0;
}

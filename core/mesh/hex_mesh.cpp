#include "core/mesh/hex_mesh.h"
#include "core/util/errors.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include "core/mesh/hex8.h"

namespace metachron {

int HexMesh::cilium_count() const {
  int n = 0;
  for (int p : element_part) n = std::max(n, p + 1);
  return n;
}

Vec3 HexMesh::centroid(int e) const {
  Vec3 c;
  for (int a = 0; a < 8; ++a) c += nodes[elements[e][a]];
  return c * 0.125;
}

void assign_cilia(HexMesh& mesh, const std::vector<bool>& flag) {
  const int ne = mesh.element_count();
  // Union-find over flagged elements through shared nodes.
  std::vector<int> parent(ne);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  std::vector<int> owner(mesh.node_count(), -1);
  for (int e = 0; e < ne; ++e) {
    if (!flag[e]) continue;
    for (int n : mesh.elements[e]) {
      if (owner[n] < 0) owner[n] = e;
      else parent[find(e)] = find(owner[n]);
    }
  }
  std::vector<double> min_x(ne, INFINITY);
  for (int e = 0; e < ne; ++e)
    if (flag[e]) min_x[find(e)] = std::min(min_x[find(e)], mesh.centroid(e).x);
  std::vector<int> roots;
  for (int e = 0; e < ne; ++e)
    if (flag[e] && find(e) == e) roots.push_back(e);
  std::sort(roots.begin(), roots.end(), [&](int a, int b) { return min_x[a] < min_x[b]; });
  std::vector<int> index(ne, -1);
  for (size_t k = 0; k < roots.size(); ++k) index[roots[k]] = static_cast<int>(k);
  mesh.element_part.assign(ne, kSubstratePart);
  for (int e = 0; e < ne; ++e)
    if (flag[e]) mesh.element_part[e] = index[find(e)];
}

void check_mesh(const HexMesh& mesh) {
  const int n = mesh.node_count();
  if (n == 0 || mesh.element_count() == 0) throw ModelError("mesh has no nodes or no elements");
  for (int e = 0; e < mesh.element_count(); ++e) {
    const Hex& h = mesh.elements[e];
    for (int a = 0; a < 8; ++a) {
      if (h[a] < 0 || h[a] >= n)
        throw ModelError("element " + std::to_string(e + 1) + ": node index out of range");
      for (int b = 0; b < a; ++b)
        if (h[a] == h[b])
          throw ModelError("element " + std::to_string(e + 1) + ": node " +
                                      std::to_string(mesh.external_id(h[a])) + " repeated");
    }
    hex8::Nodes xs;
    for (int a = 0; a < 8; ++a) xs[a] = mesh.nodes[h[a]];
    if (!(hex8::volume(xs) > 0))
      throw ModelError("element " + std::to_string(e + 1) +
                                  ": non-positive volume (node order must be right-handed)");
  }
  if (!mesh.element_part.empty() && mesh.element_part.size() != mesh.elements.size())
    throw ModelError("element_part size differs from the element count");
}

}  // namespace metachron

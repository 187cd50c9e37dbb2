#include "core/model/volume_term.h"

#include <cmath>

#include "core/mesh/hex8.h"
#include "core/mesh/hex8_kernel.h"
#include "core/util/simd.h"

// Lanes4 values cross inlined helpers only (hex8_kernel.h); GCC reports their ABI note at the end
// of the file, after the header has restored the warning.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace metachron {

VolumeTerm::VolumeTerm(int n, std::vector<VolumeElement> elements) : elements_(std::move(elements)) {
  std::vector<int> count(n + 1, 0);
  for (const auto& el : elements_)
    for (int a = 0; a < 8; ++a) ++count[el.nodes[a] + 1];
  incidence_start_.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) incidence_start_[i + 1] = incidence_start_[i] + count[i + 1];
  incidence_.assign(incidence_start_[n], 0);
  std::vector<int> fill(incidence_start_.begin(), incidence_start_.end() - 1);
  for (int e = 0; e < element_count(); ++e)
    for (int a = 0; a < 8; ++a) incidence_[fill[elements_[e].nodes[a]]++] = e * 8 + a;
}

bool VolumeTerm::element_force(int e, const double* x, double* g) const {
  const VolumeElement& el = elements_[e];
  double xe[24];
  for (int a = 0; a < 8; ++a) {
    const double* p = x + 3 * el.nodes[a];
    xe[3 * a] = p[0]; xe[3 * a + 1] = p[1]; xe[3 * a + 2] = p[2];
  }
  const double J = hex8::volume_gradient_flat(xe, g) / el.v0;
  // "Negative volume!" in the reference; the caller reports it with context.
  const double s = J > 0 ? (el.shear_modulus - el.lame_lambda * std::log(J)) / J : 0.0;
  for (int q = 0; q < 24; ++q) g[q] *= s;
  return J > 0;
}

// Four elements at a time in SIMD lanes (hex8_kernel.h: the same operations as element_force,
// so the same bits); compiled also for x86-64-v3 (AVX2) and picked at run time where it exists.
METACHRON_AVX2_CLONE
void VolumeTerm::element_forces(const double* x, double* scratch, int& inverted) const {
  using hex8::kernel::Lanes4;
  const int ne = element_count(), blocks = ne / 4;
  const int* order = order_.size() == static_cast<size_t>(ne) ? order_.data() : nullptr;
  auto element = [&](int k) { return order ? order[k] : k; };
#pragma omp for schedule(static)
  for (int blk = 0; blk < blocks; ++blk) {
    const int k0 = 4 * blk;
    Lanes4 xe[24], g[24];
    for (int l = 0; l < 4; ++l) {
      const VolumeElement& el = elements_[element(k0 + l)];
      for (int a = 0; a < 8; ++a) {
        const double* p = x + 3 * el.nodes[a];
        xe[3 * a][l] = p[0];
        xe[3 * a + 1][l] = p[1];
        xe[3 * a + 2][l] = p[2];
      }
    }
    Lanes4 V;
    hex8::kernel::volume_gradient(xe, g, V);
    for (int l = 0; l < 4; ++l) {
      const int e = element(k0 + l);
      const VolumeElement& el = elements_[e];
      const double J = V[l] / el.v0;
      const double s = J > 0 ? (el.shear_modulus - el.lame_lambda * std::log(J)) / J : 0.0;
      if (!(J > 0)) {
#pragma omp atomic write
        inverted = e;
      }
      double* out = scratch + 24 * e;
      for (int q = 0; q < 24; ++q) out[q] = g[q][l] * s;
    }
  }
#pragma omp for schedule(static)
  for (int k = 4 * blocks; k < ne; ++k) {
    const int e = element(k);
    if (!element_force(e, x, scratch + 24 * e)) {
#pragma omp atomic write
      inverted = e;
    }
  }
}

int VolumeTerm::add_forces(const double* x, double* f, double* scratch, int threads) const {
  int inverted = -1;
  const int n = static_cast<int>(incidence_start_.size()) - 1;
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    element_forces(x, scratch, inverted);
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) store_xyz(f + 3 * i, load_xyz(f + 3 * i) + gather(i, scratch));
  }
  return inverted;
}

double VolumeTerm::volume(const double* x, int e) const {
  const VolumeElement& el = elements_[e];
  double xe[24], g[24];
  for (int a = 0; a < 8; ++a)
    for (int d = 0; d < 3; ++d) xe[3 * a + d] = x[3 * el.nodes[a] + d];
  return hex8::volume_gradient_flat(xe, g);
}

double VolumeTerm::energy(const double* x) const {
  double w = 0;
  for (int e = 0; e < element_count(); ++e) {
    const auto& el = elements_[e];
    const double lj = std::log(volume(x, e) / el.v0);
    w += el.v0 * (-el.shear_modulus * lj + 0.5 * el.lame_lambda * lj * lj);
  }
  return w;
}

}  // namespace metachron

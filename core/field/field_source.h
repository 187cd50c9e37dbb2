#pragma once
// Sources of a field that varies in space (docs/fields.md): a point dipole, a block permanent
// magnet, a coil pair, a tabulated field. Each is evaluated in its own frame, posed by its
// program in time, and superposed; the uniform rotating field stays the dead load of
// core/model/magnetic_load.h. Units of the core: positions mm, B tesla, gradients T/mm.
#include <array>
#include <string>
#include <vector>

#include "core/field/field_program.h"
#include "core/util/vec3.h"

namespace metachron {

// B and its gradient at a point: grad[i][j] = dB_j / dx_i (T/mm).
struct FieldValue {
  Vec3 b;
  double grad[3][3] = {};
};

enum class FieldSourceKind { kDipole, kBlockMagnet, kCoilPair, kTable };

// A field sampled on a regular grid (the source's frame), trilinearly interpolated.
struct FieldGrid {
  Vec3 origin;                   // mm, the first sample
  Vec3 spacing;                  // mm, > 0
  std::array<int, 3> count{};    // samples per axis, >= 2
  std::vector<Vec3> b;           // T, x fastest: b[(k * ny + j) * nx + i]
};

struct FieldSource {
  std::string name;  // the spec's path, for messages ("field.sources[1]")
  FieldSourceKind kind = FieldSourceKind::kDipole;
  Vec3 position;     // mm: the dipole, the magnet's or coil pair's centre, the grid's frame origin
  // Dipole: (mu0 / 4 pi) m, in T mm^3. Block magnet: its remanence (mu0 M), T, in its frame.
  Vec3 moment;
  Vec3 size;         // block magnet: edge lengths along its frame's axes, mm
  // Coil pair: two coaxial loops of `radius`, `separation` apart along `axis` (unit), each
  // carrying current_turns (A) in the same sense (Helmholtz) or opposite (anti_helmholtz).
  double radius = 0, separation = 0, current_turns = 0;
  bool anti_helmholtz = false;
  Vec3 axis{0, 0, 1};
  FieldGrid grid;
  double start_ms = 0;  // the source is off before
  MotionProgram program;
};

// A source posed at one time: B(x) = s R b(R^T (x - c)).
struct PosedSource {
  const FieldSource* source = nullptr;
  double r[3][3] = {};
  Vec3 centre;
  double scale = 0;
  bool turned = false;  // r is not the identity
};

inline constexpr int kMaxFieldSources = 16;

// All sources at one time; sample() superposes them.
struct FieldSnapshot {
  std::array<PosedSource, kMaxFieldSources> posed{};
  int count = 0;
  FieldValue sample(const Vec3& x) const;
  // d/dx_k of (grad B . m)_i, i.e. sum_j d2 B_j / dx_i dx_k m_j, row-major 3x3, symmetrised
  // (the implicit tangent's curvature term; by central differences of the exact gradient).
  void curvature(const Vec3& x, const Vec3& m, double h[9]) const;
};

class FieldSources {
 public:
  FieldSources() = default;
  explicit FieldSources(std::vector<FieldSource> sources);
  bool empty() const { return sources_.empty(); }
  const std::vector<FieldSource>& sources() const { return sources_; }
  FieldSnapshot at(double t_ms) const;
  // Why the field is not finite at x (the first source that is not, and what is wrong), or "".
  std::string diagnose(const Vec3& x, double t_ms) const;

 private:
  std::vector<FieldSource> sources_;
};

// One source's field in its own frame (no pose, no program): for tests and the closed forms.
FieldValue source_field_local(const FieldSource& s, const Vec3& x);

}  // namespace metachron

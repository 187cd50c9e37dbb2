#include "core/field/field_source.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace metachron {

namespace {

constexpr double kPi = std::numbers::pi;

// --- Point dipole: B = (3 (m.r) r / r^2 - m) / r^3 with m = (mu0 / 4 pi) moment (T mm^3).
FieldValue dipole(const Vec3& m, const Vec3& r) {
  FieldValue v;
  const double r2 = dot(r, r), ir = 1 / std::sqrt(r2), ir3 = ir * ir * ir, ir5 = ir3 * ir * ir;
  const double md = dot(m, r);
  v.b = r * (3 * md * ir5) - m * ir3;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      v.grad[i][j] = 3 * ir5 * (m[i] * r[j] + r[i] * m[j] + (i == j ? md : 0.0)) - 15 * md * r[i] * r[j] * ir5 * ir * ir;
  return v;
}

// --- Block magnet as the charge sheets M.n on its faces (docs/fields.md): a sheet of charge
// sigma (in tesla, mu0 sigma) on the rectangle [p1, p2] x [q1, q2] at height w = 0 adds
//   H_p = sigma/4pi [D_b(a2) - D_b(a1)],  H_q = sigma/4pi [D_a(b2) - D_a(b1)],
//   H_n = sigma/4pi sum_ij (-1)^(i+j) atan(a_i b_j / (w R_ij)),
// a_i = p - p_i, b_j = q - q_j, D_b(a) = ln(b1 + R(a, b1)) - ln(b2 + R(a, b2)), D_a likewise.
// ln(b + R) for b < 0 is written ln((a^2 + w^2) / (R - b)), so that no digits are lost.
struct LogTerm {
  double value;        // ln(b + R) up to the ln(a^2 + w^2) that cancels in a difference when b < 0
  bool negative;       // b < 0: value = -ln(R - b), the ln(a^2 + w^2) left out
  double inv;          // 1 / (b + R)
  double ir;           // 1 / R
};

LogTerm log_term(double b, double a, double w) {
  const double R = std::sqrt(a * a + b * b + w * w), s = a * a + w * w;
  if (b >= 0) return {std::log(b + R), false, 1 / (b + R), 1 / R};
  return {-std::log(R - b), true, (R - b) / s, 1 / R};
}

// ln(b1 + R1) - ln(b2 + R2) at fixed a and w, and its gradient (d/da, d/db, d/dw).
void log_difference(double b1, double b2, double a, double w, double& value, double grad[3]) {
  const LogTerm t1 = log_term(b1, a, w), t2 = log_term(b2, a, w);
  value = t1.value - t2.value;
  if (t1.negative != t2.negative) value += (t1.negative ? 1 : -1) * std::log(a * a + w * w);
  grad[0] = a * t1.ir * t1.inv - a * t2.ir * t2.inv;
  grad[1] = t1.ir - t2.ir;
  grad[2] = w * t1.ir * t1.inv - w * t2.ir * t2.inv;
}

// One face normal to axis n at offset w0, with charge sigma (T) and half sizes hp, hq.
void add_face(const Vec3& x, int n, double w0, double sigma, double hp, double hq, FieldValue& v) {
  const int p = (n + 1) % 3, q = (n + 2) % 3;
  const double a[2] = {x[p] + hp, x[p] - hp}, b[2] = {x[q] + hq, x[q] - hq}, w = x[n] - w0;
  const double k = sigma / (4 * kPi);
  double Hp = 0, Hq = 0, Hn = 0, gp[3] = {}, gq[3] = {};  // g*: d/dp, d/dq, d/dw
  for (int i = 0; i < 2; ++i) {  // H_p: +D_b(a2) - D_b(a1)
    double d, g[3];
    log_difference(b[0], b[1], a[i], w, d, g);
    const double s = i == 0 ? -1 : 1;
    Hp += s * d;
    for (int c = 0; c < 3; ++c) gp[c] += s * g[c];
  }
  for (int j = 0; j < 2; ++j) {  // H_q: +D_a(b2) - D_a(b1), D_a with the roles of a and b swapped
    double d, g[3];
    log_difference(a[0], a[1], b[j], w, d, g);
    const double s = j == 0 ? -1 : 1;
    Hq += s * d;
    gq[0] += s * g[1], gq[1] += s * g[0], gq[2] += s * g[2];
  }
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const double ab = a[i] * b[j];
      if (w == 0 && ab == 0) continue;
      const double R = std::sqrt(a[i] * a[i] + b[j] * b[j] + w * w);
      Hn += ((i + j) % 2 ? -1 : 1) * std::atan(ab / (w * R));
    }
  v.b[p] += k * Hp, v.b[q] += k * Hq, v.b[n] += k * Hn;
  // grad[i][j] = dB_j/dx_i; H is curl- and divergence-free off the sheet.
  const int ax[3] = {p, q, n};
  const double gn[3] = {gp[2], gq[2], -gp[0] - gq[1]};
  for (int c = 0; c < 3; ++c) {
    v.grad[ax[c]][p] += k * gp[c];
    v.grad[ax[c]][q] += k * gq[c];
    v.grad[ax[c]][n] += k * gn[c];
  }
}

FieldValue block_magnet(const Vec3& br, const Vec3& size, const Vec3& x) {
  FieldValue v;
  const Vec3 h = size * 0.5;
  for (int n = 0; n < 3; ++n) {
    if (br[n] == 0) continue;
    const int p = (n + 1) % 3, q = (n + 2) % 3;
    add_face(x, n, +h[n], +br[n], h[p], h[q], v);
    add_face(x, n, -h[n], -br[n], h[p], h[q], v);
  }
  // Inside the magnet B = mu0 (H + M): H is what the sheets give.
  if (std::abs(x.x) < h.x && std::abs(x.y) < h.y && std::abs(x.z) < h.z) v.b += br;
  return v;
}

// Complete elliptic integrals K(k) and E(k) together, by the arithmetic-geometric mean (about five
// square roots to round-off; the library's are several times slower and give one at a time).
void elliptic_ke(double k, double& K, double& E) {
  double a = 1, b = std::sqrt(std::max(0.0, 1 - k * k)), c = k, sum = 0.5 * k * k, power = 0.5;
  for (int n = 0; n < 40 && std::abs(c) > 1e-16 * a; ++n) {
    c = 0.5 * (a - b);
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
    power *= 2;
    sum += power * c * c;
  }
  K = kPi / (2 * a);
  E = K * (1 - sum);
}

// A value with its derivatives along x, y, z (forward mode): the coil's field and its gradient
// come out of one evaluation of the closed form, exact, instead of six more for differences.
struct Dual3 {
  double v = 0, d[3] = {0, 0, 0};
};
Dual3 constant(double v) { return {v, {0, 0, 0}}; }
Dual3 operator+(const Dual3& a, const Dual3& b) { return {a.v + b.v, {a.d[0] + b.d[0], a.d[1] + b.d[1], a.d[2] + b.d[2]}}; }
Dual3 operator-(const Dual3& a, const Dual3& b) { return {a.v - b.v, {a.d[0] - b.d[0], a.d[1] - b.d[1], a.d[2] - b.d[2]}}; }
Dual3 operator*(const Dual3& a, const Dual3& b) {
  return {a.v * b.v, {a.d[0] * b.v + a.v * b.d[0], a.d[1] * b.v + a.v * b.d[1], a.d[2] * b.v + a.v * b.d[2]}};
}
Dual3 operator*(double k, const Dual3& a) { return {k * a.v, {k * a.d[0], k * a.d[1], k * a.d[2]}}; }
Dual3 operator/(const Dual3& a, const Dual3& b) {
  const double q = a.v / b.v, ib = 1 / b.v;
  return {q, {(a.d[0] - q * b.d[0]) * ib, (a.d[1] - q * b.d[1]) * ib, (a.d[2] - q * b.d[2]) * ib}};
}
// f(a) with f' = slope at a.v.
Dual3 chain(const Dual3& a, double value, double slope) {
  return {value, {slope * a.d[0], slope * a.d[1], slope * a.d[2]}};
}
Dual3 sqrt(const Dual3& a) {
  const double r = std::sqrt(a.v);
  return chain(a, r, 0.5 / r);
}

// --- Circular loop (radius a, current I, in A) at the origin, axis z: (B_rho / rho, B_z) at (rho, z),
// from the elliptic-integral closed form; mu0 = 4 pi 1e-4 T mm / A. The complete elliptic
// integrals' derivatives are closed forms of them: dK/dk = E/(k k'^2) - K/k, dE/dk = (E - K)/k.
void loop_field(double a, double I, const Dual3& rho, const Dual3& z, Dual3& brho_over_rho, Dual3& bz) {
  constexpr double kMu0 = 4e-4 * kPi;
  const Dual3 s = constant(a * a) + rho * rho + z * z;
  const Dual3 alpha2 = s - 2 * a * rho, beta2 = s + 2 * a * rho;
  const Dual3 beta = sqrt(beta2);
  const Dual3 k2 = constant(1) - alpha2 / beta2;
  const double kv = std::sqrt(std::max(0.0, k2.v));
  double K, E;
  elliptic_ke(kv, K, E);
  // dK/d(k^2) and dE/d(k^2); below k = 1e-3 their series to O(k^2) (the quotients lose digits).
  const double k2v = kv * kv;
  const double dK_dk2 = kv < 1e-3 ? kPi / 8 + 9 * kPi / 64 * k2v : (E / (kv * (1 - k2v)) - K / kv) / (2 * kv);
  const double dE_dk2 = kv < 1e-3 ? -kPi / 8 - 3 * kPi / 64 * k2v : (E - K) / (2 * k2v);
  const Dual3 Kd = chain(k2, K, dK_dk2), Ed = chain(k2, E, dE_dk2);
  const double C = kMu0 * I / kPi;
  const Dual3 denom = 2 * alpha2 * beta;
  bz = C * ((constant(a * a) - rho * rho - z * z) * Ed + alpha2 * Kd) / denom;
  if (rho.v < 1e-6 * a) {
    // On the axis: B_rho/rho's limit 3 mu0 I a^2 z / (4 (a^2 + z^2)^(5/2)), even in rho.
    const Dual3 q = constant(a * a) + z * z;
    const double qv52 = std::pow(q.v, 2.5);
    brho_over_rho = (3 * kMu0 * I * a * a / 4) * z / chain(q, qv52, 2.5 * qv52 / q.v);
    return;
  }
  brho_over_rho = C * z * (s * Ed - alpha2 * Kd) / (denom * rho * rho);
}

FieldValue coil_pair(const FieldSource& s, const Vec3& x) {
  FieldValue v;
  Dual3 bd[3];
  for (int side = -1; side <= 1; side += 2) {
    const Vec3 r = x - s.axis * (0.5 * side * s.separation);
    const double zv = dot(r, s.axis);
    const Vec3 radial = r - s.axis * zv;
    // z = axis . r, radial = r - axis z: d z/dx_i = axis_i, d radial_j/dx_i = delta_ij - axis_i axis_j.
    const Dual3 z{zv, {s.axis.x, s.axis.y, s.axis.z}};
    Dual3 rad[3];
    for (int j = 0; j < 3; ++j) {
      rad[j].v = radial[j];
      for (int i = 0; i < 3; ++i) rad[j].d[i] = (i == j ? 1.0 : 0.0) - s.axis[i] * s.axis[j];
    }
    const Dual3 rho2 = rad[0] * rad[0] + rad[1] * rad[1] + rad[2] * rad[2];
    // On the axis rho's own derivative is undefined (B is smooth there): rho enters as a value only.
    const Dual3 rho = rho2.v > 1e-24 * s.radius * s.radius ? sqrt(rho2) : constant(std::sqrt(rho2.v));
    Dual3 br_r, bz;
    const double current = s.anti_helmholtz && side > 0 ? -s.current_turns : s.current_turns;
    loop_field(s.radius, current, rho, z, br_r, bz);
    for (int j = 0; j < 3; ++j) bd[j] = bd[j] + s.axis[j] * bz + br_r * rad[j];
  }
  for (int j = 0; j < 3; ++j) {
    v.b[j] = bd[j].v;
    for (int i = 0; i < 3; ++i) v.grad[i][j] = bd[j].d[i];
  }
  return v;
}

// --- Tabulated: trilinear on the grid; outside it, NaN (FieldSources::diagnose says so).
FieldValue table(const FieldGrid& g, const Vec3& x) {
  FieldValue v;
  int c[3];
  double f[3];
  for (int d = 0; d < 3; ++d) {
    const double u = (x[d] - g.origin[d]) / g.spacing[d];
    const double top = g.count[d] - 1;
    if (!(u >= -1e-9 && u <= top + 1e-9)) {
      v.b = {NAN, NAN, NAN};
      return v;
    }
    c[d] = std::clamp(static_cast<int>(std::floor(u)), 0, g.count[d] - 2);
    f[d] = std::clamp(u - c[d], 0.0, 1.0);
  }
  const int nx = g.count[0], ny = g.count[1];
  for (int corner = 0; corner < 8; ++corner) {
    const int o[3] = {corner & 1, (corner >> 1) & 1, (corner >> 2) & 1};
    double w[3], dw[3];
    for (int d = 0; d < 3; ++d) {
      w[d] = o[d] ? f[d] : 1 - f[d];
      dw[d] = (o[d] ? 1.0 : -1.0) / g.spacing[d];
    }
    const Vec3& b = g.b[(static_cast<size_t>(c[2] + o[2]) * ny + (c[1] + o[1])) * nx + (c[0] + o[0])];
    v.b += b * (w[0] * w[1] * w[2]);
    const double dd[3] = {dw[0] * w[1] * w[2], w[0] * dw[1] * w[2], w[0] * w[1] * dw[2]};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) v.grad[i][j] += dd[i] * b[j];
  }
  return v;
}

bool finite(const FieldValue& v) {
  bool ok = std::isfinite(v.b.x) && std::isfinite(v.b.y) && std::isfinite(v.b.z);
  for (const auto& row : v.grad)
    for (double g : row) ok = ok && std::isfinite(g);
  return ok;
}

void add_posed(const PosedSource& p, const Vec3& x, FieldValue& out) {
  const Vec3 d = x - p.centre;
  if (!p.turned) {
    const FieldValue l = source_field_local(*p.source, d);
    out.b += l.b * p.scale;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.grad[i][j] += p.scale * l.grad[i][j];
    return;
  }
  Vec3 xl;  // R^T d
  for (int i = 0; i < 3; ++i) xl[i] = p.r[0][i] * d.x + p.r[1][i] * d.y + p.r[2][i] * d.z;
  const FieldValue l = source_field_local(*p.source, xl);
  for (int i = 0; i < 3; ++i) out.b[i] += p.scale * (p.r[i][0] * l.b.x + p.r[i][1] * l.b.y + p.r[i][2] * l.b.z);
  double t[3][3];  // G_l R^T
  for (int n = 0; n < 3; ++n)
    for (int j = 0; j < 3; ++j) t[n][j] = l.grad[n][0] * p.r[j][0] + l.grad[n][1] * p.r[j][1] + l.grad[n][2] * p.r[j][2];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.grad[i][j] += p.scale * (p.r[i][0] * t[0][j] + p.r[i][1] * t[1][j] + p.r[i][2] * t[2][j]);
}

}  // namespace

FieldValue source_field_local(const FieldSource& s, const Vec3& x) {
  switch (s.kind) {
    case FieldSourceKind::kDipole: return dipole(s.moment, x);
    case FieldSourceKind::kBlockMagnet: return block_magnet(s.moment, s.size, x);
    case FieldSourceKind::kCoilPair: return coil_pair(s, x);
    case FieldSourceKind::kTable: return table(s.grid, x);
  }
  return {};
}

FieldValue FieldSnapshot::sample(const Vec3& x) const {
  FieldValue v;
  for (int k = 0; k < count; ++k) add_posed(posed[k], x, v);
  return v;
}

void FieldSnapshot::curvature(const Vec3& x, const Vec3& m, double h[9]) const {
  constexpr double eps = 1e-4;  // mm
  for (int k = 0; k < 3; ++k) {
    Vec3 e;
    e[k] = eps;
    const FieldValue p = sample(x + e), q = sample(x - e);
    for (int i = 0; i < 3; ++i) {
      double d = 0;
      for (int j = 0; j < 3; ++j) d += (p.grad[i][j] - q.grad[i][j]) * m[j];
      h[3 * k + i] = d / (2 * eps);
    }
  }
  for (int i = 0; i < 3; ++i)
    for (int k = i + 1; k < 3; ++k) h[3 * i + k] = h[3 * k + i] = 0.5 * (h[3 * i + k] + h[3 * k + i]);
}

FieldSources::FieldSources(std::vector<FieldSource> sources) : sources_(std::move(sources)) {
  if (sources_.size() > kMaxFieldSources) sources_.resize(kMaxFieldSources);
}

FieldSnapshot FieldSources::at(double t) const {
  FieldSnapshot snap;
  for (const FieldSource& s : sources_) {
    if (t < s.start_ms) continue;
    const MotionState st = motion_at(s.program, {0, 1, s.position}, t - s.start_ms);
    PosedSource& p = snap.posed[snap.count++];
    p.source = &s;
    rotation_matrix(s.program.axis, st.angle_rad, p.r);
    p.turned = st.angle_rad != 0;
    p.centre = st.position;
    p.scale = st.scale;
  }
  return snap;
}

std::string FieldSources::diagnose(const Vec3& x, double t) const {
  const FieldSnapshot snap = at(t);
  for (int k = 0; k < snap.count; ++k) {
    FieldValue v;
    add_posed(snap.posed[k], x, v);
    if (finite(v)) continue;
    const FieldSource& s = *snap.posed[k].source;
    if (s.kind == FieldSourceKind::kTable) return s.name + ": the body reached a point outside the table's grid";
    return s.name + ": the field is not finite where the body is (a node on the source: a magnet's edge, "
                    "a coil's wire or the dipole itself)";
  }
  return "";
}

}  // namespace metachron

// The per-contact hot path: docs/contact.md §3-§4 for pair_style granular / fix wall/gran
// granular, and pair_gran_hooke_history.cpp's shear handling for the classic law.
// Every branch is on a field of the compiled law (the same for all contacts of a loop), so the
// branches are perfectly predicted; no allocation, no virtual call.
#include <cmath>
#include <numbers>

#include "core/contact/contact_law.h"

namespace metachron::contact {
namespace {

constexpr double kPi = std::numbers::pi;
// Frame-rotation threshold relative to the Coulomb cap (docs/contact.md §4.3, LAMMPS EPSILON).
constexpr double kFrameEpsilon = 1e-10;

inline double dot3(const double a[3], const double b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline double norm3(const double a[3]) { return std::sqrt(dot3(a, a)); }

struct NormalElastic {
  double force;  // F_ne
  double knfac;  // the normal stiffness entering tsuji damping: k_n (hooke) or k_n * a
  double a;      // contact radius
  double window = 1;  // the cohesive zone's fraction of the adhesion across a gap (1 in contact)
  bool gap = false;   // across the cohesive zone's gap: no contact patch
};

// JKR contact radius for an overlap delta (may be negative while the pair is still attached):
// delta = a^2/R - 2 sqrt(pi gamma a / E) is a quartic in a,
//   a^4 - 2 R delta a^2 - (4 pi gamma R^2 / E) a + R^2 delta^2 = 0,
// whose physical (largest real) root LAMMPS takes in closed form (Ferrari; Parteli et al. 2014).
// The clamps at 0 guard rounding in the square roots, as pair_granular.cpp does, so the same
// root comes out.
inline double jkr_contact_radius(double delta, double R, double E, double gamma) {
  const double dR = delta * R;
  const double R2 = R * R;
  const double cohesive = gamma * gamma * R2 * R2 * E;
  const double c1 = 27.0 * kPi * kPi * cohesive;
  const double c2 = 8.0 * dR * dR * dR * E * E * E;
  const double disc = std::fmax(0.0, cohesive * (c1 + 2.0 * c2));
  const double cubic = std::cbrt(c1 + c2 + 3.0 * std::sqrt(3.0) * kPi * std::sqrt(disc));
  const double resolvent = 4.0 * dR * dR * E / cubic + cubic / E;
  const double w = std::sqrt(std::fmax(0.0, 2.0 * dR + resolvent));
  const double rest =
      std::fmax(0.0, 4.0 * dR - resolvent + 6.0 * std::sqrt(6.0) * gamma * kPi * R2 / (E * w));
  return (w + std::sqrt(rest)) / std::sqrt(6.0);
}

// Step 1: elastic normal force.
inline NormalElastic normal_elastic(const ContactLaw& law, double delta, double R) {
  if (law.models.normal == NormalModel::kJkr) {
    const double E = law.jkr_modulus;
    const double gamma = law.cohesion;
    const double a = jkr_contact_radius(delta, R, E, gamma);
    const double a2 = a * a;
    const double knfac = law.k_n * a;
    // Hertz part k_n a^3/R minus the adhesive neck 2 pi a^2 sqrt(4 gamma E/(pi a)).
    const double force = knfac * a2 / R - 2.0 * kPi * a2 * std::sqrt(4.0 * gamma * E / (kPi * a));
    return {force, knfac, a};
  }
  if (law.models.normal == NormalModel::kCohesiveZone && delta <= 0) {
    // Across a gap: adhesion only, falling smoothly from the pull-off force to 0 at delta_c.
    const double w = cohesive_window(-delta, law.cohesive_length);
    return {-adhesion_pulloff(NormalModel::kCohesiveZone, law.cohesion, R) * w, 0.0, 0.0, w, true};
  }
  const double a = std::sqrt(delta * R);
  double knfac = law.k_n;
  double force = knfac * delta;  // hooke
  if (law.models.normal != NormalModel::kHooke) {  // hertz-type: stiffness grows with a
    force *= a;
    knfac *= a;
  }
  // DMT: constant adhesion 4 pi gamma R inside the contact only (jumps to 0 at separation);
  // the cohesive zone the same inside the contact (and continues across the gap, above).
  if (law.models.normal == NormalModel::kDmt || law.models.normal == NormalModel::kCohesiveZone)
    force -= adhesion_pulloff(law.models.normal, law.cohesion, R);
  return {force, knfac, a};
}

// Step 2: the damping prefactor eta (F_damp = -eta v_n); also scales gamma_t (step 5).
inline double damping_prefactor(const ContactLaw& law, const NormalElastic& ne, double m_eff) {
  double scale = 0;
  switch (law.models.damping) {
    case DampingModel::kVelocity: scale = 1.0; break;
    case DampingModel::kMassVelocity: scale = m_eff; break;
    case DampingModel::kViscoelastic: scale = ne.a * m_eff; break;
    case DampingModel::kTsuji: scale = std::sqrt(m_eff * ne.knfac); break;
  }
  // Across the cohesive zone's gap the damping fades with its adhesion, so that the normal
  // force stays continuous in the gap at any velocity (the damping models other than
  // viscoelastic and tsuji do not vanish at zero overlap).
  return law.eta_n0 * scale * ne.window;
}

inline bool is_force_history(TangentialModel t) {
  return t == TangentialModel::kMindlinForce || t == TangentialModel::kMindlinRescaleForce;
}
inline bool is_rescaled(TangentialModel t) {
  return t == TangentialModel::kMindlinRescale || t == TangentialModel::kMindlinRescaleForce;
}

// Steps 5-8 for the history models. Returns whether the Coulomb cap was active.
inline bool tangential_with_history(const ContactLaw& law, double a, const double n[3],
                                    const double vt[3], double damp_t, double f_scrit, double dt,
                                    bool setup_step, TangentialHistory& h, double ft[3]) {
  const TangentialModel model = law.models.tangential;
  const bool force_history = is_force_history(model);
  // Step 5: linear_history has a constant k_T; Mindlin's grows with the contact radius.
  const double k_T = stick_stiffness(law, a);
  double* xi = h.xi;

  // Step 6: on unloading shrink the history with the contact radius, also on setup steps.
  if (is_rescaled(model) && a < h.a_prev) {
    const double shrink = a / h.a_prev;
    xi[0] *= shrink;
    xi[1] *= shrink;
    xi[2] *= shrink;
  }

  if (!setup_step) {
    // Step 7: rotate the history into the current tangent plane, keeping its magnitude
    // (Luding 2008 eq. 17). Skipped when the out-of-plane part is negligible next to the cap.
    const double s = dot3(xi, n);
    const bool rotate = force_history ? std::fabs(s) > kFrameEpsilon * f_scrit
                                      : std::fabs(s) * k_T > kFrameEpsilon * f_scrit;
    if (rotate) {
      const double before = norm3(xi);
      xi[0] -= s * n[0];
      xi[1] -= s * n[1];
      xi[2] -= s * n[2];
      const double after = norm3(xi);
      const double restore = after > 0 ? before / after : 0.0;
      xi[0] *= restore;
      xi[1] *= restore;
      xi[2] *= restore;
    }
    // Advance: displacement history integrates v_t; force history integrates -k_T v_t
    // (Thornton et al. 2013 eq. 18), so a stiffening contact does not raise F_t by itself.
    const double rate = force_history ? -k_T * dt : dt;
    xi[0] += rate * vt[0];
    xi[1] += rate * vt[1];
    xi[2] += rate * vt[2];
    if (is_rescaled(model)) h.a_prev = a;
  }

  // Step 8: elastic + viscous tangential force, then the Coulomb cap.
  for (int k = 0; k < 3; ++k)
    ft[k] = (force_history ? xi[k] : -k_T * xi[k]) - damp_t * vt[k];
  const double fs = norm3(ft);
  if (!(fs > f_scrit)) return false;
  if (norm3(xi) != 0.0) {
    // Reset the history so that re-evaluating it gives exactly the capped force (slip).
    // k_T == 0 (a zero-area contact) cannot be inverted; LAMMPS would store inf there, we keep
    // the history, which the next real contact step overwrites anyway.
    for (int k = 0; k < 3; ++k) {
      const double capped = f_scrit * ft[k] / fs;
      if (force_history)
        xi[k] = capped + damp_t * vt[k];
      else if (k_T != 0.0)
        xi[k] = -(capped + damp_t * vt[k]) / k_T;
      ft[k] = capped;
    }
  } else {
    ft[0] = ft[1] = ft[2] = 0.0;  // LAMMPS: no history, no friction force over the cap
  }
  return true;
}

// linear_nohistory: purely viscous friction, capped at F_scrit (pair_granular.cpp's
// "classic pair gran/hooke" branch).
inline bool tangential_no_history(const double vt[3], double damp_t, double f_scrit,
                                  double ft[3]) {
  const double vrel = norm3(vt);
  const double fs = damp_t * vrel;
  const double per_velocity = vrel != 0.0 ? std::fmin(f_scrit, fs) / vrel : 0.0;
  for (int k = 0; k < 3; ++k) ft[k] = -per_velocity * vt[k];
  return fs > f_scrit;
}

// Mollified Coulomb (docs/contact.md §4.7), no history: F_t = -F_scrit f(|v_t|/eps_v) v_t/|v_t|
// with IPC's C1 mollifier f(y) = y (2 - y) below 1 and 1 beyond, so the force per unit slip
// speed is F_scrit (2 - y)/eps_v below eps_v (finite at rest) and F_scrit/|v_t| above.
inline bool tangential_mollified(const double vt[3], double f_scrit, double slip_velocity, double ft[3]) {
  const double speed = norm3(vt);
  const double y = speed / slip_velocity;
  const double per_velocity = y < 1.0 ? f_scrit * (2.0 - y) / slip_velocity : f_scrit / speed;
  for (int k = 0; k < 3; ++k) ft[k] = -per_velocity * vt[k];
  return y >= 1.0;
}

// pair_style gran/hooke/history (docs/contact.md §5). Differs from the granular path in the order
// of the history update (increment, then drop the normal component without restoring the
// magnitude), in the cap (xmu |F_n|) and in gamma_t (an absolute rate times m_eff).
void hooke_history_force(const ContactLaw& law, double delta, double m_eff, const double n[3],
                         const double v_rel[3], double dt, bool setup_step, TangentialHistory& h,
                         double f_out[3], ContactForceParts* parts) {
  const double vn = dot3(v_rel, n);
  double vt[3];
  for (int k = 0; k < 3; ++k) vt[k] = v_rel[k] - vn * n[k];

  const double f_elastic = law.k_n * delta;
  const double f_damp = -m_eff * law.eta_n0 * vn;
  double f_normal = f_elastic + f_damp;
  if (law.models.limit_damping && f_normal < 0.0) f_normal = 0.0;

  double* xi = h.xi;
  if (!setup_step) {
    xi[0] += vt[0] * dt;
    xi[1] += vt[1] * dt;
    xi[2] += vt[2] * dt;
  }
  const double shrmag = norm3(xi);  // before the projection, as LAMMPS tests it
  if (!setup_step) {
    const double s = dot3(xi, n);
    xi[0] -= s * n[0];
    xi[1] -= s * n[1];
    xi[2] -= s * n[2];
  }

  const double damp_t = m_eff * law.hooke_gamma_t;
  double ft[3];
  for (int k = 0; k < 3; ++k) ft[k] = -(law.k_t * xi[k] + damp_t * vt[k]);
  const double fs = norm3(ft);
  const double f_cap = law.friction * std::fabs(f_normal);
  const bool slipped = fs > f_cap;
  if (slipped) {
    if (shrmag != 0.0) {
      const double ratio = f_cap / fs;
      for (int k = 0; k < 3; ++k) {
        // xi + damp_t v_t / k_t scaled to the cap: -(k_t xi + damp_t v_t) becomes the capped force.
        if (law.k_t != 0.0) {
          const double viscous = damp_t * vt[k] / law.k_t;
          xi[k] = ratio * (xi[k] + viscous) - viscous;
        }
        ft[k] *= ratio;
      }
    } else {
      ft[0] = ft[1] = ft[2] = 0.0;
    }
  }

  for (int k = 0; k < 3; ++k) f_out[k] = f_normal * n[k] + ft[k];
  if (parts) {
    parts->normal_elastic = f_elastic;
    parts->normal_damping = f_damp;
    parts->normal_total = f_normal;
    for (int k = 0; k < 3; ++k) parts->tangential[k] = ft[k];
    parts->critical_force = f_cap;
    parts->contact_radius = 0.0;  // not defined for the classic Hooke law
    parts->slipped = slipped;
  }
}

}  // namespace

void contact_force(const ContactLaw& law, double delta, double R_eff, double m_eff,
                   const double n[3], const double v_rel[3], double dt, bool setup_step,
                   TangentialHistory& h, double f_out[3], ContactForceParts* parts, double fixed_cap) {
  if (law.classic_hooke_history) {
    hooke_history_force(law, delta, m_eff, n, v_rel, dt, setup_step, h, f_out, parts);
    return;
  }

  // Steps 1-2: normal force.
  const NormalElastic ne = normal_elastic(law, delta, R_eff);
  const double vn = dot3(v_rel, n);
  const double eta = damping_prefactor(law, ne, m_eff);
  const double f_damp = -eta * vn;
  double f_ntot = ne.force + f_damp;
  if (law.models.limit_damping && f_ntot < 0.0) f_ntot = 0.0;

  // Step 3: the normal force the Coulomb cap refers to. For the adhesive models it is measured
  // from the pull-off point (F_ne + 2 F_pulloff), without the damping term. (23Jun2022's
  // pair_granular.cpp computes the DMT F_pulloff from a local `coh` that only its JKR branch
  // assigns; models.legacy_friction_cap reproduces that build (coh = 0), otherwise the
  // documented 4 pi gamma R of docs/contact.md §4.2 is used.)
  double f_n0;
  switch (law.models.normal) {
    case NormalModel::kDmt:
      if (law.models.legacy_friction_cap) {
        f_n0 = std::fabs(ne.force);
        break;
      }
      f_n0 = std::fabs(ne.force + 2.0 * adhesion_pulloff(NormalModel::kDmt, law.cohesion, R_eff));
      break;
    case NormalModel::kJkr:  // JKR assigns its cohesion before the cap: no legacy difference
      f_n0 = std::fabs(ne.force + 2.0 * adhesion_pulloff(NormalModel::kJkr, law.cohesion, R_eff));
      break;
    case NormalModel::kCohesiveZone: {
      // The DMT cap measured from the pull-off point of the adhesion acting now (F_po inside
      // the contact, F_po w across the gap): mu F_po w at zero overlap and across the gap,
      // falling to 0 with the adhesion. The legacy cap (|F_ne|) is the same across the gap.
      // The agitation load stands in for the floor's thermal kicks, which load every touching
      // node whatever its share of the weight; it fades with the same window.
      const double f_adh = adhesion_pulloff(NormalModel::kCohesiveZone, law.cohesion, R_eff) * ne.window;
      f_n0 = law.models.legacy_friction_cap ? std::fabs(ne.force) : std::fabs(ne.force + 2.0 * f_adh);
      f_n0 += law.agitation_load * ne.window;
      break;
    }
    default:
      f_n0 = std::fabs(f_ntot);
  }
  // The implicit solver holds the cap fixed within a step (a lagged Coulomb limit).
  const double f_scrit = fixed_cap >= 0 ? fixed_cap : law.friction * f_n0;

  // Step 4: tangential relative velocity (omega == 0: no rolling terms).
  double vt[3];
  for (int k = 0; k < 3; ++k) vt[k] = v_rel[k] - vn * n[k];

  // Steps 5-8.
  const double damp_t = law.tangential_damping_ratio * eta;
  double ft[3];
  // Across the cohesive zone's gap there is no contact patch: no spring, no history (it would
  // kick on landing); the tangential damping fades with the adhesion, capped as in contact.
  // The mollified law keeps no history either.
  const bool mollified = law.models.tangential == TangentialModel::kMollifiedCoulomb;
  if (ne.gap || mollified) h = {};
  const bool slipped =
      mollified
          ? tangential_mollified(vt, f_scrit, law.slip_velocity, ft)
      : law.models.tangential == TangentialModel::kLinearNoHistory || ne.gap
          ? tangential_no_history(vt, damp_t, f_scrit, ft)
          : tangential_with_history(law, ne.a, n, vt, damp_t, f_scrit, dt, setup_step, h, ft);

  // Step 9.
  for (int k = 0; k < 3; ++k) f_out[k] = f_ntot * n[k] + ft[k];
  if (parts) {
    parts->normal_elastic = ne.force;
    parts->normal_damping = f_damp;
    parts->normal_total = f_ntot;
    for (int k = 0; k < 3; ++k) parts->tangential[k] = ft[k];
    parts->critical_force = f_scrit;
    parts->contact_radius = ne.a;
    parts->slipped = slipped;
  }
}

}  // namespace metachron::contact

#include "core/model/compile.h"
#include "core/util/errors.h"

#include <cstdio>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>

#include "core/mesh/hex8.h"
#include "core/util/units.h"

namespace metachron {
namespace {

// Selector boxes are inclusive with a small absolute tolerance (1e-9 m = 1e-6 mm) so that
// exact-equality slabs of the reference decks (y == 2, z == 4.8) select what LAMMPS selects.
constexpr double kSelectTol = 1e-6;

std::vector<int> select(const HexMesh& mesh, const NodeSelector& s) {
  std::vector<int> out;
  for (int i = 0; i < mesh.node_count(); ++i)
    if (s.box.contains(mesh.nodes[i], kSelectTol)) out.push_back(i);
  return out;
}

void build_springs_volume_masses(const Scene& s, Model& m) {
  const HexMesh& mesh = s.mesh;
  const int n = mesh.node_count(), ne = mesh.element_count();
  std::vector<VolumeElement> vol(ne);
  if (s.coefficients == CoefficientSource::kFile) {
    if (!s.file) throw ModelError("file coefficients requested but no data file given");
    const LammpsData& d = *s.file;
    if (d.mesh.node_count() != n || d.mesh.element_count() != ne)
      throw ModelError("data file does not match the scene mesh");
    std::vector<SpringPair> pairs;
    pairs.reserve(d.bonds.size());
    for (const auto& b : d.bonds) pairs.push_back({b.i, b.j, d.bond_coeff_k[b.type - 1]});
    m.springs = LatticeSprings(n, pairs);
    for (int e = 0; e < ne; ++e) {
      const auto& c = d.element_coeff[e];
      vol[e] = {mesh.elements[e], c.shear_modulus, c.lame_lambda, c.v0};
    }
    m.mass = d.node_masses();
  } else {
    std::vector<double> mu(ne);
    for (int e = 0; e < ne; ++e) mu[e] = s.element_material[e].shear_modulus;
    m.springs = LatticeSprings(n, derive_springs(mesh, mu));
    m.mass.assign(n, 0.0);
    for (int e = 0; e < ne; ++e) {
      hex8::Nodes xs;
      for (int a = 0; a < 8; ++a) xs[a] = mesh.nodes[mesh.elements[e][a]];
      const auto gi = hex8::gauss_integrals(xs);
      const Material& mat = s.element_material[e];
      vol[e] = {mesh.elements[e], mat.shear_modulus, mat.lame_lambda, hex8::volume(xs)};
      for (int a = 0; a < 8; ++a) m.mass[mesh.elements[e][a]] += mat.density * gi.shape[a];
    }
  }
  for (int i = 0; i < n; ++i)
    if (!(m.mass[i] > 0))
      throw ModelError("node " + std::to_string(mesh.external_id(i)) +
                                  " has no mass (not part of any element, or zero density)");
  m.volume = VolumeTerm(n, std::move(vol));
}

void build_constraints(const Scene& s, Model& m) {
  const int n = m.node_count;
  m.lock_mask.assign(n, 0);
  for (const auto& c : s.constraints.clamped)
    for (int i : select(s.mesh, c)) {
      if (m.lock_mask[i] != 7) m.clamped.push_back(i);
      m.lock_mask[i] = 7;
    }
  std::sort(m.clamped.begin(), m.clamped.end());
  for (const auto& l : s.constraints.locks)
    for (int i : select(s.mesh, l.nodes))
      m.lock_mask[i] |= (l.x ? 1 : 0) | (l.y ? 2 : 0) | (l.z ? 4 : 0);
  for (int i = 0; i < n; ++i)
    if (m.lock_mask[i]) m.locked.push_back(i);
  m.inv_mass.resize(n);
  for (int i = 0; i < n; ++i) m.inv_mass[i] = m.lock_mask[i] == 7 ? 0.0 : 1.0 / m.mass[i];
  if (static_cast<int>(m.clamped.size()) == n) throw ModelError("every node is clamped");
}

void build_cilia(Model& m) {
  const HexMesh& mesh = m.mesh;
  const int nc = mesh.cilium_count();
  m.cilia.assign(nc, {});
  std::vector<int> cil_of(mesh.node_count(), -1);
  std::vector<bool> in_body(mesh.node_count(), false);
  for (int e = 0; e < mesh.element_count(); ++e) {
    const int p = mesh.element_part[e];
    for (int a : mesh.elements[e]) {
      if (p >= 0) cil_of[a] = p;
      else in_body[a] = true;
    }
  }
  for (int i = 0; i < mesh.node_count(); ++i) {
    if (cil_of[i] >= 0) m.cilia[cil_of[i]].nodes.push_back(i);
    else m.body_nodes.push_back(i);
  }
  for (auto& c : m.cilia) {
    for (int i : c.nodes)
      if (in_body[i]) c.root_nodes.push_back(i);
    if (c.root_nodes.empty())
      for (int i : c.nodes)
        if (m.lock_mask[i] == 7) c.root_nodes.push_back(i);
    Vec3 centroid, root;
    for (int i : c.nodes) centroid += mesh.nodes[i];
    centroid *= 1.0 / c.nodes.size();
    if (c.root_nodes.empty()) {
      // Free cilium: take the lowest layer as its root.
      double zmin = INFINITY;
      for (int i : c.nodes) zmin = std::min(zmin, mesh.nodes[i].z);
      for (int i : c.nodes)
        if (mesh.nodes[i].z <= zmin + kSelectTol) c.root_nodes.push_back(i);
    }
    for (int i : c.root_nodes) root += mesh.nodes[i];
    root *= 1.0 / c.root_nodes.size();
    Vec3 axis = centroid - root;
    const double len = norm(axis);
    if (len == 0) { c.tip_nodes = c.nodes; continue; }
    axis *= 1.0 / len;
    double pmax = -INFINITY;
    for (int i : c.nodes) pmax = std::max(pmax, dot(mesh.nodes[i] - root, axis));
    for (int i : c.nodes)
      if (dot(mesh.nodes[i] - root, axis) >= pmax - 1e-3 * pmax) c.tip_nodes.push_back(i);
  }
}

contact::ContactLaw compile_law(const ContactChoice& c, const char* where, bool wall) {
  std::vector<std::string> problems;
  if (c.classic_hooke_history) problems = contact::validate_all(c.hooke);
  else problems = contact::validate_all(c.material, c.models);
  if (!problems.empty()) {
    std::string msg;
    for (const auto& p : problems) msg += (msg.empty() ? "" : "; ") + std::string(where) + p;
    throw ModelError(msg);
  }
  if (c.classic_hooke_history) return contact::make_hooke_history_law(c.hooke);
  return wall ? contact::make_wall_law(c.models, c.material, c.legacy_wall_stiffness)
              : contact::make_pair_law(c.models, c.material, c.material);
}

void build_contact(const Scene& s, Model& m) {
  const ContactSettings& c = s.contact;
  if (!(c.node_diameter > 0)) throw ModelError("contact.node_diameter_m must be > 0");
  if (c.wall.enabled) {
    m.wall.enabled = true;
    m.wall.law = compile_law(c.wall, "contact.wall.", true);
    m.wall.height = c.wall.height;
    m.wall.radius = 0.5 * c.node_diameter;
  }
  if (c.self.enabled) {
    m.self.enabled = true;
    m.self.law = compile_law(c.self, "contact.self.", false);
    m.self.radius = 0.5 * c.node_diameter;
    // Skin of the Verlet list, rebuilt whenever a node moved half of it (the decks use 0.3 mm
    // with LAMMPS binning). One node diameter: with the decks' noise the fastest of ~10^4 nodes
    // crosses a third of a diameter's half in ~0.05 ms (19 rebuilds per simulated ms on the
    // crawler, each costing ~60 explicit steps' worth of force work per ms), while the list stays
    // short; a larger skin only adds candidates that never touch (the forces are the same).
    m.self.skin = c.node_diameter;
    build_exclusions(m.self, m.springs.row_start(), m.springs.col(), std::max(0, c.excluded_bond_hops));
  }
}

// Force of a law on a node at overlap delta moving with velocity v (rest: v = 0).
void probe_force(const contact::ContactLaw& law, double R, double delta, const double v[3], double f[3]) {
  contact::TangentialHistory h;
  const double n[3] = {0, 0, 1};
  contact::contact_force(law, delta, R, 1.0, n, v, 0.0, true, h, f);
}
double normal_at_rest(const contact::ContactLaw& law, double R, double delta) {
  const double v[3] = {0, 0, 0};
  double f[3];
  probe_force(law, R, delta, v, f);
  return f[2];
}

// Overlap at which a node works on a law: for adhesive laws twice the overlap of adhesive
// equilibrium (where a resting node sits), otherwise 1e-3 of the radius.
double working_overlap(const contact::ContactLaw& law, double R) {
  if (contact::pulloff_force(law, R) <= 0) return 1e-3 * R;
  double lo = 0, hi = R;
  for (int k = 0; k < 200 && normal_at_rest(law, R, hi) < 0; ++k) hi *= 2;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (normal_at_rest(law, R, mid) < 0 ? lo : hi) = mid;
  }
  return 2 * hi;
}

// Tangent stiffness of a contact law at its working overlap.
double contact_stiffness(const contact::ContactLaw& law, double R) {
  const double delta = working_overlap(law, R);
  const double h = 1e-3 * delta;
  const double kn = (normal_at_rest(law, R, delta + h) - normal_at_rest(law, R, delta - h)) / (2 * h);
  // Tangential spring k_t (linear) or k_t a (Mindlin) is of the same order; take the larger.
  const double a = std::sqrt(R * delta);
  const double kt = law.classic_hooke_history ? law.k_t : contact::stick_stiffness(law, a);
  // The cohesive zone's adhesion across the gap is steepest mid-gap: 1.5 F_po / delta_c.
  const double reach = contact::contact_reach(law);
  const double k_gap = reach > 0 ? 1.5 * contact::pulloff_force(law, R) / reach : 0.0;
  return std::max({kn, kt, k_gap});
}

// Damping rate (1/time) of the mollified friction at rest on a node of mass m at the working
// overlap: its slope 2 F_scrit/eps_v over m, which an explicit step has to resolve as it does a
// frequency (docs/contact.md §4.7). The cap's parts that do not grow with the load (the
// adhesion's, the agitation load) set it. 0 for the other tangential models: their spring is
// in contact_stiffness.
double friction_rate(const contact::ContactLaw& law, double R, double m) {
  if (law.models.tangential != contact::TangentialModel::kMollifiedCoulomb) return 0.0;
  const double v[3] = {1e-6 * law.slip_velocity, 0, 0};
  double f[3];
  probe_force(law, R, working_overlap(law, R), v, f);
  return std::fabs(f[0]) / v[0] / m;
}

// Multi-rate steps (docs/solvers.md, "Multi-rate floor contact"): the floor keeps the step the
// single-rate scheme takes (the nodes that touch it are integrated as there), and the lattice
// takes the largest whole number k of them within half its own stability limit. With frames,
// the sub-step is shortened (by at most k steps per frame) so that k of them divide the frame
// interval.
void set_multi_rate(Model& m, const Scene& s, double lattice_limit) {
  double fine = m.time_step;
  const int k = std::max(1, static_cast<int>(std::floor(0.5 * lattice_limit / fine + 1e-9)));
  if (k == 1) return;
  if (s.output.frame_interval > 0) {
    const double per_frame = std::ceil(s.output.frame_interval / (k * fine) - 1e-9);
    fine = s.output.frame_interval / (per_frame * k);
  }
  m.substeps = k;
  m.fine_time_step = fine;
  m.time_step = k * fine;
  m.stable_time_step = lattice_limit;  // the floor's limit binds the sub-steps only
  // A twentieth of the node radius: ~100x a node's normal travel per step at the decks' noise.
  m.fine_band = 0.05 * m.wall.radius;
}

// Model::node_order and the volume term's element order: by slabs of reference x one
// millimetre thick (the robots are 20-90 mm long), the files' own order within a slab, which
// keeps their locality.
void set_thread_order(Model& m) {
  auto slab = [](const Vec3& p) { return static_cast<long long>(std::floor(p.x)); };
  m.node_order.resize(m.node_count);
  std::iota(m.node_order.begin(), m.node_order.end(), 0);
  std::stable_sort(m.node_order.begin(), m.node_order.end(),
                   [&](int a, int b) { return slab(m.reference[a]) < slab(m.reference[b]); });
  const auto& elements = m.volume.elements();
  std::vector<long long> element_slab(elements.size());
  for (size_t e = 0; e < elements.size(); ++e) {
    Vec3 c;
    for (int a : elements[e].nodes) c += m.reference[a];
    element_slab[e] = slab(c * 0.125);
  }
  std::vector<int> order(elements.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return element_slab[a] < element_slab[b]; });
  m.volume.set_order(std::move(order));
}

// A node whose centre starts below the floor plane is pushed further down by the wall law (as
// in LAMMPS' zplane): the run would fail later as an inverted element, far from the cause.
void check_start_above_floor(const Model& m) {
  if (!m.wall.enabled) return;
  int below = 0;
  double lowest = INFINITY;
  for (const Vec3& p : m.reference) {
    lowest = std::min(lowest, p.z);
    if (p.z < m.wall.height) ++below;
  }
  if (below == 0) return;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "contact.wall.height_m: %d node(s) start with their centres below the floor (lowest at z = %.6g m, "
                "floor at %.6g m); raise geometry.placement_offset_m.z or lower contact.wall.height_m",
                below, lowest * units::kMPerLength, m.wall.height * units::kMPerLength);
  throw ModelError(buf);
}

// The sources' field must be finite where the body starts, at each source's switch-on time (a
// node on a magnet's edge or a coil's wire, or outside a table's grid, would fail at the first
// step with no word of which source).
void check_field_finite(const Model& m) {
  std::vector<double> starts;
  for (const FieldSource& src : m.sources.sources()) starts.push_back(src.start_ms);
  std::sort(starts.begin(), starts.end());
  starts.erase(std::unique(starts.begin(), starts.end()), starts.end());
  for (double t : starts)
    for (const Vec3& p : m.reference) {
      const std::string why = m.sources.diagnose(p, t);
      if (!why.empty()) throw ModelError(why);
    }
}

}  // namespace

Model compile(const Scene& s) {
  check_mesh(s.mesh);
  const int ne = s.mesh.element_count();
  if (static_cast<int>(s.element_material.size()) != ne)
    throw ModelError("one material per element required");
  if (static_cast<int>(s.element_magnetization.size()) != ne)
    throw ModelError("one magnetization per element required");
  Model m;
  m.node_count = s.mesh.node_count();
  m.mesh = s.mesh;
  if (m.mesh.element_part.empty()) m.mesh.element_part.assign(ne, kSubstratePart);
  m.reference.resize(m.node_count);
  for (int i = 0; i < m.node_count; ++i) m.reference[i] = s.mesh.nodes[i] + s.placement_offset;
  build_springs_volume_masses(s, m);
  m.magnetic = MagneticLoad(s.mesh, s.element_magnetization);
  m.field = s.field;
  if (!s.field_sources.empty()) {
    m.sources = FieldSources(s.field_sources);
    m.source_reach = s.field_source_reach;
    m.field_load = FieldLoad(s.mesh, s.element_magnetization);
    check_field_finite(m);
  }
  m.gravity_force.assign(3 * m.node_count, 0.0);
  for (int i = 0; i < m.node_count; ++i)
    for (int d = 0; d < 3; ++d) m.gravity_force[3 * i + d] = m.mass[i] * s.gravity[d];
  build_constraints(s, m);
  build_cilia(m);
  set_thread_order(m);
  build_contact(s, m);
  check_start_above_floor(m);
  m.solver = s.solver;
  m.output = s.output;
  if (m.solver.threads < 1) m.solver.threads = 1;
  const double omega_lattice = estimate_omega_max(m);
  // Contact is often stiffer than the lattice (docs/model.md §9.2): the lightest node on the floor.
  const double m_min = *std::min_element(m.mass.begin(), m.mass.end());
  const double omega_wall =
      m.wall.enabled ? std::max(std::sqrt(contact_stiffness(m.wall.law, m.wall.radius) / m_min),
                                friction_rate(m.wall.law, m.wall.radius, m_min))
                     : 0.0;
  const double omega_self =
      m.self.enabled ? std::sqrt(contact_stiffness(m.self.law, 0.5 * m.self.radius) / (0.5 * m_min)) : 0.0;
  const double omega = std::max({omega_lattice, omega_wall, omega_self});
  m.stable_time_step = 2.0 / omega;
  // Velocity Verlet is stable for omega*dt < 2; half of that leaves room for the stiffening of
  // large deformations and the drag term. The decks run 7-14x below the lattice's limit
  // (docs/model.md §9.2).
  const bool multi_rate = s.solver.multi_rate && m.solver.method == SolverMethod::kExplicit && m.wall.enabled &&
                          omega_wall > std::max(omega_lattice, omega_self);
  m.time_step = s.solver.time_step > 0 ? s.solver.time_step : 0.5 * m.stable_time_step;
  if (s.solver.time_step <= 0 && s.output.frame_interval > 0) {
    // An automatic step divides the frame interval, so frames fall on exact multiples of it.
    m.time_step = s.output.frame_interval / std::ceil(s.output.frame_interval / m.time_step - 1e-9);
  }
  if (multi_rate) set_multi_rate(m, s, 2.0 / std::max(omega_lattice, omega_self));
  return m;
}

namespace {
// The lattice's elastic forces (springs + volume term) at x, as the solvers' force pass adds
// them, in the same order (so the estimate, and the step, are the same bits).
void lattice_forces(const Model& m, std::vector<double>& scratch, const double* x, double* f) {
  std::fill(f, f + 3 * m.node_count, 0.0);
  m.springs.add_forces(x, f, m.solver.threads);
  if (const int e = m.volume.add_forces(x, f, scratch.data(), m.solver.threads); e >= 0)
    throw ModelError("element " + std::to_string(e + 1) + " inverted at the reference configuration");
}
}  // namespace

double estimate_omega_max(const Model& m, int iterations) {
  const int n3 = 3 * m.node_count;
  std::vector<double> scratch(24 * m.volume.element_count());
  std::vector<double> x0(n3), xp(n3), xm(n3), fp(n3), fm(n3), u(n3), w(n3);
  for (int i = 0; i < m.node_count; ++i)
    for (int d = 0; d < 3; ++d) x0[3 * i + d] = m.reference[i][d];
  std::vector<double> sqrt_inv_m(n3);
  for (int i = 0; i < n3; ++i) sqrt_inv_m[i] = std::sqrt(m.inv_mass[i / 3]);
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int i = 0; i < n3; ++i) u[i] = uni(rng) * (sqrt_inv_m[i] > 0 ? 1.0 : 0.0);
  double lambda = 0;
  const double eps = 1e-6;  // mm; forces are smooth, central differences are O(eps^2)
  for (int it = 0; it < iterations; ++it) {
    double nu = 0;
    for (double q : u) nu += q * q;
    nu = std::sqrt(nu);
    if (nu == 0) break;
    for (double& q : u) q /= nu;
    // w = M^-1/2 K M^-1/2 u, K v = -(f(x0 + eps v) - f(x0 - eps v)) / (2 eps)
    for (int i = 0; i < n3; ++i) {
      const double v = sqrt_inv_m[i] * u[i];
      xp[i] = x0[i] + eps * v;
      xm[i] = x0[i] - eps * v;
    }
    lattice_forces(m, scratch, xp.data(), fp.data());
    lattice_forces(m, scratch, xm.data(), fm.data());
    double rq = 0;
    for (int i = 0; i < n3; ++i) {
      w[i] = -sqrt_inv_m[i] * (fp[i] - fm[i]) / (2 * eps);
      rq += u[i] * w[i];
    }
    lambda = rq;
    u.swap(w);
  }
  if (!(lambda > 0)) throw ModelError("lattice has no positive stiffness (check moduli)");
  return std::sqrt(lambda);
}

}  // namespace metachron

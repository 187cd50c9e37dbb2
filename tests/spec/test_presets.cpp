// Presets (spec/presets.h): the names of the contract, and that every preset carries its
// reference deck's loads. The expected numbers below are written out from docs/model.md (§7.4
// patterns, §7.3 loads, §10 decks) and docs/contact.md §9 (contact), independently of the
// preset code.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>

#include "core/model/compile.h"
#include "spec/presets.h"
#include "spec_test_util.h"

namespace metachron::spec {
namespace {

using namespace testing;
constexpr double kPi = std::numbers::pi;

// docs/service.md: the preset names are a contract.
const std::vector<std::string> kNames = {
    "single-cilium-0", "single-cilium-30", "single-cilium-60", "single-cilium-90",
    "wave-symplectic", "wave-antiplectic", "rolling",          "crawl-anti-0d",
    "crawl-anti-6d",   "crawl-anti-10d",   "crawl-anti-20d",   "crawl-sym-6d",
    "crawl-sym-10d",   "crawl-sym-20d"};

// What each deck does (docs/model.md §7.3 and §10).
struct Expected {
  int cilia;
  double mb_pa;           // M.B of the deck's loads
  double theta0, step;    // magnetization angle of cilium i: theta0 + step (i - 1), degrees
  double start_angle;     // field angle when it starts, degrees
  bool clockwise;
  double start_s, duration_s, dt_s, kt_j, g;
};

Expected expected(const std::string& name) {
  const Expected single{1, 1600, 0, 0, 0, false, 0, 24.0, 5e-7, 1e-9, -9.8};
  const Expected meta{8, 1920, 225, 0, -90, false, 0, 12.0, 5e-7, 1e-10, +9.8};
  const Expected roll{8, 1440, 225, -42.5, 90, true, 0.3, 60.3, 3e-7, 1e-9, -9.8};
  const Expected crawl{20, 720, 0, 0, 90, true, 0.3, 48.3, 3e-7, 1e-9, -9.8};
  auto with = [](Expected e, double theta0, double step) {
    e.theta0 = theta0;
    e.step = step;
    return e;
  };
  static const std::map<std::string, Expected> table = {
      {"single-cilium-0", with(single, 0, 0)},     {"single-cilium-30", with(single, 30, 0)},
      {"single-cilium-60", with(single, 60, 0)},   {"single-cilium-90", with(single, 90, 0)},
      {"wave-symplectic", with(meta, 225, 42.5)},  {"wave-antiplectic", with(meta, 225, -42.5)},
      {"rolling", roll},                           {"crawl-anti-0d", with(crawl, 90, 0)},
      {"crawl-anti-6d", with(crawl, 90, -30)},     {"crawl-anti-10d", with(crawl, -90, -18)},
      {"crawl-anti-20d", with(crawl, 180, -9)},    {"crawl-sym-6d", with(crawl, 0, 30)},
      {"crawl-sym-10d", with(crawl, -90, 18)},     {"crawl-sym-20d", with(crawl, 0, 9)},
  };
  return table.at(name);
}

double wrap_deg(double a) { return std::remainder(a, 360.0); }

// Magnetization angle (deg) and magnitude of each cilium of a translated scene.
std::vector<std::pair<double, double>> cilium_magnetization(const Scene& s) {
  std::vector<std::pair<double, double>> out(s.mesh.cilium_count(), {NAN, NAN});
  for (int e = 0; e < s.mesh.element_count(); ++e) {
    const int c = s.mesh.element_part[e];
    const Vec3& m = s.element_magnetization[e];
    if (c < 0) {
      EXPECT_EQ(norm(m), 0.0) << "substrate element " << e << " is magnetic";
      continue;
    }
    const double a = std::atan2(m.z, m.x) * 180 / kPi;
    if (std::isnan(out[c].first)) out[c] = {a, norm(m)};
    EXPECT_NEAR(wrap_deg(a - out[c].first), 0.0, 1e-9) << "cilium " << c << " not uniform";
  }
  return out;
}

TEST(Presets, TheContractNamesInOrder) {
  std::vector<std::string> names;
  for (const auto& p : preset_list()) {
    names.push_back(p.name);
    EXPECT_FALSE(p.description.empty());
    EXPECT_FALSE(p.reference_file.empty());
    EXPECT_EQ(find_preset(p.name), &p);
  }
  EXPECT_EQ(names, kNames);
  EXPECT_EQ(find_preset("crawl-anti-7d"), nullptr);
  const auto errors = errors_of([] { make_preset("crawl-anti-7d"); });
  EXPECT_TRUE(has_error(errors, "preset", "unknown preset 'crawl-anti-7d'"));
  EXPECT_TRUE(has_error(errors, "preset", "crawl-sym-20d"));  // lists the known ones
}

TEST(Presets, DescriptionsGiveBothWaveVectorLabels) {
  const std::string d = find_preset("crawl-anti-6d")->description;
  EXPECT_NE(d.find("-pi/(6d)"), std::string::npos) << d;   // the files' k
  EXPECT_NE(d.find("-2pi/(6d)"), std::string::npos) << d;  // the paper's label
  EXPECT_NE(d.find("720 Pa"), std::string::npos) << d;
}

// Every preset, native and imported, against the deck's numbers.
TEST(Presets, EveryPresetCarriesItsDecksLoads) {
  REQUIRE_REFERENCE();
  for (const std::string& name : kNames) {
    const Expected x = expected(name);
    for (const bool imported : {false, true}) {
      SCOPED_TRACE(name + (imported ? " (imported)" : " (native)"));
      const JobSpec s = make_preset(name, {imported ? ::metachron::testing::reference_dir() : ""});
      EXPECT_EQ(s.preset(), name);
      EXPECT_TRUE(validate(s).empty()) << describe(validate(s));
      const auto& f = s.field();
      EXPECT_NEAR(s.magnetization().magnitude_a_per_m() * f.magnitude_t(), x.mb_pa, 1e-9);
      EXPECT_EQ(f.rotation_rate_deg_per_s(), 29.9988);  // 0.00008333 rev/ms, to the digit
      EXPECT_EQ(f.initial_angle_deg(), x.start_angle);
      EXPECT_EQ(f.clockwise(), x.clockwise);
      EXPECT_EQ(f.start_time_s(), x.start_s);
      EXPECT_EQ(f.tilt_deg(), 0.0);
      EXPECT_EQ(f.ramp_time_s(), 0.0);
      EXPECT_NEAR(s.solver().duration_s(), x.duration_s, 1e-12);
      EXPECT_EQ(s.solver().time_step_s(), imported ? x.dt_s : 0.0);
      EXPECT_EQ(s.solver().drag_time_s(), 1e-3);
      EXPECT_EQ(s.solver().temperature_j(), x.kt_j);
      EXPECT_EQ(s.solver().seed(), 699483u);
      EXPECT_TRUE(s.gravity().enabled());
      EXPECT_EQ(s.gravity().g_m_per_s2(), x.g);

      const Scene scene = to_scene(s);
      // Field program in core units: rate 0.00008333 rev/ms, start after the relaxation.
      EXPECT_NEAR(scene.field.rate_rad_per_ms, 0.00008333 * 2 * kPi, 1e-15);
      EXPECT_NEAR(scene.field.start_ms, x.start_s * 1e3, 1e-9);
      const auto mag = cilium_magnetization(scene);
      ASSERT_EQ(static_cast<int>(mag.size()), x.cilia);
      for (int i = 0; i < x.cilia; ++i) {
        EXPECT_NEAR(wrap_deg(mag[i].first - (x.theta0 + x.step * i)), 0.0, 1e-9) << "cilium " << i + 1;
        EXPECT_NEAR(mag[i].second, 40e3, 1e-9);
      }
    }
  }
}

// Constraints, placement and contact of the decks (docs/model.md §10, docs/contact.md §9),
// imported form.
TEST(Presets, ImportedConstraintsPlacementAndContact) {
  REQUIRE_REFERENCE();
  const std::string dir = ::metachron::testing::reference_dir();
  {
    const JobSpec s = make_preset("single-cilium-90", {dir});
    EXPECT_EQ(s.geometry().lammps_data().path(), dir + "/single_cilium/cilium.lam");
    EXPECT_FALSE(s.geometry().lammps_data().has_magnetic_region_max_m());  // all magnetic
    ASSERT_EQ(s.constraints().clamped_size(), 1);
    EXPECT_EQ(s.constraints().clamped(0).max_m().z(), 1e-3);  // group bottom: z <= 1
    EXPECT_FALSE(s.has_contact());
    const Scene scene = to_scene(s);
    int clamped = 0;
    for (const auto& p : scene.mesh.nodes) clamped += scene.constraints.clamped[0].box.contains(p, 1e-6);
    EXPECT_EQ(clamped, 27);
  }
  {
    const JobSpec s = make_preset("wave-antiplectic", {dir});
    const auto& off = s.geometry().placement_offset_m();
    EXPECT_EQ(off.x(), 16e-3);  // displace_atoms all 16 0 20
    EXPECT_EQ(off.z(), 20e-3);
    EXPECT_EQ(s.geometry().lammps_data().magnetic_region_max_m().z(), 4e-3);
    ASSERT_EQ(s.constraints().clamped_size(), 1);  // top: z == 4.8, setforce 0 0 0
    EXPECT_EQ(s.constraints().clamped(0).min_m().z(), 4.8e-3);
    EXPECT_EQ(s.constraints().clamped(0).max_m().z(), 4.8e-3);
    ASSERT_EQ(s.constraints().locks_size(), 2);  // sides: setforce NULL 0 NULL
    EXPECT_EQ(s.constraints().locks(0).nodes().min_m().y(), 2e-3);
    EXPECT_EQ(s.constraints().locks(1).nodes().max_m().y(), 6e-3);
    EXPECT_TRUE(s.constraints().locks(0).y() && !s.constraints().locks(0).x());
    EXPECT_FALSE(s.contact().wall().enabled());
    const auto& p = s.contact().self();  // gran/hooke/history 8000 8000 0.0 30.0 1 1
    EXPECT_TRUE(p.enabled());
    EXPECT_EQ(p.normal_model(), v1::Contact::HOOKE);
    EXPECT_EQ(p.tangential_model(), v1::Contact::HOOKE_HISTORY);
    EXPECT_EQ(p.normal_stiffness(), 8000);
    EXPECT_EQ(p.tangential_stiffness(), 8000);
    EXPECT_EQ(p.normal_damping(), 0);
    EXPECT_EQ(p.tangential_damping_per_s(), 3e4);
    EXPECT_EQ(p.friction_coefficient(), 1);
    const Scene scene = to_scene(s);
    const Model m = compile(scene);
    EXPECT_EQ(m.clamped.size(), 769u);  // the top plane's nodes
    int side = 0;
    for (int i = 0; i < m.node_count; ++i) side += (m.lock_mask[i] & 2) != 0;
    // The clamped top plane (all axes) and the side planes (3 x 73 nodes each, 73 on the top).
    EXPECT_EQ(side, 769 + 2 * (219 - 73));
  }
  for (const std::string name : {"rolling", "crawl-anti-6d"}) {
    SCOPED_TRACE(name);
    const JobSpec s = make_preset(name, {dir});
    EXPECT_EQ(s.geometry().placement_offset_m().z(), name == "rolling" ? 2.2e-3 : 2.3e-3);
    EXPECT_EQ(s.constraints().clamped_size(), 0);
    EXPECT_EQ(s.constraints().locks_size(), 2);
    const auto& w = s.contact().wall();
    EXPECT_TRUE(w.enabled());
    EXPECT_EQ(w.normal_model(), v1::Contact::DMT);
    EXPECT_EQ(w.youngs_modulus_pa(), 1.5e9);
    EXPECT_EQ(w.poisson_ratio(), 0.44);
    EXPECT_EQ(w.cohesion_j_per_m2(), 1.5);
    EXPECT_EQ(w.damping_model(), v1::Contact::MASS_VELOCITY);
    EXPECT_EQ(w.normal_damping(), 1e4);
    EXPECT_EQ(w.tangential_model(), v1::Contact::MINDLIN_RESCALE);
    EXPECT_EQ(w.tangential_stiffness(), 0);  // NULL
    EXPECT_EQ(w.tangential_damping_ratio(), 1);
    EXPECT_EQ(w.friction_coefficient(), 1);
    EXPECT_EQ(w.height_m(), 2e-3);
    EXPECT_TRUE(w.legacy_wall_stiffness());
    EXPECT_TRUE(w.legacy_friction_cap());
    const auto& p = s.contact().self();
    EXPECT_TRUE(p.enabled());
    EXPECT_EQ(p.youngs_modulus_pa(), 185e3);
    EXPECT_EQ(p.poisson_ratio(), 0.49);
    EXPECT_EQ(p.cohesion_j_per_m2(), 0.01);
    EXPECT_EQ(p.normal_damping(), 1e4);
    EXPECT_TRUE(p.legacy_friction_cap());
    EXPECT_EQ(s.contact().excluded_bond_hops(), 2u);
    EXPECT_EQ(s.contact().node_diameter_m(), 0.3e-3);
  }
}

// The native form is the same deck on a generated mesh: identical everything but the mesh
// source, and the mesh placed where the deck's is (same tip positions).
TEST(Presets, NativeFormMatchesTheImportedOne) {
  REQUIRE_REFERENCE();
  for (const std::string name : {"single-cilium-0", "wave-symplectic", "rolling", "crawl-sym-10d"}) {
    SCOPED_TRACE(name);
    JobSpec a = make_preset(name), b = make_preset(name, {::metachron::testing::reference_dir()});
    for (auto* s : {&a, &b}) {
      s->clear_name();
      s->mutable_geometry()->clear_source();
      s->mutable_geometry()->clear_placement_offset_m();
      s->mutable_constraints()->Clear();
      s->mutable_solver()->clear_time_step_s();
    }
    EXPECT_EQ(to_json(a), to_json(b));
    const Model na = compile(to_scene(make_preset(name)));
    const Model nb = compile(to_scene(make_preset(name, {::metachron::testing::reference_dir()})));
    ASSERT_EQ(na.cilia.size(), nb.cilia.size());
    auto centre = [](const Model& m, const std::vector<int>& nodes) {
      Vec3 c;
      for (int i : nodes) c += m.reference[i];
      return c * (1.0 / nodes.size());
    };
    // 1e-6 mm: the data files print coordinates to 8 digits (cilium 3's x is 15.99999945).
    for (size_t c = 0; c < na.cilia.size(); ++c) {
      EXPECT_LT(norm(centre(na, na.cilia[c].tip_nodes) - centre(nb, nb.cilia[c].tip_nodes)), 1e-6) << c;
      EXPECT_LT(norm(centre(na, na.cilia[c].root_nodes) - centre(nb, nb.cilia[c].root_nodes)), 1e-6) << c;
    }
  }
}

}  // namespace
}  // namespace metachron::spec

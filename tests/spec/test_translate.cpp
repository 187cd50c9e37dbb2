// JobSpec -> Scene: units, meshes and their cilia, magnetization per element, constraints, and
// the checks that need the mesh.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include <gmock/gmock.h>

#include "core/model/compile.h"
#include "core/observe/vtk.h"
#include "core/simulation.h"
#include "core/solver/forces.h"
#include "spec/presets.h"
#include "tests/spec/spec_test_util.h"

namespace metachron::spec {
namespace {

using namespace testing;
constexpr double kPi = std::numbers::pi;

TEST(SpecTranslate, CrawlingReferenceRobot) {
  REQUIRE_REFERENCE();
  const Scene scene = to_scene(crawl_spec());

  // Mesh and cilia (docs/model.md §2.2): 20 cilia of 60 hexes, numbered by increasing x.
  EXPECT_EQ(scene.mesh.node_count(), 7603);
  EXPECT_EQ(scene.mesh.element_count(), 4448);
  ASSERT_EQ(scene.mesh.cilium_count(), 20);
  std::vector<int> per_cilium(20, 0);
  for (int e = 0; e < scene.mesh.element_count(); ++e) {
    const int p = scene.mesh.element_part[e];
    if (e < 1200) {
      ASSERT_GE(p, 0) << "element " << e + 1 << " (centroid z <= 4) must be a cilium";
      ++per_cilium[p];
    } else {
      EXPECT_EQ(p, kSubstratePart) << "element " << e + 1;
    }
  }
  for (int c = 0; c < 20; ++c) EXPECT_EQ(per_cilium[c], 60) << "cilium " << c + 1;

  // Magnetization: 40 kA/m along 90 - 30 i degrees (i = 0 for the smallest x), in the x-z plane.
  for (int e = 0; e < scene.mesh.element_count(); ++e) {
    const Vec3 m = scene.element_magnetization[e];
    const int c = scene.mesh.element_part[e];
    if (c < 0) {
      EXPECT_EQ(norm(m), 0.0);
      continue;
    }
    const double a = (90.0 - 30.0 * c) * kPi / 180;
    EXPECT_NEAR(m.x, 40000 * std::cos(a), 1e-9) << "element " << e + 1;
    EXPECT_EQ(m.y, 0.0);
    EXPECT_NEAR(m.z, 40000 * std::sin(a), 1e-9) << "element " << e + 1;
  }
  // Cilium 1 is the one at x = 8 mm.
  for (int e = 0; e < scene.mesh.element_count(); ++e) {
    if (scene.mesh.element_part[e] == 0) {
      EXPECT_NEAR(scene.mesh.centroid(e).x, 8.0, 0.5);
    }
  }

  // Units.
  EXPECT_DOUBLE_EQ(scene.field.magnitude_t, 0.018);  // tesla stays tesla
  EXPECT_NEAR(scene.field.rate_rad_per_ms, 5.236e-4, 1e-7);
  EXPECT_NEAR(scene.field.rate_rad_per_ms, 30 * kPi / 180 / 1000, 1e-15);
  EXPECT_DOUBLE_EQ(scene.field.initial_angle_rad, kPi / 2);
  EXPECT_TRUE(scene.field.clockwise);
  EXPECT_NEAR(scene.placement_offset.z, 2.3, 1e-12);
  EXPECT_EQ(scene.placement_offset.x, 0.0);
  EXPECT_NEAR(scene.gravity.z, -0.0098, 1e-15);
  EXPECT_EQ(scene.gravity.x, 0.0);
  EXPECT_NEAR(scene.solver.time_step, 3e-4, 1e-15);
  EXPECT_NEAR(scene.solver.duration, 20.0, 1e-12);
  EXPECT_NEAR(scene.solver.drag_time, 1.0, 1e-12);
  EXPECT_EQ(scene.solver.temperature, 0.0);
  EXPECT_EQ(scene.solver.seed, 699483u);
  EXPECT_EQ(scene.solver.threads, 1);
  EXPECT_NEAR(scene.output.frame_interval, 2.0, 1e-12);

  // File coefficients: the file's per-element moduli (kPa), and the file itself.
  EXPECT_EQ(scene.coefficients, CoefficientSource::kFile);
  ASSERT_TRUE(scene.file.has_value());
  EXPECT_EQ(scene.file->mesh.element_count(), 4448);
  EXPECT_NEAR(scene.element_material[0].shear_modulus, 62.08, 1e-9);
  EXPECT_NEAR(scene.element_material[0].lame_lambda, 3042, 1e-6);
  EXPECT_NEAR(scene.element_material[0].density, 3.0, 1e-12);
  EXPECT_NEAR(scene.element_material[4447].shear_modulus, 20.69333, 1e-5);
  EXPECT_NEAR(scene.element_material[4447].density, 1.07, 1e-12);

  // The decks' `setforce NULL 0 NULL` on the y == 2 and y == 6 planes, in mesh coordinates.
  EXPECT_TRUE(scene.constraints.clamped.empty());
  ASSERT_EQ(scene.constraints.locks.size(), 2u);
  const auto& lock = scene.constraints.locks[1];
  EXPECT_TRUE(lock.y);
  EXPECT_FALSE(lock.x || lock.z);
  EXPECT_DOUBLE_EQ(lock.nodes.box.lo.y, 6.0);
  EXPECT_DOUBLE_EQ(lock.nodes.box.hi.y, 6.0);
  EXPECT_TRUE(std::isinf(lock.nodes.box.lo.x) && lock.nodes.box.lo.x < 0);
  int side = 0;
  for (const auto& p : scene.mesh.nodes) side += lock.nodes.box.contains(p, 1e-6);
  EXPECT_EQ(side, 507);  // docs/model.md §10: sides 507 + 507

  // Contact in the core's units (kPa, 1/ms, mm).
  const ContactSettings& contact = scene.contact;
  EXPECT_TRUE(contact.wall.enabled);
  EXPECT_NEAR(contact.wall.material.youngs_modulus, 1.5e6, 1e-6);  // kPa
  EXPECT_NEAR(contact.wall.material.normal_damping, 10, 1e-12);    // 1/ms
  EXPECT_NEAR(contact.wall.height, 2.0, 1e-12);
  EXPECT_NEAR(contact.self.material.youngs_modulus, 185, 1e-9);
  EXPECT_NEAR(contact.self.material.cohesion, 0.01, 1e-15);
  EXPECT_NEAR(contact.node_diameter, 0.3, 1e-12);
  EXPECT_TRUE(contact.wall.legacy_wall_stiffness);
  EXPECT_EQ(contact.wall.models.normal, contact::NormalModel::kDmt);
  EXPECT_EQ(contact.self.models.tangential, contact::TangentialModel::kMindlinRescale);
  EXPECT_EQ(contact.excluded_bond_hops, 2);
}

TEST(SpecTranslate, SingleCiliumReference) {
  REQUIRE_REFERENCE();
  const Scene scene = to_scene(single_spec());
  EXPECT_EQ(scene.mesh.node_count(), 567);
  ASSERT_EQ(scene.mesh.cilium_count(), 1);  // no region: every element is magnetic
  for (int e = 0; e < scene.mesh.element_count(); ++e) {
    EXPECT_EQ(scene.mesh.element_part[e], 0);
    EXPECT_NEAR(scene.element_magnetization[e].x, 40000, 1e-9);
    EXPECT_NEAR(scene.element_magnetization[e].z, 0, 1e-9);
  }
  EXPECT_EQ(scene.field.initial_angle_rad, 0.0);
  EXPECT_FALSE(scene.field.clockwise);
  ASSERT_EQ(scene.constraints.clamped.size(), 1u);
  int clamped = 0;
  for (const auto& p : scene.mesh.nodes) clamped += scene.constraints.clamped[0].box.contains(p, 1e-6);
  EXPECT_EQ(clamped, 27);  // docs/model.md §10: bottom z <= 1
  EXPECT_FALSE(scene.contact.wall.enabled || scene.contact.self.enabled);
}

TEST(SpecTranslate, ExamplesResolveTheirDataFileNextToTheCheckout) {
  // The examples name ../../shared/reference/... relative to examples/, i.e. the reference
  // beside the checkout; only meaningful where it lives there.
  const std::string spec_path = example("single_cilium_reference.json");
  const JobSpec s = load_spec_file(spec_path);
  REQUIRE_REFERENCE_PATH((std::filesystem::path(spec_base_dir(spec_path)) / s.geometry().lammps_data().path()).string());
  EXPECT_EQ(to_scene(s, {spec_base_dir(spec_path), ""}).mesh.node_count(), 567);
}

TEST(SpecTranslate, PerCiliumListMustMatchTheMesh) {
  REQUIRE_REFERENCE();
  JobSpec s = crawl_spec();
  apply_override(s, "magnetization.per_cilium_deg=" + std::string("0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0"));
  EXPECT_TRUE(validate(s).empty());  // the length needs the mesh
  EXPECT_TRUE(has_error(errors_of([&] { to_scene(s); }), "magnetization.per_cilium_deg",
                        "19 values given, geometry has 20 cilia"));
}

TEST(SpecTranslate, WaveUsesTheMeanCiliumSpacing) {
  REQUIRE_REFERENCE();
  JobSpec s = crawl_spec();
  // anti 6d as a wave: theta_i = 90 deg + k (i - 1) d with k = -pi/(6 d), d = 4 mm.
  apply_override(s, "magnetization.wave.theta0_deg=90");
  char k[32];
  std::snprintf(k, sizeof k, "%.17g", -kPi / (6 * 0.004));
  apply_override(s, std::string("magnetization.wave.wave_vector_rad_per_m=") + k);
  const Scene wave = to_scene(s);
  const Scene list = to_scene(crawl_spec());
  for (int e = 0; e < 1200; ++e) {
    EXPECT_NEAR(wave.element_magnetization[e].x, list.element_magnetization[e].x, 1e-6);
    EXPECT_NEAR(wave.element_magnetization[e].z, list.element_magnetization[e].z, 1e-6);
  }
}

TEST(SpecTranslate, MeshDependentProblems) {
  REQUIRE_REFERENCE();
  {
    JobSpec s = crawl_spec();
    apply_override(s, "constraints.clamped[0].max_m.z=-0.001");  // below the mesh
    EXPECT_TRUE(has_error(errors_of([&] { to_scene(s); }), "constraints.clamped[0]", "selects no node"));
  }
  {
    JobSpec s = crawl_spec();
    apply_override(s, "geometry.lammps_data.magnetic_region_max_m.z=-1");
    EXPECT_TRUE(has_error(errors_of([&] { to_scene(s); }), "magnetization.magnitude_a_per_m",
                          "no magnetic elements"));
  }
  {
    JobSpec s = crawl_spec();
    apply_override(s, "geometry.lammps_data.path=/nonexistent/robot.lam");
    EXPECT_TRUE(has_error(errors_of([&] { to_scene(s); }), "geometry.lammps_data.path", "no such file"));
  }
  {
    JobSpec s = crawl_spec();
    s.mutable_geometry()->mutable_lammps_data()->clear_path();
    s.mutable_geometry()->mutable_lammps_data()->set_content("LAMMPS Description\n\n12 atoms\nbogus line\n");
    EXPECT_TRUE(has_error(errors_of([&] { to_scene(s); }), "geometry.lammps_data.content", "<content>:"));
  }
  {
    JobSpec s = crawl_spec();  // the daemon's allowed directory
    EXPECT_TRUE(has_error(errors_of([&] { to_scene(s, {"", "/tmp/metachron-allowed"}); }),
                          "geometry.lammps_data.path", "outside the allowed"));
  }
}

TEST(SpecTranslate, RelativeDataPathAndInlineContent) {
  REQUIRE_REFERENCE();
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "metachron_spec_rel" / "sub";
  fs::create_directories(dir);
  fs::copy_file(reference("single_cilium/cilium.lam"), dir / "mesh.lam", fs::copy_options::overwrite_existing);
  JobSpec s = single_spec();
  apply_override(s, "geometry.lammps_data.path=mesh.lam");
  save_spec_file(s, (dir / "spec.json").string());

  const JobSpec loaded = load_spec_file((dir / "spec.json").string());
  EXPECT_EQ(to_scene(loaded, {spec_base_dir((dir / "spec.json").string()), ""}).mesh.node_count(), 567);
  EXPECT_EQ(to_scene(loaded, {"", dir.string()}).mesh.node_count(), 567);  // allowed root

  std::ifstream in(dir / "mesh.lam");
  std::stringstream text;
  text << in.rdbuf();
  JobSpec inline_spec = single_spec();
  inline_spec.mutable_geometry()->mutable_lammps_data()->clear_path();
  inline_spec.mutable_geometry()->mutable_lammps_data()->set_content(text.str());
  EXPECT_EQ(to_scene(inline_spec).mesh.node_count(), 567);
  fs::remove_all(dir.parent_path());
}

TEST(SpecTranslate, DerivedCoefficientsUseMaterialsAndDefaults) {
  REQUIRE_REFERENCE();
  JobSpec s = crawl_spec();
  apply_override(s, "geometry.lammps_data.use_file_coefficients=false");
  apply_override(s, "materials.cilia.shear_modulus_pa=50e3");
  s.mutable_materials()->mutable_substrate()->Clear();
  const Scene scene = to_scene(s);
  EXPECT_EQ(scene.coefficients, CoefficientSource::kDerived);
  EXPECT_FALSE(scene.file.has_value());
  EXPECT_NEAR(scene.element_material[0].shear_modulus, 50, 1e-12);      // given
  EXPECT_NEAR(scene.element_material[0].lame_lambda, 3042, 1e-9);       // default
  EXPECT_NEAR(scene.element_material[4000].shear_modulus, 62.08 / 3, 1e-9);
  EXPECT_NEAR(scene.element_material[4000].density, 1.07, 1e-12);
}

// docs/contact.md §4.7-4.8: the explicit step resolves the mollified friction's slope at rest,
// 2 mu F_scrit/eps_v per unit mass on the lightest node, which the agitation load raises.
TEST(SpecTranslate, TheAgitationLoadShortensTheExplicitStepAsItsFrictionStiffens) {
  JobSpec s = make_preset("crawl-anti-6d");
  apply_override(s, "geometry.carpet.cilia_count=3");
  for (const char* o : {"contact.wall.normal_model=COHESIVE_ZONE", "contact.wall.cohesion_j_per_m2=0.015",
                        "contact.wall.cohesive_zone_length_m=1e-5", "contact.wall.tangential_model=MOLLIFIED_COULOMB",
                        "contact.wall.slip_velocity_m_per_s=0.15", "contact.wall.tangential_damping_ratio=0"})
    apply_override(s, o);
  const Model plain = compile(to_scene(s));
  apply_override(s, "contact.wall.agitation_load_n=0.01");
  const Model agitated = compile(to_scene(s));
  const double m_min = *std::min_element(agitated.mass.begin(), agitated.mass.end());
  const double mu = agitated.wall.law.friction, eps_v = agitated.wall.law.slip_velocity;
  const double rate = 2.0 * mu * agitated.wall.law.agitation_load / (eps_v * m_min);  // its part alone
  EXPECT_DOUBLE_EQ(agitated.wall.law.agitation_load, 10.0);  // mN
  EXPECT_LT(agitated.stable_time_step, plain.stable_time_step);
  EXPECT_LE(agitated.stable_time_step * rate, 2.0);
  EXPECT_GT(agitated.stable_time_step * rate, 1.8);  // the agitation's part dominates at 10 mN
}

// materials.regions: the elements whose centroid lies in a box take its fields (the rest of
// their material kept), the later of two overlapping boxes wins, the model's springs and volume
// term use them, the VTK output shows them per cell; a box that selects no element, a region
// that sets nothing and regions over a file's own coefficients are refused naming the field.
TEST(SpecTranslate, MaterialRegionsGiveTheirElementsTheirMaterial) {
  JobSpec s = make_preset("crawl-anti-6d");
  apply_override(s, "geometry.carpet.cilia_count=3");
  apply_override(s, "solver.multi_rate=true");  // stable_time_step: the lattice's own
  const Scene plain = to_scene(s);
  double x_min = INFINITY;
  for (const Vec3& p : plain.mesh.nodes) x_min = std::min(x_min, p.x);
  const double end_m = (x_min + 2.0) * 1e-3;  // the first 2 mm of the body (mesh units: mm)
  apply_override(s, "materials.regions[0].box.max_m.x=" + std::to_string(end_m));
  apply_override(s, "materials.regions[0].material.shear_modulus_pa=1e6");
  // The first millimetre: inside region 0's box too, later, so it wins there.
  apply_override(s, "materials.regions[1].box.max_m.x=" + std::to_string((x_min + 1.0) * 1e-3));
  apply_override(s, "materials.regions[1].material.shear_modulus_pa=2e6");
  const Scene scene = to_scene(s);
  int in = 0, first = 0;
  for (int e = 0; e < scene.mesh.element_count(); ++e) {
    const Vec3 c = scene.mesh.centroid(e);
    const Material& m = scene.element_material[e];
    const Material& was = plain.element_material[e];
    EXPECT_EQ(m.lame_lambda, was.lame_lambda) << e;  // not set by the regions: kept
    EXPECT_EQ(m.density, was.density) << e;
    if (c.x > x_min + 2.0 + 1e-6) {
      EXPECT_EQ(m.shear_modulus, was.shear_modulus) << e;
    } else if (c.x <= x_min + 1.0 + 1e-6) {
      EXPECT_DOUBLE_EQ(m.shear_modulus, 2e3) << e;  // kPa
      ++first;
    } else {
      EXPECT_DOUBLE_EQ(m.shear_modulus, 1e3) << e;
      ++in;
    }
  }
  EXPECT_GT(in, 0);
  EXPECT_GT(first, 0);
  const Model model = compile(scene);
  EXPECT_LT(model.stable_time_step, compile(plain).stable_time_step);  // stiffer ends, shorter step
  const std::string vtu = vtu_file(model, std::vector<double>(3 * model.node_count, 0.0), 0.0);
  EXPECT_THAT(vtu, ::testing::HasSubstr("Name=\"shear_modulus_pa\""));
  EXPECT_THAT(vtu, ::testing::HasSubstr("Name=\"lame_lambda_pa\""));

  JobSpec nothing = s;
  apply_override(nothing, "materials.regions[1].box.min_m.y=1");  // 1 m: beside the body
  EXPECT_TRUE(has_error(errors_of([&] { to_scene(nothing); }), "materials.regions[1].box", "selects no element"));
  JobSpec unset = s;
  unset.mutable_materials()->mutable_regions(0)->clear_material();
  EXPECT_TRUE(has_error(errors_of([&] { to_scene(unset); }), "materials.regions[0].material", "sets nothing"));
  JobSpec file = s;
  apply_override(file, "geometry.lammps_data.path=robot.data");
  EXPECT_TRUE(has_error(errors_of([&] { to_scene(file); }), "materials.regions", "use_file_coefficients"));
}

TEST(SpecTranslate, NativeGeometries) {
  {
    const JobSpec s = parse_spec_json(R"({
      "geometry": {"single_cilium": {"length_m": 0.004, "diameter_m": 0.0008, "mesh_size_m": 0.0002}},
      "magnetization": {"magnitude_a_per_m": 40000, "uniform_angle_deg": 90},
      "solver": {"duration_s": 0.01}})");
    const Scene scene = to_scene(s);
    ASSERT_EQ(scene.mesh.cilium_count(), 1);
    EXPECT_NEAR(scene.element_magnetization[0].z, 40000, 1e-9);
    EXPECT_NEAR(scene.element_material[0].shear_modulus, 62.08, 1e-12);
    ASSERT_EQ(scene.constraints.clamped.size(), 1u);  // the root plane
    int root = 0;
    for (const auto& p : scene.mesh.nodes) root += scene.constraints.clamped[0].box.contains(p, 1e-6);
    EXPECT_GT(root, 0);
    EXPECT_LT(root, scene.mesh.node_count());
  }
  {
    JobSpec s = parse_spec_json(R"({
      "geometry": {"carpet": {"cilia_count": 8, "cilium_length_m": 0.004, "cilium_diameter_m": 0.0008,
        "pitch_m": 0.004, "substrate_thickness_m": 0.0008, "substrate_width_m": 0.004,
        "substrate_margin_m": 0.002, "mesh_size_m": 0.0004, "orientation": "INVERTED_ON_FLOOR"}},
      "magnetization": {"magnitude_a_per_m": 40000, "wave": {"theta0_deg": 225, "wave_vector_rad_per_m": -185.44}},
      "solver": {"duration_s": 0.01}})");
    const Scene scene = to_scene(s);
    ASSERT_EQ(scene.mesh.cilium_count(), 8);
    EXPECT_TRUE(scene.constraints.clamped.empty());  // a free robot
    for (int e = 0; e < scene.mesh.element_count(); ++e) {
      const int c = scene.mesh.element_part[e];
      if (c < 0) continue;
      const double a = 225 * kPi / 180 - 185.44 * c * 0.004;
      EXPECT_NEAR(scene.element_magnetization[e].x, 40000 * std::cos(a), 1e-6);
    }
    apply_override(s, "geometry.carpet.orientation=UPRIGHT_CLAMPED");
    EXPECT_EQ(to_scene(s).constraints.clamped.size(), 1u);  // the slab's bottom face
  }
}

// Bad setups that used to pass validation and fail later as "element inverted": a robot whose
// nodes start below the floor is refused when the model is built, with the field named; a run
// with an explicit step far above the stability limit fails with that limit in its message.
TEST(TranslateErrors, NodesStartingBelowTheFloorNameTheField) {
  JobSpec s = make_preset("crawl-anti-6d");
  apply_override(s, "geometry.carpet.mesh_size_m=0.0008");
  apply_override(s, "geometry.carpet.cilia_count=3");
  apply_override(s, "contact.wall.height_m=0.004");
  try {
    compile(to_scene(s));
    FAIL() << "compiled a robot that starts inside the floor";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("contact.wall.height_m"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("below the floor"));
  }
}

TEST(TranslateErrors, AnUnstableExplicitStepSaysTheStableOne) {
  JobSpec s = make_preset("single-cilium-90");
  apply_override(s, "solver.time_step_s=1e-3");
  apply_override(s, "solver.duration_s=0.01");
  const Model m = compile(to_scene(s));
  try {
    run(m, {});
    FAIL() << "a step 250x the stable one ran";
  } catch (const SimulationError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("estimated stable step"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("solver.time_step_s"));
  }
}

}  // namespace
}  // namespace metachron::spec

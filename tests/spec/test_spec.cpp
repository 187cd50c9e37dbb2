// The job spec as users write it: protobuf JSON files, --set overrides, validation messages.
#include <cmath>
#include <fstream>
#include <initializer_list>

#include <google/protobuf/util/message_differencer.h>

#include "spec/presets.h"
#include "tests/spec/spec_test_util.h"

namespace metachron::spec {
namespace {

using namespace testing;
using google::protobuf::util::MessageDifferencer;

// ---- JSON ------------------------------------------------------------------------------------

TEST(SpecJson, RoundTripKeepsEveryField) {
  const JobSpec a = load_spec_file(example("crawl_anti_6d_reference.json"));
  ASSERT_EQ(a.magnetization().per_cilium_deg().values_size(), 20);
  const std::string json = to_json(a);
  EXPECT_NE(json.find("\"per_cilium_deg\""), std::string::npos);  // snake_case names
  EXPECT_NE(json.find("\"magnitude_t\""), std::string::npos);
  const JobSpec b = parse_spec_json(json);
  EXPECT_TRUE(MessageDifferencer::Equals(a, b)) << json;
}

// Found by fuzz/fuzz_jobspec: a -0.0 survives protobuf's binary form but not its JSON, so a
// spec read back from the spec.json written for it had another fingerprint, and a checkpoint
// of it was refused on resume. Zeros are +0 after parsing and in the fingerprint.
TEST(SpecJson, NegativeZeroReadsBackWithTheSameFingerprint) {
  JobSpec a = make_preset("single-cilium-90");
  a.mutable_solver()->set_drag_time_s(-0.0);
  a.mutable_magnetization()->mutable_per_cilium_deg()->add_values()->set_number_value(-0.0);
  const JobSpec b = parse_spec_json(to_json(a));
  EXPECT_EQ(fingerprint(a), fingerprint(b));
  EXPECT_EQ(to_json(parse_spec_json(to_json(b))), to_json(b));
  const JobSpec c = parse_spec_json(R"({"solver": {"drag_time_s": -0.0, "duration_s": 0.5}})");
  EXPECT_FALSE(std::signbit(c.solver().drag_time_s()));
  JobSpec d;
  d.mutable_solver()->set_duration_s(0.5);
  EXPECT_EQ(fingerprint(c), fingerprint(d));
}

// Which checkpoints a spec may go on from: its own (any thread count), the same run's over
// another duration (an extension), nothing else.
TEST(SpecJson, ACheckpointContinuesTheSameRunOverAnyDuration) {
  const JobSpec a = make_preset("crawl-anti-6d");
  const std::string print = fingerprint(a);
  JobSpec threads = a, longer = a, seed = a;
  threads.mutable_solver()->set_threads(2);
  EXPECT_EQ(continuation(threads, print), Continuation::kSame);
  longer.mutable_solver()->set_duration_s(a.solver().duration_s() * 4);
  EXPECT_EQ(continuation(longer, print), Continuation::kOtherDuration);
  longer.mutable_solver()->set_threads(2);
  EXPECT_EQ(continuation(longer, print), Continuation::kOtherDuration);
  seed.mutable_solver()->set_seed(a.solver().seed() + 1);
  EXPECT_EQ(continuation(seed, print), Continuation::kNone);
  longer.mutable_field()->set_magnitude_t(a.field().magnitude_t() * 2);
  EXPECT_EQ(continuation(longer, print), Continuation::kNone);
  EXPECT_EQ(continuation(a, "not a fingerprint"), Continuation::kNone);
}

TEST(SpecJson, RoundTripThroughAFile) {
  JobSpec a = load_spec_file(example("single_cilium_reference.json"));
  const auto path = std::filesystem::temp_directory_path() / "metachron_roundtrip.json";
  save_spec_file(a, path.string());
  EXPECT_TRUE(MessageDifferencer::Equals(a, load_spec_file(path.string())));
  std::filesystem::remove(path);
}

TEST(SpecJson, UnsetOptionalsStayUnset) {
  const JobSpec s = parse_spec_json(R"({"materials": {"cilia": {"shear_modulus_pa": 0}}})");
  EXPECT_TRUE(s.materials().cilia().has_shear_modulus_pa());  // explicit 0 differs from unset
  EXPECT_FALSE(s.materials().cilia().has_lame_lambda_pa());
  EXPECT_FALSE(s.output().has_frame_interval_s());
}

TEST(SpecJson, UnknownFieldIsAnErrorNamingIt) {
  auto errors = errors_of([] { parse_spec_json(R"({"field": {"magnitude_tt": 0.04}})"); });
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_TRUE(has_error(errors, "field.magnitude_tt", "did you mean 'magnitude_t'"));

  errors = errors_of([] { parse_spec_json(R"({"solverr": {}})"); });
  EXPECT_TRUE(has_error(errors, "solverr", "unknown field"));

  // A field renamed for its unit is refused with its new name, not a guess.
  errors = errors_of([] { parse_spec_json(R"({"solver": {"temperature": 1e-9}})"); });
  EXPECT_TRUE(has_error(errors, "solver.temperature", "renamed 'temperature_j' (the same k_B T, in joules)"));
  // A removed field is refused with the reason.
  errors = errors_of([] { parse_spec_json(R"({"solver": {"implicit_order": 2}})"); });
  EXPECT_TRUE(has_error(errors, "solver.implicit_order", "removed: the implicit solver is backward Euler"));
  errors = errors_of([] { parse_spec_json(R"({"solver": {"mass_scale": 4}})"); });
  EXPECT_TRUE(has_error(errors, "solver.mass_scale", "removed: inertial mass scaling failed"));

  errors = errors_of([] {
    parse_spec_json(R"({"constraints": {"clamped": [{}, {"max_m": {"w": 1}}]}})");
  });
  EXPECT_TRUE(has_error(errors, "constraints.clamped[1].max_m.w", "unknown field"));
}

TEST(SpecJson, BadValuesNameTheField) {
  auto errors = errors_of([] { parse_spec_json(R"({"geometry": {"carpet": {"orientation": "SIDEWAYS"}}})"); });
  EXPECT_TRUE(has_error(errors, "geometry.carpet.orientation", "UPRIGHT_CLAMPED, INVERTED_ON_FLOOR"));
  errors = errors_of([] { parse_spec_json(R"({"field": {"magnitude_t": "strong"}})"); });
  EXPECT_TRUE(has_error(errors, "field.magnitude_t", "expected a number"));
  errors = errors_of([] { parse_spec_json(R"({"solver": {"threads": -2}})"); });
  EXPECT_TRUE(has_error(errors, "solver.threads", "non-negative integer"));
  errors = errors_of([] { parse_spec_json(R"({"geometry": {"carpet": {}, "single_cilium": {}}})"); });
  EXPECT_TRUE(has_error(errors, "geometry", "only one of carpet, single_cilium, lammps_data"));
}

TEST(SpecJson, SyntaxErrorsAndMissingFilesAreSpecErrors) {
  EXPECT_FALSE(errors_of([] { parse_spec_json(R"({"field": )"); }).empty());
  EXPECT_FALSE(errors_of([] { parse_spec_json("[1, 2]"); }).empty());
  auto errors = errors_of([] { load_spec_file("/nonexistent/spec.json"); });
  EXPECT_TRUE(has_error(errors, "", "cannot read spec file"));
}

TEST(SpecJson, RelativePathsResolveAgainstTheSpecDirectory) {
  EXPECT_EQ(spec_base_dir("examples/a.json"), "examples");
  EXPECT_EQ(spec_base_dir("a.json"), ".");
  EXPECT_EQ(spec_base_dir("/x/y/a.json"), "/x/y");
}

// ---- --set -----------------------------------------------------------------------------------

TEST(SpecOverride, ScalarsEnumsBoolsCreateNestedMessages) {
  JobSpec s;
  apply_override(s, "field.magnitude_t=0.04");
  apply_override(s, "solver.method=IMPLICIT");
  apply_override(s, "solver.method=explicit");  // enum names are case-insensitive
  apply_override(s, "field.clockwise=true");
  apply_override(s, "solver.seed=18446744073709551615");
  apply_override(s, "geometry.lammps_data.use_file_coefficients=false");
  apply_override(s, "name=sweep 3");
  apply_override(s, "solver.durationS=0.5");  // JSON names work too
  EXPECT_DOUBLE_EQ(s.field().magnitude_t(), 0.04);
  EXPECT_EQ(s.solver().method(), v1::Solver::EXPLICIT);
  EXPECT_TRUE(s.field().clockwise());
  EXPECT_EQ(s.solver().seed(), 18446744073709551615ull);
  EXPECT_TRUE(s.geometry().lammps_data().has_use_file_coefficients());
  EXPECT_FALSE(s.geometry().lammps_data().use_file_coefficients());
  EXPECT_EQ(s.name(), "sweep 3");
  EXPECT_DOUBLE_EQ(s.solver().duration_s(), 0.5);
}

TEST(SpecOverride, ListsVectorsAndItems) {
  JobSpec s;
  apply_override(s, "magnetization.per_cilium_deg=90, 60,30");
  ASSERT_EQ(s.magnetization().per_cilium_deg().values_size(), 3);
  EXPECT_DOUBLE_EQ(s.magnetization().per_cilium_deg().values(1).number_value(), 60);
  apply_override(s, "magnetization.per_cilium_deg[1]=45");
  apply_override(s, "magnetization.per_cilium_deg[3]=0");  // index == size appends
  ASSERT_EQ(s.magnetization().per_cilium_deg().values_size(), 4);
  EXPECT_DOUBLE_EQ(s.magnetization().per_cilium_deg().values(1).number_value(), 45);
  // Another member of the oneof replaces the list.
  apply_override(s, "magnetization.wave.wave_vector_rad_per_m=-130.9");
  EXPECT_EQ(s.magnetization().pattern_case(), v1::Magnetization::kWave);

  apply_override(s, "geometry.placement_offset_m=0,0,0.0023");
  EXPECT_DOUBLE_EQ(s.geometry().placement_offset_m().z(), 0.0023);
  EXPECT_TRUE(s.geometry().placement_offset_m().has_x());

  apply_override(s, "constraints.clamped[0].max_m.z=0.001");
  apply_override(s, "constraints.locks[0].y=1");
  apply_override(s, "constraints.locks[0].nodes.min_m.y=0.002");
  ASSERT_EQ(s.constraints().clamped_size(), 1);
  EXPECT_FALSE(s.constraints().clamped(0).max_m().has_x());  // absent = unbounded
  EXPECT_DOUBLE_EQ(s.constraints().clamped(0).max_m().z(), 0.001);
  EXPECT_TRUE(s.constraints().locks(0).y());
  EXPECT_DOUBLE_EQ(s.constraints().locks(0).nodes().min_m().y(), 0.002);
}

TEST(SpecOverride, ErrorsNameThePath) {
  JobSpec s;
  struct Case {
    const char* assignment;
    const char* path;
    const char* text;
  };
  const Case cases[] = {
      {"field.magnitud_t=1", "field.magnitud_t", "did you mean 'magnitude_t'"},
      {"fieldd.magnitude_t=1", "fieldd", "unknown field"},
      {"solver.temperature=1e-9", "solver.temperature", "renamed 'temperature_j'"},
      {"field.magnitude_t=strong", "field.magnitude_t", "expected a number"},
      {"field.magnitude_t=", "field.magnitude_t", "expected a number"},
      {"field.clockwise=maybe", "field.clockwise", "true or false"},
      {"solver.method=FAST", "solver.method", "EXPLICIT, IMPLICIT"},
      {"solver.threads=-1", "solver.threads", "integer in [0"},
      {"solver.threads=99999999999", "solver.threads", "integer in [0"},
      {"field.magnitude_t.x=1", "field.magnitude_t", "not a message"},
      {"field=1", "field", "is a message"},
      {"constraints.clamped.max_m.z=1", "constraints.clamped", "list of messages"},
      {"constraints.clamped[5].max_m.z=1", "constraints.clamped", "past the end"},
      {"field[0].magnitude_t=1", "field", "not a list"},
      {"magnetization.per_cilium_deg=1,x", "magnetization.per_cilium_deg", "expected a number"},
      {"geometry.placement_offset_m=1,2", "geometry.placement_offset_m", "three numbers"},
      {"field.magnitude_t", "field.magnitude_t", "expected path=value"},
      {"a..b=1", "a..b", "empty field name"},
      {"a[x]=1", "a[x]", "malformed index"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.assignment);
    EXPECT_TRUE(has_error(errors_of([&] { apply_override(s, c.assignment); }), c.path, c.text));
  }
  // A failed list override leaves the list as it was.
  apply_override(s, "magnetization.per_cilium_deg=1,2");
  (void)errors_of([&] { apply_override(s, "magnetization.per_cilium_deg=3,x"); });
  EXPECT_EQ(s.magnetization().per_cilium_deg().values_size(), 2);
}

// ---- validation ------------------------------------------------------------------------------

// Every "field=value" of `assignments` under the message path `prefix` (e.g. "contact.wall.").
void set_each(JobSpec& s, const std::string& prefix, std::initializer_list<const char*> assignments) {
  for (const char* a : assignments) apply_override(s, prefix + a);
}

// A small valid spec (native single cilium) that each table case breaks in one way.
JobSpec valid_native() {
  return parse_spec_json(R"({
    "geometry": {"single_cilium": {"length_m": 0.004, "diameter_m": 0.0008, "mesh_size_m": 0.0002}},
    "magnetization": {"magnitude_a_per_m": 40000, "uniform_angle_deg": 0},
    "field": {"magnitude_t": 0.04, "rotation_rate_deg_per_s": 30},
    "solver": {"duration_s": 0.01},
    "output": {"frame_interval_s": 0.001}
  })");
}

TEST(SpecValidate, TheExamplesAndTheBaseAreValid) {
  EXPECT_TRUE(validate(valid_native()).empty()) << describe(validate(valid_native()));
  EXPECT_TRUE(validate(load_spec_file(example("single_cilium_reference.json"))).empty());
  EXPECT_TRUE(validate(load_spec_file(example("crawl_anti_6d_reference.json"))).empty());
}

TEST(SpecValidate, MalformedSpecsReportTheFieldPath) {
  struct Case {
    const char* name;
    std::function<void(JobSpec&)> mutate;
    const char* path;
    const char* text;
  };
  const double nan = std::nan("");
  const std::vector<Case> cases = {
      {"missing geometry", [](JobSpec& s) { s.clear_geometry(); }, "geometry", "missing"},
      {"NaN field", [=](JobSpec& s) { s.mutable_field()->set_magnitude_t(nan); }, "field.magnitude_t", "NaN"},
      {"inf duration", [](JobSpec& s) { s.mutable_solver()->set_duration_s(INFINITY); },
       "solver.duration_s", "finite"},
      {"NaN in a list", [=](JobSpec& s) { apply_override(s, "magnetization.per_cilium_deg=1,nan"); },
       "magnetization.per_cilium_deg[1]", "NaN"},
      {"NaN in a box", [=](JobSpec& s) { s.mutable_constraints()->add_clamped()->mutable_max_m()->set_z(nan); },
       "constraints.clamped[0].max_m.z", "NaN"},
      {"negative shear modulus",
       [](JobSpec& s) { s.mutable_materials()->mutable_cilia()->set_shear_modulus_pa(-1); },
       "materials.cilia.shear_modulus_pa", "-1 must be > 0"},
      {"zero lambda", [](JobSpec& s) { s.mutable_materials()->mutable_substrate()->set_lame_lambda_pa(0); },
       "materials.substrate.lame_lambda_pa", "0 must be > 0"},
      {"negative density", [](JobSpec& s) { s.mutable_materials()->mutable_cilia()->set_density_kg_m3(-5); },
       "materials.cilia.density_kg_m3", "must be > 0"},
      {"no duration", [](JobSpec& s) { s.mutable_solver()->set_duration_s(0); }, "solver.duration_s", "missing"},
      {"negative duration", [](JobSpec& s) { s.mutable_solver()->set_duration_s(-1); }, "solver.duration_s", "must be > 0"},
      {"absurd duration", [](JobSpec& s) { s.mutable_solver()->set_duration_s(1e5); }, "solver.duration_s", "<= 10000"},
      {"large time step", [](JobSpec& s) { s.mutable_solver()->set_time_step_s(0.01); }, "solver.time_step_s", "<= 0.001"},
      {"too many steps", [](JobSpec& s) {
         s.mutable_solver()->set_duration_s(1e4);
         s.mutable_solver()->set_time_step_s(1e-12);
       }, "solver.time_step_s", "steps"},
      {"zero frame interval", [](JobSpec& s) { s.mutable_output()->set_frame_interval_s(0); },
       "output.frame_interval_s", "must be > 0"},
      {"too many frames", [](JobSpec& s) { s.mutable_output()->set_frame_interval_s(1e-12); },
       "output.frame_interval_s", "frames"},
      {"threads", [](JobSpec& s) { s.mutable_solver()->set_threads(65); }, "solver.threads", "<= 64"},
      {"temperature", [](JobSpec& s) { s.mutable_solver()->set_temperature_j(-1e-9); }, "solver.temperature_j", ">= 0"},
      {"noise with the implicit solver", [](JobSpec& s) {
         s.mutable_solver()->set_temperature_j(1e-9);
         s.mutable_solver()->set_method(v1::Solver::IMPLICIT);
       }, "solver.temperature_j", "allowed 0 with IMPLICIT"},
      {"explicit step with the implicit solver", [](JobSpec& s) {
         s.mutable_solver()->set_time_step_s(3e-7);
         s.mutable_solver()->set_method(v1::Solver::IMPLICIT);
       }, "solver.time_step_s", "allowed 0 = automatic, or 1e-5 .. 0.001 s with IMPLICIT"},
      {"multi-rate with the implicit solver", [](JobSpec& s) {
         s.mutable_solver()->set_multi_rate(true);
         s.mutable_solver()->set_method(v1::Solver::IMPLICIT);
       }, "solver.multi_rate", "allowed false with IMPLICIT"},
      {"a huge preset name", [](JobSpec& s) { s.set_preset(std::string(1 << 20, 'p')); }, "preset",
       "1048576 characters, at most 64"},
      {"a preset name with a newline", [](JobSpec& s) { s.set_preset("crawl\nforged"); }, "preset",
       "control character"},
      {"too many replicas", [](JobSpec& s) { s.mutable_solver()->set_replicas(65); }, "solver.replicas",
       "allowed 0..64"},
      {"replicas without noise", [](JobSpec& s) {
         s.mutable_solver()->set_replicas(4);
         s.mutable_solver()->set_temperature_j(0);
       }, "solver.replicas", "every replica would be the same run"},
      {"field too strong", [](JobSpec& s) { s.mutable_field()->set_magnitude_t(100); }, "field.magnitude_t", "<= 10"},
      {"negative rate", [](JobSpec& s) { s.mutable_field()->set_rotation_rate_deg_per_s(-30); },
       "field.rotation_rate_deg_per_s", ">= 0"},
      {"huge gravity", [](JobSpec& s) { s.mutable_gravity()->set_g_m_per_s2(-1e6); }, "gravity.g_m_per_s2", ""},
      {"no pattern", [](JobSpec& s) { s.mutable_magnetization()->clear_uniform_angle_deg(); },
       "magnetization", "no pattern"},
      {"empty list", [](JobSpec& s) { s.mutable_magnetization()->mutable_per_cilium_deg(); },
       "magnetization.per_cilium_deg", "empty"},
      {"string in list", [](JobSpec& s) {
         s.mutable_magnetization()->mutable_per_cilium_deg()->add_values()->set_string_value("x");
       }, "magnetization.per_cilium_deg[0]", "must be a number"},
      {"huge magnetization", [](JobSpec& s) { s.mutable_magnetization()->set_magnitude_a_per_m(1e9); },
       "magnetization.magnitude_a_per_m", "<= 1e7"},
      {"mesh too coarse", [](JobSpec& s) { s.mutable_geometry()->mutable_single_cilium()->set_mesh_size_m(0.01); },
       "geometry.single_cilium.mesh_size_m", "diameter"},
      {"cilium too long", [](JobSpec& s) { s.mutable_geometry()->mutable_single_cilium()->set_length_m(5); },
       "geometry.single_cilium.length_m", "< 1"},
      {"carpet too big", [](JobSpec& s) {
         apply_override(s, "geometry.carpet.cilia_count=200");
         apply_override(s, "geometry.carpet.rows=50");
         for (const char* a : {"cilium_length_m=0.004", "cilium_diameter_m=0.0008", "pitch_m=0.004",
                               "substrate_thickness_m=0.0008", "substrate_width_m=0.004",
                               "mesh_size_m=0.0001"})
           apply_override(s, std::string("geometry.carpet.") + a);
       }, "geometry.carpet.mesh_size_m", "nodes, at most"},
      {"carpet pitch", [](JobSpec& s) {
         for (const char* a : {"cilia_count=8", "cilium_length_m=0.004", "cilium_diameter_m=0.0008",
                               "pitch_m=0.0008", "substrate_thickness_m=0.0008", "substrate_width_m=0.004",
                               "mesh_size_m=0.0004"})
           apply_override(s, std::string("geometry.carpet.") + a);
       }, "geometry.carpet.pitch_m", "1.05"},
      {"carpet without cilia", [](JobSpec& s) { s.mutable_geometry()->mutable_carpet(); },
       "geometry.carpet.cilia_count", "missing"},
      {"path and content", [](JobSpec& s) {
         s.mutable_geometry()->mutable_lammps_data()->set_path("a.lam");
         s.mutable_geometry()->mutable_lammps_data()->set_content("x");
       }, "geometry.lammps_data", "only one"},
      {"no path nor content", [](JobSpec& s) { s.mutable_geometry()->mutable_lammps_data(); },
       "geometry.lammps_data", "missing"},
      {"content too large", [](JobSpec& s) {
         s.mutable_geometry()->mutable_lammps_data()->set_content(std::string(kMaxContentBytes + 1, 'x'));
       }, "geometry.lammps_data.content", "64 MiB"},
      {"path too long", [](JobSpec& s) {
         s.mutable_geometry()->mutable_lammps_data()->set_path(std::string(kMaxPathChars + 1, 'a'));
       }, "geometry.lammps_data.path", "4097 characters, at most 4096"},
      {"inverted region", [](JobSpec& s) {
         s.mutable_geometry()->mutable_lammps_data()->set_path("a.lam");
         s.mutable_geometry()->mutable_lammps_data()->mutable_magnetic_region_min_m()->set_z(0.005);
         s.mutable_geometry()->mutable_lammps_data()->mutable_magnetic_region_max_m()->set_z(0.004);
       }, "geometry.lammps_data.magnetic_region_max_m.z", ">= magnetic_region_min_m.z"},
      {"lock without axis", [](JobSpec& s) { s.mutable_constraints()->add_locks(); },
       "constraints.locks[0]", "no axis"},
      {"inverted box", [](JobSpec& s) {
         auto* b = s.mutable_constraints()->add_clamped();
         b->mutable_min_m()->set_x(1);
         b->mutable_max_m()->set_x(0);
       }, "constraints.clamped[0].max_m.x", ">= min_m.x"},
      {"placement far away", [](JobSpec& s) { s.mutable_geometry()->mutable_placement_offset_m()->set_z(100); },
       "geometry.placement_offset_m.z", "<= 10"},
      {"poisson ratio", [](JobSpec& s) {
         apply_override(s, "contact.wall.enabled=true");
         apply_override(s, "contact.wall.youngs_modulus_pa=1.5e9");
         apply_override(s, "contact.wall.poisson_ratio=0.6");
       }, "contact.wall.poisson_ratio", "< 0.5"},
      {"negative friction", [](JobSpec& s) {
         apply_override(s, "contact.self.enabled=true");
         apply_override(s, "contact.self.youngs_modulus_pa=185e3");
         apply_override(s, "contact.self.friction_coefficient=-1");
       }, "contact.self.friction_coefficient", ">= 0"},
      {"material model without modulus", [](JobSpec& s) { apply_override(s, "contact.wall.enabled=true"); },
       "contact.wall.youngs_modulus_pa", "missing"},
      {"hooke without stiffness", [](JobSpec& s) {
         apply_override(s, "contact.self.enabled=true");
         apply_override(s, "contact.self.normal_model=HOOKE");
       }, "contact.self.normal_stiffness", "missing"},
      {"default Mindlin stiffness needs a material", [](JobSpec& s) {
         apply_override(s, "contact.self.enabled=true");
         apply_override(s, "contact.self.normal_model=HOOKE");
         apply_override(s, "contact.self.normal_stiffness=8000");
       }, "contact.self.tangential_stiffness", "material normal model"},
      {"tsuji restitution", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1e6", "damping_model=TSUJI", "normal_damping=2"});
       }, "contact.wall.normal_damping", "<= 1"},
      {"cohesive zone without its length", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1.5e9", "normal_model=COHESIVE_ZONE"});
       }, "contact.wall.cohesive_zone_length_m", "missing"},
      {"cohesive zone longer than a millimetre", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1.5e9", "normal_model=COHESIVE_ZONE",
                                       "cohesive_zone_length_m=0.01"});
       }, "contact.wall.cohesive_zone_length_m", "<= 0.001"},
      {"a zone length with the decks' DMT", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1.5e9", "cohesive_zone_length_m=1e-5"});
       }, "contact.wall.cohesive_zone_length_m", "only by normal_model COHESIVE_ZONE"},
      {"an agitation load with the decks' DMT", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1.5e9", "agitation_load_n=0.0009"});
       }, "contact.wall.agitation_load_n", "only by normal_model COHESIVE_ZONE"},
      {"an agitation load above 10 mN", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1.5e9", "normal_model=COHESIVE_ZONE",
                                       "cohesive_zone_length_m=1e-5", "agitation_load_n=0.02"});
       }, "contact.wall.agitation_load_n", "<= 0.01"},
      {"mollified Coulomb without its slip speed", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1.5e9", "tangential_model=MOLLIFIED_COULOMB"});
       }, "contact.wall.slip_velocity_m_per_s", "missing"},
      {"mollified Coulomb faster than 10 m/s", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1.5e9", "tangential_model=MOLLIFIED_COULOMB",
                                       "slip_velocity_m_per_s=20"});
       }, "contact.wall.slip_velocity_m_per_s", "<= 10"},
      {"a slip speed with the decks' Mindlin friction", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1.5e9", "slip_velocity_m_per_s=1e-4"});
       }, "contact.wall.slip_velocity_m_per_s", "only by tangential_model MOLLIFIED_COULOMB"},
      {"mollified Coulomb with the explicit solver below its slip speed", [](JobSpec& s) {
         set_each(s, "contact.wall.", {"enabled=true", "youngs_modulus_pa=1.5e9", "tangential_model=MOLLIFIED_COULOMB",
                                       "slip_velocity_m_per_s=1e-4"});
       }, "contact.wall.slip_velocity_m_per_s", "allowed with EXPLICIT: 0.03 .. 10 m/s"},
      {"mollified Coulomb between nodes", [](JobSpec& s) {
         set_each(s, "contact.self.", {"enabled=true", "youngs_modulus_pa=185e3", "tangential_model=MOLLIFIED_COULOMB"});
       }, "contact.self.tangential_model", "a floor law"},
      {"the cohesive zone between nodes", [](JobSpec& s) {
         set_each(s, "contact.self.", {"enabled=true", "youngs_modulus_pa=185e3", "normal_model=COHESIVE_ZONE"});
       }, "contact.self.normal_model", "a floor law"},
      {"unknown enum number", [](JobSpec& s) { s.mutable_solver()->set_method(static_cast<v1::Solver::Method>(7)); },
       "solver.method", "unknown value 7"},
      {"long name", [](JobSpec& s) { s.set_name(std::string(300, 'n')); }, "name", "at most 256"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    JobSpec s = valid_native();
    c.mutate(s);
    EXPECT_TRUE(has_error(validate(s), c.path, c.text));
  }
}

TEST(SpecValidate, ReportsEveryProblemAtOnce) {
  JobSpec s = valid_native();
  s.mutable_materials()->mutable_cilia()->set_shear_modulus_pa(-1);
  s.mutable_solver()->set_threads(100);
  s.mutable_field()->set_magnitude_t(std::nan(""));
  const auto errors = validate(s);
  EXPECT_EQ(errors.size(), 3u) << describe(errors);
  // to_scene refuses with the same list.
  EXPECT_EQ(errors_of([&] { to_scene(s); }), errors);
}

TEST(SpecValidate, NonFiniteJsonNumbersAreReported) {
  // protobuf JSON accepts "NaN" and "Infinity" for doubles; validation must not.
  const JobSpec s = parse_spec_json(R"({"field": {"magnitude_t": "NaN", "initial_angle_deg": "-Infinity"}})");
  const auto errors = validate(s);
  EXPECT_TRUE(has_error(errors, "field.magnitude_t", "NaN"));
  EXPECT_TRUE(has_error(errors, "field.initial_angle_deg", "-inf"));
}

TEST(SpecValidate, ClassicHookeHistoryLaw) {
  // The metachronal deck's pair gran/hooke/history 8000 8000 0 30 1 1 (docs/contact.md §9).
  JobSpec s = valid_native();
  set_each(s, "contact.self.", {"enabled=true", "normal_model=HOOKE", "normal_stiffness=8000",
                                "tangential_model=HOOKE_HISTORY", "tangential_stiffness=8000",
                                "tangential_damping_per_s=3e4", "friction_coefficient=1"});
  EXPECT_TRUE(validate(s).empty()) << describe(validate(s));
  const ContactSettings c = to_contact_settings(s);
  EXPECT_TRUE(c.self.classic_hooke_history);
  EXPECT_DOUBLE_EQ(c.self.hooke.kn, 8000);          // N/m = mN/mm
  EXPECT_DOUBLE_EQ(*c.self.hooke.kt, 8000);
  EXPECT_DOUBLE_EQ(*c.self.hooke.gamma_t, 30);      // 1/s -> 1/ms
  EXPECT_DOUBLE_EQ(c.self.hooke.gamma_n, 0);
  apply_override(s, "contact.self.normal_model=DMT");
  EXPECT_TRUE(has_error(validate(s), "contact.self.tangential_model", "needs normal_model HOOKE"));
}

TEST(SpecValidate, NamesWithControlCharactersAreRefused) {
  JobSpec s = make_preset("single-cilium-90");
  for (const std::string& bad : {std::string("a\nb"), std::string("a\0b", 3), std::string("tab\there"),
                                std::string("del\x7f")}) {
    s.set_name(bad);
    EXPECT_TRUE(has_error(validate(s), "name", "control character")) << bad.size();
  }
  s.set_name("crawl anti-6d, seed 2 (µ = 0.5)");
  for (const auto& e : validate(s)) EXPECT_NE(e.path, "name") << e.message;
}

TEST(SpecValidate, UnknownEnumNameInJsonIsReportedAtItsPath) {
  auto errors = errors_of([] { parse_spec_json(R"({"contact": {"wall": {"normal_model": "HERTZIAN"}}})"); });
  EXPECT_TRUE(has_error(errors, "contact.wall.normal_model", "DMT"));
}

}  // namespace
}  // namespace metachron::spec

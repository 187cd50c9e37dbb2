// The field's program and non-uniform sources in the spec (docs/fields.md): every bad value a clear
// error naming its field, and the translation into core units.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <numbers>

#include "core/model/compile.h"
#include "core/simulation.h"
#include "spec/presets.h"
#include "tests/spec/spec_test_util.h"

namespace metachron::spec {
namespace {

using testing::describe;
using testing::errors_of;
using testing::has_error;

JobSpec crawler() {
  JobSpec s = make_preset("crawl-anti-6d", {""});
  apply_override(s, "geometry.carpet.cilia_count=3");
  apply_override(s, "geometry.carpet.mesh_size_m=0.0008");
  return s;
}

v1::Vec3* set(v1::Vec3* v, double x, double y, double z) {
  v->set_x(x), v->set_y(y), v->set_z(z);
  return v;
}

std::vector<FieldError> translate_errors(const JobSpec& s) {
  return errors_of([&] { to_scene(s); });
}

TEST(FieldSpec, ADipoleTranslatesToCoreUnits) {
  JobSpec s = crawler();
  auto* d = s.mutable_field()->add_sources()->mutable_dipole();
  set(d->mutable_moment_a_m2(), 0, 0, 0.5);
  set(d->mutable_position_m(), 0.004, 0, -0.005);
  const Scene scene = to_scene(s);
  ASSERT_EQ(scene.field_sources.size(), 1u);
  const FieldSource& src = scene.field_sources[0];
  EXPECT_EQ(src.kind, FieldSourceKind::kDipole);
  EXPECT_DOUBLE_EQ(src.moment.z, 50.0);  // mu0/4pi 0.5 A m^2 = 5e-8 T m^3 = 50 T mm^3
  EXPECT_DOUBLE_EQ(src.position.z, -5.0);
  EXPECT_EQ(src.name, "field.sources[0]");
}

TEST(FieldSpec, BadSourcesNameTheirFields) {
  JobSpec s = crawler();
  auto* f = s.mutable_field();
  f->add_sources();  // no kind
  auto* d = f->add_sources();
  set(d->mutable_dipole()->mutable_moment_a_m2(), 0, 0, 0);
  d->set_start_time_s(-1);
  auto* b = f->add_sources()->mutable_block_magnet();
  set(b->mutable_size_m(), 0.01, 0, 0.01);
  set(b->mutable_remanence_t(), 0, 0, 20);
  auto* c = f->add_sources()->mutable_coil_pair();
  c->set_radius_m(0);
  set(c->mutable_axis(), 0, 0, 0);
  f->add_sources()->mutable_table();
  const auto e = validate(s);
  EXPECT_TRUE(has_error(e, "field.sources[0]", "names no source")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[1].dipole.moment_a_m2", "missing")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[1].start_time_s", "must be")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[2].block_magnet.size_m.y", "missing")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[2].block_magnet.remanence_t", "must be")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[3].coil_pair.radius_m", "missing")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[3].coil_pair.current_a", "missing")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[3].coil_pair.axis", "zero vector")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[4].table.file", "missing")) << describe(e);
}

TEST(FieldSpec, TheSourcesReachIsCheckedAndReachesTheModel) {
  JobSpec s = crawler();
  auto* d = s.mutable_field()->add_sources()->mutable_dipole();
  set(d->mutable_moment_a_m2(), 0, 0, 0.5);
  set(d->mutable_position_m(), 0.004, 0, -0.005);
  s.mutable_field()->set_source_reach_m(5e-6);
  EXPECT_TRUE(validate(s).empty()) << describe(validate(s));
  EXPECT_DOUBLE_EQ(compile(to_scene(s)).source_reach, 5e-3);  // mm

  JobSpec far = s;
  far.mutable_field()->set_source_reach_m(2e-4);
  EXPECT_TRUE(has_error(validate(far), "field.source_reach_m", "must be")) << describe(validate(far));
  JobSpec alone = crawler();
  alone.mutable_field()->set_source_reach_m(5e-6);
  EXPECT_TRUE(has_error(validate(alone), "field.source_reach_m", "without field.sources")) << describe(validate(alone));
  JobSpec implicit = s;
  implicit.mutable_solver()->set_method(v1::Solver::IMPLICIT);
  implicit.mutable_solver()->set_temperature_j(0);
  implicit.mutable_solver()->set_time_step_s(0);
  EXPECT_TRUE(has_error(validate(implicit), "field.source_reach_m", "with solver.method=IMPLICIT"))
      << describe(validate(implicit));
  JobSpec design = s;  // the mode runs the implicit solver and drops the explicit solvers' cache
  design.mutable_solver()->set_mode(v1::Solver::DESIGN);
  for (const auto& e : validate(design)) EXPECT_NE(e.path, "field.source_reach_m") << e.message;
}

TEST(FieldSpec, ProgramsAreChecked) {
  JobSpec s = crawler();  // rotates at 30 deg/s
  auto* p = s.mutable_field()->mutable_program();
  p->set_repeat(true);
  p->add_segments()->set_duration_s(-2);
  set(p->add_segments()->mutable_move_to_m(), 0.01, 0, 0);
  auto e = validate(s);
  EXPECT_TRUE(has_error(e, "field.rotation_rate_deg_per_s", "must be 0 when field.program is set")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.program.segments[0].duration_s", "must be")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.program.segments[1].move_to_m", "uniform field has no position")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.program.repeat", "nothing to repeat")) << describe(e);

  JobSpec t = crawler();
  auto* src = t.mutable_field()->add_sources();
  set(src->mutable_dipole()->mutable_moment_a_m2(), 0, 0, 1);
  set(src->mutable_dipole()->mutable_position_m(), 0, 0, -0.01);
  auto* table = src->mutable_program()->mutable_table();
  for (double v : {0.0, 2.0, 1.0}) table->add_time_s(v);
  table->add_scale(1);
  table->add_x_m(0), table->add_x_m(0.01), table->add_x_m(0.02);
  src->mutable_program()->add_segments();
  e = validate(t);
  EXPECT_TRUE(has_error(e, "field.sources[0].program", "both segments and a table")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[0].program.table.time_s[2]", "increase strictly")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[0].program.table.scale", "1 values for 3 times")) << describe(e);
  EXPECT_TRUE(has_error(e, "field.sources[0].program.table", "all three position columns")) << describe(e);
}

TEST(FieldSpec, ASourceInsideTheBodyIsRefused) {
  JobSpec s = crawler();
  auto* d = s.mutable_field()->add_sources()->mutable_dipole();
  set(d->mutable_moment_a_m2(), 0, 0, 1);
  set(d->mutable_position_m(), 0.012, 0.004, 0.004);  // among the cilia
  auto e = translate_errors(s);
  EXPECT_TRUE(has_error(e, "field.sources[0].dipole.position_m", "lies within the body")) << describe(e);

  JobSpec m = crawler();
  auto* b = m.mutable_field()->add_sources()->mutable_block_magnet();
  set(b->mutable_size_m(), 0.01, 0.01, 0.01);
  set(b->mutable_center_m(), 0.012, 0.004, -0.002);  // its top reaches into the robot
  set(b->mutable_remanence_t(), 0, 0, 1.3);
  e = translate_errors(m);
  EXPECT_TRUE(has_error(e, "field.sources[0].block_magnet", "overlaps the body")) << describe(e);
}

class TableFile : public ::testing::Test {
 protected:
  std::filesystem::path dir = std::filesystem::temp_directory_path() / ("metachron-table-" + std::to_string(::getpid()));
  void SetUp() override { std::filesystem::create_directories(dir); }
  void TearDown() override { std::filesystem::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
  JobSpec with_table(const std::string& path) {
    JobSpec s = crawler();
    s.mutable_field()->add_sources()->mutable_table()->set_file(path);
    return s;
  }
};

TEST_F(TableFile, BadFilesAreNamedWithTheirLine) {
  auto e = translate_errors(with_table(write("h.csv", "x,y,z,bx,by,bz\n")));
  EXPECT_TRUE(has_error(e, "field.sources[0].table.file", "header x_m,y_m,z_m,bx_t,by_t,bz_t")) << describe(e);
  e = translate_errors(with_table(write("n.csv", "x_m,y_m,z_m,bx_t,by_t,bz_t\n0,0,0,1,2\n")));
  EXPECT_TRUE(has_error(e, "field.sources[0].table.file", "line 2: six finite numbers")) << describe(e);
  e = translate_errors(with_table(write("g.csv", "x_m,y_m,z_m,bx_t,by_t,bz_t\n0,0,0,0,0,0\n1,0,0,0,0,0\n0,1,0,0,0,0\n1,1,0,0,0,0\n"
                                                 "0,0,1,0,0,0\n1,0,1,0,0,0\n0,1,1,0,0,0\n")));
  EXPECT_TRUE(has_error(e, "field.sources[0].table.file", "7 rows for a 2 x 2 x 2 grid")) << describe(e);
  e = translate_errors(with_table((dir / "absent.csv").string()));
  EXPECT_TRUE(has_error(e, "field.sources[0].table.file", "no such file")) << describe(e);
}

TEST_F(TableFile, AGridThatDoesNotCoverTheBodyIsRefused) {
  std::string text = "x_m,y_m,z_m,bx_t,by_t,bz_t\n";
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) text += std::to_string(0.001 * i) + "," + std::to_string(0.001 * j) + "," + std::to_string(0.001 * k) + ",0,0,0.01\n";
  const auto e = translate_errors(with_table(write("small.csv", text)));
  EXPECT_TRUE(has_error(e, "field.sources[0].table.file", "does not cover the body")) << describe(e);
}

}  // namespace
}  // namespace metachron::spec

namespace metachron::spec {
namespace {

// examples/fields/: each spec validates, compiles and runs its first millisecond with its sources on.
TEST(FieldExamples, EachCompilesAndRunsItsFirstMilliseconds) {
  for (const char* name : {"fields/magnet_drag.json", "fields/magnet_tow.json", "fields/gradient_steer.json",
                           "fields/pause_program.json"}) {
    JobSpec s = load_spec_file(testing::example(name));
    apply_override(s, "solver.duration_s=0.001");
    apply_override(s, "output.frame_interval_s=0.0002");
    const auto e = validate(s);
    ASSERT_TRUE(e.empty()) << name << describe(e);
    const Model m = compile(to_scene(s));
    EXPECT_EQ(m.sources.sources().size(), static_cast<size_t>(s.field().sources_size())) << name;
    int frames = 0;
    RunHooks hooks;
    hooks.on_frame = [&](const Frame&) { ++frames; };
    const auto result = run(m, hooks);
    EXPECT_TRUE(result.summary.complete) << name;
    EXPECT_GE(frames, 5) << name;
  }
  // The pause program holds the field for 3 s in the second half of each cycle.
  const Model m = compile(to_scene(load_spec_file(testing::example("fields/pause_program.json"))));
  const double half = 180 / 29.9988 * 1e3, start = m.field.start_ms;  // ms
  EXPECT_NEAR(field_angle(m.field, start + half + half / 2 + 1000), field_angle(m.field, start + half + half / 2 + 2500), 1e-12);
  EXPECT_NEAR(field_angle(m.field, start + 2 * half + 3000) - field_angle(m.field, start), -2 * std::numbers::pi, 1e-9);
}

}  // namespace
}  // namespace metachron::spec

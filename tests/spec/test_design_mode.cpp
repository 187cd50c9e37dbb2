// solver.mode DESIGN (spec/design_mode.h): what it resolves a spec into, what it refuses, where it
// warns that a run leaves its calibration, and that the summary says which mode ran.
#include <google/protobuf/util/message_differencer.h>
#include <gmock/gmock.h>

#include "core/model/compile.h"
#include "core/simulation.h"
#include "spec/design_mode.h"
#include "spec/presets.h"
#include "tests/spec/spec_test_util.h"

namespace metachron::spec {
namespace {

using namespace testing;
using ::testing::HasSubstr;

v1::JobSpec design_preset(const std::string& name) {
  v1::JobSpec s = make_preset(name);
  s.mutable_solver()->set_mode(v1::Solver::DESIGN);
  return s;
}

bool contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const auto& l : lines)
    if (l.find(text) != std::string::npos) return true;
  return false;
}

TEST(DesignMode, ResolvesTheSolverAndTheFloorLawsAndKeepsTheWallsMaterial) {
  const v1::JobSpec in = design_preset("crawl-anti-6d");
  ASSERT_EQ(in.solver().method(), v1::Solver::EXPLICIT);  // the preset's own, replaced below
  ASSERT_GT(in.solver().temperature_j(), 0);
  const v1::JobSpec r = resolve_mode(in);
  EXPECT_EQ(r.solver().method(), v1::Solver::IMPLICIT);
  EXPECT_EQ(r.solver().temperature_j(), 0);
  EXPECT_EQ(r.solver().time_step_s(), 0);
  EXPECT_FALSE(r.solver().multi_rate());
  EXPECT_EQ(r.solver().mode(), v1::Solver::DESIGN);
  const auto& w = r.contact().wall();
  EXPECT_EQ(w.normal_model(), v1::Contact::COHESIVE_ZONE);
  EXPECT_EQ(w.cohesion_j_per_m2(), design::kCohesionJPerM2);
  EXPECT_EQ(w.cohesive_zone_length_m(), design::kZoneLengthM);
  EXPECT_EQ(w.tangential_model(), v1::Contact::MOLLIFIED_COULOMB);
  EXPECT_EQ(w.slip_velocity_m_per_s(), design::kSlipVelocityMPerS);
  EXPECT_EQ(w.tangential_damping_ratio(), 0);
  EXPECT_EQ(w.youngs_modulus_pa(), in.contact().wall().youngs_modulus_pa());
  EXPECT_EQ(w.friction_coefficient(), in.contact().wall().friction_coefficient());
  EXPECT_EQ(w.height_m(), in.contact().wall().height_m());
  // Everything outside the solver and the wall is the spec's.
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(r.field(), in.field()));
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(r.contact().self(), in.contact().self()));
  EXPECT_TRUE(validate(in).empty()) << describe(validate(in));
}

TEST(DesignMode, LeavesAFaithfulSpecAsItIs) {
  v1::JobSpec in = make_preset("crawl-anti-6d");
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(resolve_mode(in), in));
  in.mutable_solver()->set_mode(v1::Solver::FAITHFUL);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(resolve_mode(in), in));
  EXPECT_TRUE(design_calibration_warnings(in).empty());
}

TEST(DesignMode, KeepsTheSpecsOwnDesignWallAndSaysItLeftTheCalibration) {
  v1::JobSpec in = design_preset("crawl-anti-6d");
  auto* w = in.mutable_contact()->mutable_wall();
  w->set_normal_model(v1::Contact::COHESIVE_ZONE);
  w->set_cohesion_j_per_m2(0.01);
  w->set_cohesive_zone_length_m(2e-5);
  const v1::JobSpec r = resolve_mode(in);
  EXPECT_EQ(r.contact().wall().cohesion_j_per_m2(), 0.01);
  EXPECT_EQ(r.contact().wall().cohesive_zone_length_m(), 2e-5);
  EXPECT_EQ(r.contact().wall().tangential_model(), v1::Contact::MOLLIFIED_COULOMB);
  EXPECT_TRUE(contains(design_calibration_warnings(in), "the spec's own design wall (cohesion 0.01 J/m2"));
}

TEST(DesignMode, WarnsWhereARunLeavesItsCalibration) {
  EXPECT_TRUE(design_calibration_warnings(design_preset("crawl-sym-10d")).empty())
      << design_calibration_warnings(design_preset("crawl-sym-10d")).front();

  v1::JobSpec fast = design_preset("crawl-anti-6d");
  fast.mutable_field()->set_rotation_rate_deg_per_s(300);
  EXPECT_TRUE(contains(design_calibration_warnings(fast), "this run's is 1.2 s"));

  v1::JobSpec strong = design_preset("crawl-anti-6d");
  strong.mutable_field()->set_magnitude_t(2 * strong.field().magnitude_t());
  EXPECT_TRUE(contains(design_calibration_warnings(strong), "calibrated at the crawling decks' field"));

  v1::JobSpec slippery = design_preset("crawl-anti-6d");
  slippery.mutable_contact()->mutable_wall()->set_friction_coefficient(0.5);
  EXPECT_TRUE(contains(design_calibration_warnings(slippery), "this run's is 0.5"));

  v1::JobSpec agitated = design_preset("crawl-anti-6d");  // the mode's own wall with an agitation load
  agitated.mutable_contact()->mutable_wall()->set_agitation_load_n(9e-4);
  EXPECT_EQ(resolve_mode(agitated).contact().wall().agitation_load_n(), 9e-4);
  EXPECT_TRUE(contains(design_calibration_warnings(agitated), "agitation load 0.0009 N"));

  EXPECT_TRUE(contains(design_calibration_warnings(design_preset("rolling")), "from preset rolling"));
}

TEST(DesignMode, RefusesReplicasAndAnUnknownModeNamingTheField) {
  v1::JobSpec in = design_preset("crawl-anti-6d");
  in.mutable_solver()->set_replicas(4);
  EXPECT_TRUE(has_error(validate(in), "solver.replicas", "with solver.mode=DESIGN"));
  EXPECT_EQ(validate(in).size(), 1u) << describe(validate(in));

  v1::JobSpec odd = make_preset("crawl-anti-6d");
  odd.mutable_solver()->set_mode(static_cast<v1::Solver::Mode>(7));
  EXPECT_TRUE(has_error(validate(odd), "solver.mode", "allowed FAITHFUL or DESIGN"));
}

TEST(DesignMode, ReachesTheModelAndTheSummarySaysWhichModeRan) {
  v1::JobSpec in = design_preset("crawl-anti-6d");
  in.mutable_solver()->set_duration_s(0.02);
  in.mutable_output()->set_frame_interval_s(0.01);
  in.mutable_field()->set_rotation_rate_deg_per_s(300);  // outside the calibration: a warning
  const Model m = compile(to_scene(in));
  EXPECT_EQ(m.solver.mode, SolverMode::kDesign);
  EXPECT_EQ(m.solver.method, SolverMethod::kImplicit);
  EXPECT_EQ(m.solver.temperature, 0);
  EXPECT_EQ(m.wall.law.models.normal, contact::NormalModel::kCohesiveZone);
  const RunResult r = run(m, {});
  EXPECT_EQ(r.summary.mode, "DESIGN");
  EXPECT_THAT(summary_json(r.summary), HasSubstr("\"mode\": \"DESIGN\""));
  EXPECT_TRUE(contains(r.summary.warnings, "this run's is 1.2 s"));

  const Summary faithful = SummaryBuilder().finish(compile(to_scene(make_preset("single-cilium-0"))));
  EXPECT_EQ(faithful.mode, "FAITHFUL");
}

}  // namespace
}  // namespace metachron::spec

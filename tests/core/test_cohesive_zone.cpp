// The cohesive-zone floor law (docs/contact.md §3.6), the design mode's wall: DMT inside the
// contact, its adhesion carried smoothly to zero across a gap of delta_c instead of jumping.
// Expected values are worked from the formulas of docs/contact.md, not from the implementation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/contact/contact_law.h"
#include "core/contact/wall_contact.h"

namespace metachron::contact {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kR = 0.15;       // node radius, mm (the decks' 0.3-mm nodes)
constexpr double kGap = 0.01;     // delta_c, mm
constexpr double kMass = 0.005;   // mg

MaterialParams wall_material() {  // the decks' wall (docs/contact.md §9)
  MaterialParams p;
  p.youngs_modulus = 1.5e6;
  p.poisson_ratio = 0.44;
  p.cohesion = 1.5;
  p.normal_damping = 10;
  p.tangential_damping_ratio = 1;
  p.friction = 1;
  p.cohesive_length = kGap;
  return p;
}
ContactLaw law_of(NormalModel normal) {
  return make_wall_law({normal, DampingModel::kMassVelocity, TangentialModel::kMindlinRescale, false},
                       wall_material(), false);
}
// Normal force on a node at overlap delta (negative: a gap) moving with normal velocity vz.
double normal_force(const ContactLaw& law, double delta, double vz = 0) {
  TangentialHistory h;
  const double n[3] = {0, 0, 1}, v[3] = {0, 0, vz};
  double f[3];
  contact_force(law, delta, kR, kMass, n, v, 1e-3, false, h, f);
  return f[2];
}

TEST(CohesiveZoneWall, InsideTheContactItIsDmt) {
  const ContactLaw cz = law_of(NormalModel::kCohesiveZone), dmt = law_of(NormalModel::kDmt);
  for (double delta : {1e-9, 1e-4, 3e-3, 2e-2})
    for (double vz : {0.0, -0.3, 0.2}) EXPECT_EQ(normal_force(cz, delta, vz), normal_force(dmt, delta, vz)) << delta;
}

TEST(CohesiveZoneWall, AcrossTheGapTheAdhesionFallsAsTheSmoothstep) {
  const ContactLaw cz = law_of(NormalModel::kCohesiveZone);
  const double pulloff = 4 * kPi * 1.5 * kR;  // 4 pi gamma R
  for (double s : {0.0, 0.1, 0.25, 0.5, 0.8, 0.999}) {
    const double w = 1 - 3 * s * s + 2 * s * s * s;
    EXPECT_NEAR(normal_force(cz, -s * kGap), -pulloff * w, 1e-12 * pulloff) << s;
  }
  EXPECT_EQ(normal_force(cz, -kGap), 0.0);
  EXPECT_EQ(normal_force(cz, -2 * kGap), 0.0);
  EXPECT_TRUE(in_contact(cz, -0.5 * kGap, kR, false));  // no hysteresis: touching before or not
  EXPECT_FALSE(in_contact(cz, -kGap, kR, true));
  EXPECT_EQ(contact_reach(cz), kGap);
  EXPECT_EQ(contact_reach(law_of(NormalModel::kDmt)), 0.0);
}

TEST(CohesiveZoneWall, TheForceIsContinuouslyDifferentiableInTheOverlap) {
  const ContactLaw cz = law_of(NormalModel::kCohesiveZone);
  const double pulloff = 4 * kPi * 1.5 * kR;
  // Value and slope match from both sides at zero overlap and at the end of the zone, against
  // a DMT jump of F_po. At zero overlap the slope is 0 from the gap and (3/2) k_n sqrt(R delta)
  // from the contact (Hertz), which goes to 0 with the overlap: one-sided slopes at h and h/100
  // shrink by sqrt(100).
  auto slope_right = [&](double at, double h) { return (normal_force(cz, at + 2 * h) - normal_force(cz, at + h)) / h; };
  auto slope_left = [&](double at, double h) { return (normal_force(cz, at - h) - normal_force(cz, at - 2 * h)) / h; };
  for (double at : {0.0, -kGap}) {
    const double h = 1e-9;
    EXPECT_NEAR(normal_force(cz, at - h), normal_force(cz, at + h), 1e-6 * pulloff) << at;
    EXPECT_NEAR(slope_left(at, h), 0.0, 1e-3 * pulloff / kGap) << at;
  }
  EXPECT_NEAR(slope_right(-kGap, 1e-9), 0.0, 1e-3 * pulloff / kGap);
  EXPECT_NEAR(slope_right(0.0, 1e-8) / slope_right(0.0, 1e-10), 10.0, 0.5);
  EXPECT_LT(slope_right(0.0, 1e-10), 0.05 * pulloff / kGap);  // the stiff decks wall: 8.8 against 283
  const ContactLaw dmt = law_of(NormalModel::kDmt);
  EXPECT_FALSE(in_contact(dmt, -1e-9, kR, true));  // the decks' law: nothing across any gap
}

TEST(CohesiveZoneWall, TheWorkOfSeparationIsHalfThePulloffTimesTheZone) {
  // Pulling a node from zero overlap out of the zone takes F_po delta_c / 2 (the smoothstep's
  // mean is 1/2): the cohesive zone's own surface energy, beside the contact's.
  const ContactLaw cz = law_of(NormalModel::kCohesiveZone);
  const int n = 20000;
  double work = 0;
  for (int k = 0; k < n; ++k) work -= normal_force(cz, -(k + 0.5) * kGap / n) * kGap / n;
  EXPECT_NEAR(work, 4 * kPi * 1.5 * kR * kGap / 2, 1e-8);
}

TEST(CohesiveZoneWall, DampingAndFrictionCapFadeWithTheAdhesion) {
  const ContactLaw cz = law_of(NormalModel::kCohesiveZone);
  const double pulloff = 4 * kPi * 1.5 * kR;
  const double s = 0.5, w = 1 - 3 * s * s + 2 * s * s * s;
  // mass_velocity damping -eta m v_n, scaled by the window across the gap.
  EXPECT_NEAR(normal_force(cz, -s * kGap, -0.2) - normal_force(cz, -s * kGap), 10 * kMass * 0.2 * w, 1e-15);
  TangentialHistory h;
  ContactForceParts parts;
  const double n[3] = {0, 0, 1}, v[3] = {0.1, 0, 0};
  double f[3];
  contact_force(cz, -s * kGap, kR, kMass, n, v, 1e-3, false, h, f, &parts);
  EXPECT_NEAR(parts.critical_force, 1.0 * pulloff * w, 1e-12);  // mu F_po w
  EXPECT_EQ(parts.contact_radius, 0.0);
  EXPECT_EQ(h.xi[0], 0.0);  // no tangential spring across a gap
}

// docs/contact.md §4.8: F_n0 gains F_ag w, in the contact (w = 1) and across the gap, on both
// caps; the normal force does not change.
TEST(CohesiveZoneWall, TheAgitationLoadAddsToEveryNodesCapAndFadesWithTheWindow) {
  const double pulloff = 4 * kPi * 1.5 * kR, agitation = 0.9, mu = 0.7;
  MaterialParams p = wall_material();
  p.friction = mu;
  p.agitation_load = agitation;
  for (bool legacy : {false, true}) {
    const ContactModels models{NormalModel::kCohesiveZone, DampingModel::kMassVelocity,
                               TangentialModel::kMindlinRescale, false, legacy};
    const ContactLaw with = make_wall_law(models, p, false);
    MaterialParams q = p;
    q.agitation_load = 0;
    const ContactLaw without = make_wall_law(models, q, false);
    for (double delta : {2e-3, 1e-6, -0.5 * kGap, -0.9 * kGap, -kGap}) {
      const double s = delta < 0 ? -delta / kGap : 0, w = 1 - 3 * s * s + 2 * s * s * s;
      const double n[3] = {0, 0, 1}, v[3] = {0.1, 0, 0};
      TangentialHistory h1, h2;
      ContactForceParts a, b;
      double f1[3], f2[3];
      contact_force(with, delta, kR, kMass, n, v, 1e-3, false, h1, f1, &a);
      contact_force(without, delta, kR, kMass, n, v, 1e-3, false, h2, f2, &b);
      EXPECT_NEAR(a.critical_force - b.critical_force, mu * agitation * w, 1e-12) << delta << legacy;
      EXPECT_EQ(a.normal_total, b.normal_total) << delta;
      if (delta < 0) {
        EXPECT_NEAR(b.critical_force, mu * pulloff * w, 1e-12) << delta;
      }
    }
  }
}

TEST(CohesiveZoneWall, TheFloorAttractsANodeInTheGapWithoutCountingItAsTouching) {
  WallContact w;
  w.enabled = true;
  w.law = law_of(NormalModel::kCohesiveZone);
  w.height = 0;
  w.radius = kR;
  TangentialHistory h;
  std::uint8_t touching = 0;
  const double v[3] = {0, 0, 0};
  double f[3];
  wall_force(w, kR + 0.5 * kGap, v, kMass, 1e-3, false, h, f, touching);
  EXPECT_LT(f[2], 0);  // pulled down
  EXPECT_EQ(touching, 0);
  wall_force(w, kR - 1e-4, v, kMass, 1e-3, false, h, f, touching);
  EXPECT_EQ(touching, 1);
  wall_force(w, kR + 1.01 * kGap, v, kMass, 1e-3, false, h, f, touching);
  EXPECT_EQ(f[2], 0.0);
  EXPECT_EQ(touching, 0);
}

TEST(CohesiveZoneWall, ValidationNamesTheZoneLength) {
  MaterialParams p = wall_material();
  p.cohesive_length = 0;
  const auto errors = validate_all(p, {NormalModel::kCohesiveZone, DampingModel::kMassVelocity,
                                       TangentialModel::kMindlinRescale, false});
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("cohesive_zone_length_m"), std::string::npos) << errors[0];
  EXPECT_FALSE(validate_all(wall_material(), {NormalModel::kCohesiveZone, DampingModel::kMassVelocity,
                                              TangentialModel::kMindlinRescale, true})
                   .empty());  // limit_damping: an adhesive model
  p = wall_material();
  p.agitation_load = -0.1;
  const auto negative = validate_all(p, {NormalModel::kCohesiveZone, DampingModel::kMassVelocity,
                                         TangentialModel::kMindlinRescale, false});
  ASSERT_EQ(negative.size(), 1u);
  EXPECT_NE(negative[0].find("agitation_load_n"), std::string::npos) << negative[0];
}

}  // namespace
}  // namespace metachron::contact

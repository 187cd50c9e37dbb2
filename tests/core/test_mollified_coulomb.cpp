// The mollified Coulomb floor friction (docs/contact.md §4.7), the design mode's friction: the
// Coulomb force reached smoothly in the slip speed, so that a tip under a tangential load below
// the cap creeps instead of sticking. Expected values are worked from the formula of
// docs/contact.md, not from the implementation.
#include <gtest/gtest.h>

#include <cmath>

#include "core/contact/contact_law.h"
#include "core/contact/wall_contact.h"

namespace metachron::contact {
namespace {

constexpr double kR = 0.15;      // node radius, mm
constexpr double kMass = 0.005;  // mg
constexpr double kSlip = 1e-4;   // eps_v, mm/ms

ContactLaw design_wall() {
  MaterialParams p;
  p.youngs_modulus = 1.5e6;
  p.poisson_ratio = 0.44;
  p.cohesion = 0.015;
  p.normal_damping = 10;
  p.friction = 0.8;
  p.cohesive_length = 0.01;
  p.slip_velocity = kSlip;
  return make_wall_law({NormalModel::kCohesiveZone, DampingModel::kMassVelocity, TangentialModel::kMollifiedCoulomb,
                        false},
                       p, false);
}
// Tangential force along x and the cap on a node pressed by overlap delta sliding at vx.
double friction(const ContactLaw& law, double vx, double delta = 1e-3, double* cap = nullptr,
                TangentialHistory* history = nullptr) {
  TangentialHistory local;
  TangentialHistory& h = history ? *history : local;
  ContactForceParts parts;
  const double n[3] = {0, 0, 1}, v[3] = {vx, 0, 0};
  double f[3];
  contact_force(law, delta, kR, kMass, n, v, 1e-3, false, h, f, &parts);
  if (cap) *cap = parts.critical_force;
  EXPECT_EQ(f[1], 0.0);
  return f[0];
}

TEST(MollifiedCoulombWall, TheForceIsTheMollifierOfTheSlipSpeed) {
  const ContactLaw law = design_wall();
  double cap = 0;
  friction(law, 0.0, 1e-3, &cap);
  ASSERT_GT(cap, 0);
  for (double y : {0.0, 0.01, 0.3, 0.5, 0.9, 0.999}) {
    const double expected = -cap * y * (2 - y);  // f(y) = y (2 - y)
    EXPECT_NEAR(friction(law, y * kSlip), expected, 1e-12 * cap) << y;
    EXPECT_NEAR(friction(law, -y * kSlip), -expected, 1e-12 * cap) << y;
  }
  for (double y : {1.0, 1.5, 10.0, 1e4}) EXPECT_NEAR(friction(law, y * kSlip), -cap, 1e-12 * cap) << y;
}

TEST(MollifiedCoulombWall, ItIsContinuouslyDifferentiableInTheSlipSpeed) {
  const ContactLaw law = design_wall();
  double cap = 0;
  friction(law, 0.0, 1e-3, &cap);
  const double h = 1e-9 * kSlip;
  // At full slip the slope is 0 from both sides; at rest it is the creep stiffness 2 cap/eps_v.
  EXPECT_NEAR((friction(law, kSlip + h) - friction(law, kSlip)) / h, 0.0, 1e-6 * cap / kSlip);
  EXPECT_NEAR((friction(law, kSlip) - friction(law, kSlip - h)) / h, 0.0, 1e-6 * cap / kSlip);
  EXPECT_NEAR((friction(law, h) - friction(law, -h)) / (2 * h), -2 * cap / kSlip, 1e-6 * cap / kSlip);
}

TEST(MollifiedCoulombWall, ItKeepsNoHistoryAndTheCapIsMuTimesTheNormalLoad) {
  const ContactLaw law = design_wall();
  TangentialHistory h;
  h.xi[0] = 0.5;  // a stale history is dropped, not turned into a spring force
  double cap = 0;
  const double f = friction(law, 0.0, 1e-3, &cap, &h);
  EXPECT_EQ(f, 0.0);
  EXPECT_EQ(h.xi[0], 0.0);
  // The cohesive zone's cap at overlap delta: mu |F_ne + 2 F_po| = mu (F_Hertz + F_po).
  const double hertz = law.k_n * std::sqrt(kR * 1e-3) * 1e-3;
  const double pulloff = pulloff_force(law, kR);
  EXPECT_NEAR(cap, 0.8 * (hertz + pulloff), 1e-12 * cap);
}

TEST(MollifiedCoulombWall, TheImplicitFormIsTheLawOnTheStepVelocity) {
  WallContact w;
  w.enabled = true;
  w.law = design_wall();
  w.radius = kR;
  TangentialHistory h;
  const double cap = 0.01;
  for (double y : {0.0, 0.25, 0.75, 2.0}) {
    const double v[3] = {0.6 * y * kSlip, -0.8 * y * kSlip, 0};
    double f[3];
    wall_force_smoothed(w, kR - 1e-3, v, kMass, 0.05, true, cap, 1e-4, h, f);
    const double magnitude = y < 1 ? cap * y * (2 - y) : cap;
    EXPECT_NEAR(f[0], -0.6 * magnitude, 1e-12) << y;
    EXPECT_NEAR(f[1], 0.8 * magnitude, 1e-12) << y;
    EXPECT_EQ(h.xi[0], 0.0);
  }
}

TEST(MollifiedCoulombWall, ValidationNamesTheSlipVelocity) {
  MaterialParams p;
  p.youngs_modulus = 1.5e6;
  p.poisson_ratio = 0.44;
  p.cohesive_length = 0.01;
  p.friction = 1;
  const auto errors =
      validate_all(p, {NormalModel::kCohesiveZone, DampingModel::kMassVelocity, TangentialModel::kMollifiedCoulomb, false});
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("slip_velocity_m_per_s"), std::string::npos) << errors[0];
}

}  // namespace
}  // namespace metachron::contact

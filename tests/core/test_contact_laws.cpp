// Unit tests for the granular contact laws (core/contact/contact_law.h). Expected values are worked
// by hand from the laws of docs/contact.md (section numbers in the comments) and the decks'
// coefficients (docs/contact.md §9), never taken from the implementation.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "core/contact/contact_law.h"

namespace metachron::contact {
namespace {

constexpr double kPi = std::numbers::pi;
using V3 = std::array<double, 3>;

// The robot decks' pair and wall coefficients (docs/contact.md §9).
MaterialParams robot_pair_material() {
  MaterialParams p;
  p.youngs_modulus = 185;
  p.poisson_ratio = 0.49;
  p.cohesion = 0.01;
  p.normal_damping = 10;
  p.tangential_stiffness = 0;  // NULL
  p.tangential_damping_ratio = 1;
  p.friction = 1;
  return p;
}
MaterialParams robot_wall_material() {
  MaterialParams p = robot_pair_material();
  p.youngs_modulus = 1.5e6;
  p.poisson_ratio = 0.44;
  p.cohesion = 1.5;
  return p;
}
ContactModels robot_models() {
  return {NormalModel::kDmt, DampingModel::kMassVelocity, TangentialModel::kMindlinRescale, false};
}
ContactModels models_with(NormalModel normal, DampingModel damping, TangentialModel tangential) {
  return {normal, damping, tangential, false};
}

struct Result {
  V3 f{};
  ContactForceParts parts;
};
Result evaluate(const ContactLaw& law, double delta, double R, double m, V3 n, V3 v,
                TangentialHistory& h, bool setup = false, double dt = 1e-3) {
  Result r;
  contact_force(law, delta, R, m, n.data(), v.data(), dt, setup, h, r.f.data(), &r.parts);
  return r;
}
double xi_norm(const TangentialHistory& h) {
  return std::sqrt(h.xi[0] * h.xi[0] + h.xi[1] * h.xi[1] + h.xi[2] * h.xi[2]);
}
const V3 kUp{0, 0, 1};
const V3 kRest{0, 0, 0};

// ---- docs/contact.md §2.4: the coefficients of the reference parameters --------------------

TEST(ContactLawNumbers, PairCoefficientsMatchContactMd) {
  const auto law = make_pair_law(robot_models(), robot_pair_material(), robot_pair_material());
  EXPECT_NEAR(law.k_n, 162.302, 5e-4);
  EXPECT_NEAR(law.k_t, 164.452, 5e-4);
  EXPECT_NEAR(pulloff_force(law, 0.075), 9.42e-3, 5e-6);
  // One material with itself reproduces pair_coeff's (4/3) E/(2(1-nu^2)) and 2E/((2-nu)(1+nu)).
  EXPECT_NEAR(law.k_n, 2.0 / 3.0 * 185 / (1 - 0.49 * 0.49), 1e-12);
  EXPECT_NEAR(law.k_t, 2.0 * 185 / ((2 - 0.49) * (1 + 0.49)), 1e-12);
  EXPECT_EQ(law.eta_n0, 10);
  EXPECT_EQ(law.friction, 1);
}

TEST(ContactLawNumbers, WallLegacy23Jun2022) {
  const auto law = make_wall_law(robot_models(), robot_wall_material(), true);
  EXPECT_NEAR(law.k_n, 1.78571e6, 5);
  EXPECT_NEAR(law.k_t, 8.4240e5, 1);
  EXPECT_NEAR(pulloff_force(law, 0.15), 2.827, 5e-4);
}

TEST(ContactLawNumbers, WallInfiniteParticleLimit) {
  const auto law = make_wall_law(robot_models(), robot_wall_material(), false);
  EXPECT_NEAR(law.k_n, 1.24008e6, 5);
  EXPECT_NEAR(law.k_t, 1.33547e6, 5);
  EXPECT_NEAR(pulloff_force(law, 0.15), 2.827, 5e-4);
}

TEST(ContactLawNumbers, DifferentMaterialsMixHarmonicallyAndGeometrically) {
  MaterialParams a = robot_pair_material(), b = robot_pair_material();
  b.youngs_modulus = 61.67;
  b.cohesion = 0.04;
  b.friction = 0.25;
  const auto law = make_pair_law(robot_models(), a, b);
  const double one_minus_nu2 = 1 - 0.49 * 0.49;
  EXPECT_NEAR(law.k_n, 4.0 / 3.0 / (one_minus_nu2 / 185 + one_minus_nu2 / 61.67), 1e-12);
  EXPECT_NEAR(law.k_t, 8.0 / (2 * 1.51 * 1.49 / 185 + 2 * 1.51 * 1.49 / 61.67), 1e-12);
  EXPECT_NEAR(law.cohesion, 0.02, 1e-15);
  EXPECT_NEAR(law.friction, 0.5, 1e-15);
}

TEST(ContactLawNumbers, AdhesiveWallEquilibriumOverlap) {
  // Zero net normal force with only adhesion: k_n delta^1.5 R^0.5 = 4 pi gamma R -> ~2.6e-4 mm.
  const auto law = make_wall_law(robot_models(), robot_wall_material(), true);
  const double R = 0.15, m = 0.0062;
  auto normal_force = [&](double delta) {
    TangentialHistory h;
    return evaluate(law, delta, R, m, kUp, kRest, h).f[2];
  };
  double lo = 1e-6, hi = 1e-3;
  ASSERT_LT(normal_force(lo), 0);  // attracted
  ASSERT_GT(normal_force(hi), 0);  // repelled
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (normal_force(mid) < 0 ? lo : hi) = mid;
  }
  EXPECT_NEAR(lo, 2.6e-4, 0.05e-4);
  const double closed_form = std::pow(4 * kPi * 1.5 * R / (law.k_n * std::sqrt(R)), 2.0 / 3.0);
  EXPECT_NEAR(lo, closed_form, 1e-12);
}

// ---- normal models and damping (docs/contact.md §3) ----------------------------------------

TEST(ContactNormal, DmtForceAtAnOverlap) {
  const auto law = make_pair_law(robot_models(), robot_pair_material(), robot_pair_material());
  const double delta = 0.01, R = 0.075;
  TangentialHistory h;
  const auto r = evaluate(law, delta, R, 0.005, kUp, kRest, h);
  const double expected =
      2.0 / 3.0 * 185 / (1 - 0.49 * 0.49) * std::sqrt(R) * std::pow(delta, 1.5) - 4 * kPi * 0.01 * R;
  EXPECT_NEAR(expected, 0.035023, 1e-6);  // the hand value
  EXPECT_NEAR(r.parts.normal_elastic, expected, 1e-14);
  EXPECT_NEAR(r.f[2], expected, 1e-14);
  EXPECT_EQ(r.f[0], 0);
  EXPECT_EQ(r.f[1], 0);
  EXPECT_NEAR(r.parts.contact_radius, std::sqrt(R * delta), 1e-15);
}

TEST(ContactNormal, DmtAttractsAtSmallOverlap) {
  const auto law = make_pair_law(robot_models(), robot_pair_material(), robot_pair_material());
  TangentialHistory h;
  const auto r = evaluate(law, 1e-9, 0.075, 0.005, kUp, kRest, h);
  EXPECT_NEAR(r.f[2], -9.42478e-3, 1e-8);  // the full pull-off just inside the contact
}

TEST(ContactNormal, DampingOpposesNormalVelocity) {
  const auto law = make_pair_law(robot_models(), robot_pair_material(), robot_pair_material());
  const double m = 0.005;
  TangentialHistory h;
  // This body moves towards the other one: v_n < 0, damping pushes it back (+n).
  const auto approach = evaluate(law, 0.01, 0.075, m, kUp, {0, 0, -0.2}, h);
  EXPECT_NEAR(approach.parts.normal_damping, 10 * m * 0.2, 1e-15);  // mass_velocity: eta_n0 m_eff
  EXPECT_NEAR(approach.f[2], approach.parts.normal_elastic + 10 * m * 0.2, 1e-15);
  const auto recede = evaluate(law, 0.01, 0.075, m, kUp, {0, 0, 0.2}, h);
  EXPECT_NEAR(recede.parts.normal_damping, -10 * m * 0.2, 1e-15);
}

TEST(ContactNormal, DampingPrefactorsOfEachModel) {
  const double delta = 0.01, R = 0.075, m = 0.005, vn = -0.3;
  const double a = std::sqrt(R * delta);
  MaterialParams p = robot_pair_material();
  p.normal_damping = 0.5;  // eta_n0, or the restitution coefficient for tsuji
  auto damping_of = [&](DampingModel d) {
    const auto law = make_pair_law(
        models_with(NormalModel::kHertzMaterial, d, TangentialModel::kMindlin), p, p);
    TangentialHistory h;
    return std::pair{evaluate(law, delta, R, m, kUp, {0, 0, vn}, h).parts.normal_damping, law.k_n};
  };
  EXPECT_NEAR(damping_of(DampingModel::kVelocity).first, -0.5 * vn, 1e-15);
  EXPECT_NEAR(damping_of(DampingModel::kMassVelocity).first, -0.5 * m * vn, 1e-15);
  EXPECT_NEAR(damping_of(DampingModel::kViscoelastic).first, -0.5 * a * m * vn, 1e-15);
  // Tsuji: the restitution e = 0.5 goes through the polynomial fit, times sqrt(m_eff k_n a).
  const double e = 0.5;
  const double tsuji = 1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * std::pow(e, 3) +
                       27.467 * std::pow(e, 4) - 18.022 * std::pow(e, 5) + 4.8218 * std::pow(e, 6);
  const auto [f_tsuji, k_n] = damping_of(DampingModel::kTsuji);
  EXPECT_NEAR(f_tsuji, -tsuji * std::sqrt(m * k_n * a) * vn, 1e-13);
}

TEST(ContactNormal, HookeHertzAndHertzMaterial) {
  MaterialParams p = robot_pair_material();
  p.normal_stiffness = 300;
  p.tangential_stiffness = 40;
  const double delta = 0.02, R = 0.075;
  TangentialHistory h;
  const auto hooke = make_pair_law(
      models_with(NormalModel::kHooke, DampingModel::kVelocity, TangentialModel::kMindlin), p, p);
  EXPECT_NEAR(evaluate(hooke, delta, R, 1, kUp, kRest, h).f[2], 300 * delta, 1e-14);
  const auto hertz = make_pair_law(
      models_with(NormalModel::kHertz, DampingModel::kVelocity, TangentialModel::kMindlin), p, p);
  EXPECT_NEAR(evaluate(hertz, delta, R, 1, kUp, kRest, h).f[2],
              300 * std::sqrt(R * delta) * delta, 1e-14);
  const auto material = make_pair_law(
      models_with(NormalModel::kHertzMaterial, DampingModel::kVelocity, TangentialModel::kMindlin),
      p, p);
  const double e_eff = 185 / (2 * (1 - 0.49 * 0.49));  // no cohesion term without dmt/jkr
  EXPECT_NEAR(evaluate(material, delta, R, 1, kUp, kRest, h).f[2],
              4.0 / 3.0 * e_eff * std::sqrt(R) * std::pow(delta, 1.5), 1e-13);
}

TEST(ContactNormal, JkrContactRadiusAndForceFollowTheJkrRelations) {
  const auto law = make_pair_law(
      models_with(NormalModel::kJkr, DampingModel::kMassVelocity, TangentialModel::kMindlin),
      robot_pair_material(), robot_pair_material());
  const double R = 0.075, gamma = 0.01;
  const double E = 185 / (2 * (1 - 0.49 * 0.49));  // E_eff
  for (double delta : {0.02, 0.005, 1e-4}) {
    SCOPED_TRACE(delta);
    TangentialHistory h;
    const auto r = evaluate(law, delta, R, 0.005, kUp, kRest, h);
    const double a = r.parts.contact_radius;
    // delta = a^2/R - 2 sqrt(pi gamma a/E) and F = 4 E a^3/(3R) - 4 sqrt(pi gamma E a^3).
    EXPECT_NEAR(a * a / R - 2 * std::sqrt(kPi * gamma * a / E), delta, 1e-12);
    EXPECT_NEAR(r.parts.normal_elastic,
                4 * E * a * a * a / (3 * R) - 4 * std::sqrt(kPi * gamma * E * a * a * a), 1e-12);
    EXPECT_GT(a, std::sqrt(R * delta));  // adhesion widens the contact beyond Hertz
  }
}

TEST(ContactNormal, JkrStaysAttachedToThePullOffOverlap) {
  const auto law = make_pair_law(
      models_with(NormalModel::kJkr, DampingModel::kMassVelocity, TangentialModel::kMindlin),
      robot_pair_material(), robot_pair_material());
  const double R = 0.075, gamma = 0.01;
  const double E = 185 / (2 * (1 - 0.49 * 0.49));
  const double d_pull = jkr_pulloff_overlap(law, R);
  ASSERT_LT(d_pull, 0);
  EXPECT_TRUE(in_contact(law, 0.5 * d_pull, R, /*was_touching=*/true));
  EXPECT_FALSE(in_contact(law, 0.5 * d_pull, R, /*was_touching=*/false));
  EXPECT_FALSE(in_contact(law, 1.01 * d_pull, R, true));
  EXPECT_TRUE(in_contact(law, 1e-9, R, false));
  // At the pull-off overlap the force is the JKR pull-off force -3 pi gamma R.
  TangentialHistory h;
  const auto r = evaluate(law, d_pull, R, 0.005, kUp, kRest, h);
  EXPECT_NEAR(r.parts.contact_radius, std::cbrt(9 * kPi * gamma * R * R / (4 * E)), 1e-9);
  EXPECT_NEAR(r.parts.normal_elastic, -3 * kPi * gamma * R, 1e-9);
  EXPECT_NEAR(pulloff_force(law, R), 3 * kPi * gamma * R, 1e-15);
}

TEST(ContactNormal, TouchTestIsStrictForPairsInclusiveForWalls) {
  const auto pair = make_pair_law(robot_models(), robot_pair_material(), robot_pair_material());
  const auto wall = make_wall_law(robot_models(), robot_wall_material(), true);
  EXPECT_FALSE(in_contact(pair, 0.0, 0.075, false));
  EXPECT_TRUE(in_contact(wall, 0.0, 0.15, false));
  EXPECT_FALSE(in_contact(wall, -1e-12, 0.15, true));
}

TEST(ContactNormal, LimitDampingClampsAttraction) {
  MaterialParams p = robot_pair_material();
  ContactModels models =
      models_with(NormalModel::kHertzMaterial, DampingModel::kMassVelocity, TangentialModel::kMindlin);
  models.limit_damping = true;
  const auto law = make_pair_law(models, p, p);
  TangentialHistory h;
  const auto r = evaluate(law, 1e-4, 0.075, 0.005, kUp, {0, 0, 10.0}, h);  // fast separation
  EXPECT_LT(r.parts.normal_elastic + r.parts.normal_damping, 0);
  EXPECT_EQ(r.parts.normal_total, 0);
  EXPECT_EQ(r.f[2], 0);
}

// ---- tangential models (docs/contact.md §4) ------------------------------------------------

struct PairContact {
  ContactLaw law;
  double delta = 0.01, R = 0.075, m = 0.005;
  double a() const { return std::sqrt(R * delta); }
  double f_n0() const {  // DMT: |F_ne + 2 F_pulloff|
    const double f_ne = law.k_n * a() * delta - 4 * kPi * law.cohesion * R;
    return std::fabs(f_ne + 8 * kPi * law.cohesion * R);
  }
};
PairContact pair_contact(TangentialModel t) {
  return {make_pair_law(models_with(NormalModel::kDmt, DampingModel::kMassVelocity, t),
                        robot_pair_material(), robot_pair_material())};
}

TEST(ContactTangential, StickForceIsMinusStiffnessTimesDisplacement) {
  auto c = pair_contact(TangentialModel::kMindlin);
  const double k_T = c.law.k_t * c.a();
  TangentialHistory h;
  h.xi[0] = 1e-5;
  const auto r = evaluate(c.law, c.delta, c.R, c.m, kUp, kRest, h);
  EXPECT_FALSE(r.parts.slipped);
  EXPECT_NEAR(r.parts.critical_force, c.f_n0(), 1e-15);  // mu = 1
  EXPECT_LT(std::fabs(r.f[0]), c.f_n0());
  EXPECT_NEAR(r.f[0], -k_T * 1e-5, 1e-18);
  EXPECT_EQ(r.f[1], 0);
  EXPECT_EQ(h.xi[0], 1e-5);  // no velocity, no change

  // Moving tangentially: xi += v_t dt each step; damping gamma_t = x_gamma_t eta_n0 m_eff.
  const double v = 1e-3, dt = 1e-3;
  Result last;
  for (int i = 0; i < 10; ++i) last = evaluate(c.law, c.delta, c.R, c.m, kUp, {v, 0, 0}, h, false, dt);
  EXPECT_NEAR(h.xi[0], 1e-5 + 10 * v * dt, 1e-18);
  EXPECT_NEAR(last.f[0], -k_T * h.xi[0] - 1.0 * 10 * c.m * v, 1e-16);
  EXPECT_FALSE(last.parts.slipped);
}

TEST(ContactTangential, SlipCapsAtMuFn0AndResetsHistoryConsistently) {
  for (auto t : {TangentialModel::kMindlin, TangentialModel::kMindlinRescale,
                 TangentialModel::kLinearHistory}) {
    SCOPED_TRACE(static_cast<int>(t));
    auto c = pair_contact(t);
    if (t == TangentialModel::kLinearHistory) {
      MaterialParams p = robot_pair_material();
      p.tangential_stiffness = 5.0;
      c.law = make_pair_law(models_with(NormalModel::kDmt, DampingModel::kMassVelocity, t), p, p);
    }
    TangentialHistory h;
    h.xi[0] = 0.1;
    const auto slip = evaluate(c.law, c.delta, c.R, c.m, kUp, kRest, h);
    EXPECT_TRUE(slip.parts.slipped);
    EXPECT_NEAR(std::hypot(slip.f[0], slip.f[1]), c.f_n0(), 1e-15);
    EXPECT_NEAR(slip.f[0], -c.f_n0(), 1e-15);  // opposes the displacement
    // Re-evaluating the reset history without motion gives exactly the capped force.
    const auto again = evaluate(c.law, c.delta, c.R, c.m, kUp, kRest, h);
    EXPECT_NEAR(again.f[0], slip.f[0], 1e-15);

    // With a tangential velocity the reset includes the viscous part: the same velocity on a
    // step that does not advance the history reproduces the capped force.
    TangentialHistory hv;
    hv.xi[0] = 0.1;
    const V3 v{0, 0.5, 0};
    const auto slip_v = evaluate(c.law, c.delta, c.R, c.m, kUp, v, hv);
    ASSERT_TRUE(slip_v.parts.slipped);
    const auto again_v = evaluate(c.law, c.delta, c.R, c.m, kUp, v, hv, /*setup=*/true);
    EXPECT_NEAR(again_v.f[0], slip_v.f[0], 1e-14);
    EXPECT_NEAR(again_v.f[1], slip_v.f[1], 1e-14);
    EXPECT_NEAR(std::hypot(slip_v.f[0], slip_v.f[1]), c.f_n0(), 1e-14);
  }
}

TEST(ContactTangential, NoHistoryOverTheCapGivesNoFriction) {
  // LAMMPS: |xi| == 0 and |F_t| > F_scrit -> F_t = 0 (a setup step keeps a fresh history at 0).
  auto c = pair_contact(TangentialModel::kMindlin);
  TangentialHistory h;
  const auto r = evaluate(c.law, c.delta, c.R, c.m, kUp, {100, 0, 0}, h, /*setup=*/true);
  EXPECT_TRUE(r.parts.slipped);
  EXPECT_EQ(r.f[0], 0);
  EXPECT_EQ(r.f[1], 0);
}

TEST(ContactTangential, MindlinRescaleShrinksHistoryOnUnloading) {
  auto c = pair_contact(TangentialModel::kMindlinRescale);
  TangentialHistory h;
  h.xi[0] = 1e-5;
  const double a1 = std::sqrt(c.R * 0.01), a2 = std::sqrt(c.R * 0.0025);
  evaluate(c.law, 0.01, c.R, c.m, kUp, kRest, h);
  EXPECT_EQ(h.a_prev, a1);
  const auto unloaded = evaluate(c.law, 0.0025, c.R, c.m, kUp, kRest, h);
  EXPECT_NEAR(h.xi[0], 1e-5 * a2 / a1, 1e-20);
  EXPECT_EQ(h.a_prev, a2);
  // F_t = -k_t a xi: a quarter of the loaded value when a halves (the a^2 law of the docs).
  EXPECT_NEAR(unloaded.f[0], -c.law.k_t * a1 * 1e-5 / 4, 1e-18);
  // Reloading does not scale back up.
  evaluate(c.law, 0.01, c.R, c.m, kUp, kRest, h);
  EXPECT_NEAR(h.xi[0], 1e-5 * a2 / a1, 1e-20);
  EXPECT_EQ(h.a_prev, a1);
}

TEST(ContactTangential, MindlinRescaleShrinksOnSetupStepsWithoutStoringRadius) {
  auto c = pair_contact(TangentialModel::kMindlinRescale);
  TangentialHistory h;
  h.xi[0] = 1e-5;
  const double a1 = std::sqrt(c.R * 0.01), a2 = std::sqrt(c.R * 0.0025);
  evaluate(c.law, 0.01, c.R, c.m, kUp, kRest, h);
  evaluate(c.law, 0.0025, c.R, c.m, kUp, {1e-2, 0, 0}, h, /*setup=*/true);
  EXPECT_NEAR(h.xi[0], 1e-5 * a2 / a1, 1e-20);  // shrunk, but v_t not integrated
  EXPECT_EQ(h.a_prev, a1);                        // a_prev kept
}

TEST(ContactTangential, FrameRotationKeepsMagnitudeInNewTangentPlane) {
  for (auto t : {TangentialModel::kMindlinRescale, TangentialModel::kMindlinRescaleForce}) {
    SCOPED_TRACE(static_cast<int>(t));
    auto c = pair_contact(t);
    TangentialHistory h;
    h.xi[0] = 3e-6;
    h.xi[1] = -4e-6;
    const double before = xi_norm(h);
    const double th = 0.1;
    const V3 tilted{std::sin(th), 0, std::cos(th)};
    // On a setup step nothing rotates.
    evaluate(c.law, c.delta, c.R, c.m, tilted, kRest, h, /*setup=*/true);
    EXPECT_EQ(h.xi[0], 3e-6);
    EXPECT_EQ(h.xi[2], 0);
    evaluate(c.law, c.delta, c.R, c.m, tilted, kRest, h);
    EXPECT_NEAR(xi_norm(h), before, 1e-20);
    EXPECT_NEAR(h.xi[0] * tilted[0] + h.xi[1] * tilted[1] + h.xi[2] * tilted[2], 0, 1e-21);
  }
}

TEST(ContactTangential, SetupStepDoesNotAdvanceHistory) {
  auto c = pair_contact(TangentialModel::kMindlinRescale);
  TangentialHistory h;
  const double v = 1e-2, dt = 1e-3;
  evaluate(c.law, c.delta, c.R, c.m, kUp, {v, 0, 0}, h, /*setup=*/true, dt);
  EXPECT_EQ(h.xi[0], 0);
  EXPECT_EQ(h.a_prev, 0);
  evaluate(c.law, c.delta, c.R, c.m, kUp, {v, 0, 0}, h, false, dt);
  EXPECT_NEAR(h.xi[0], v * dt, 1e-20);
  EXPECT_EQ(h.a_prev, c.a());
}

TEST(ContactTangential, ForceVariantsAccumulateForce) {
  auto c = pair_contact(TangentialModel::kMindlinForce);
  const double k_T = c.law.k_t * c.a(), gamma_t = 10 * c.m, v = 1e-3, dt = 1e-3;
  TangentialHistory h;
  const auto r1 = evaluate(c.law, c.delta, c.R, c.m, kUp, {v, 0, 0}, h, false, dt);
  EXPECT_NEAR(h.xi[0], -k_T * v * dt, 1e-20);  // xi is the elastic force
  EXPECT_NEAR(r1.f[0], -k_T * v * dt - gamma_t * v, 1e-18);
  // Stiffening the contact at fixed xi does not change the stored force (unlike mindlin).
  const auto r2 = evaluate(c.law, 4 * c.delta, c.R, c.m, kUp, kRest, h, false, dt);
  EXPECT_NEAR(r2.f[0], -k_T * v * dt, 1e-20);
}

TEST(ContactTangential, LinearNoHistoryIsViscousAndCapped) {
  auto c = pair_contact(TangentialModel::kLinearNoHistory);
  TangentialHistory h;
  const double gamma_t = 10 * c.m;
  const auto slow = evaluate(c.law, c.delta, c.R, c.m, kUp, {0, 0.01, 0}, h);
  EXPECT_NEAR(slow.f[1], -gamma_t * 0.01, 1e-18);
  EXPECT_FALSE(slow.parts.slipped);
  const auto fast = evaluate(c.law, c.delta, c.R, c.m, kUp, {3, 4, 0}, h);
  EXPECT_TRUE(fast.parts.slipped);
  EXPECT_NEAR(fast.f[0], -c.f_n0() * 0.6, 1e-15);
  EXPECT_NEAR(fast.f[1], -c.f_n0() * 0.8, 1e-15);
  EXPECT_EQ(xi_norm(h), 0);
}

TEST(ContactTangential, LinearHistoryStiffnessDoesNotScaleWithContactRadius) {
  MaterialParams p = robot_pair_material();
  p.tangential_stiffness = 50;
  const auto law = make_pair_law(
      models_with(NormalModel::kDmt, DampingModel::kMassVelocity, TangentialModel::kLinearHistory),
      p, p);
  for (double delta : {0.002, 0.02}) {
    TangentialHistory h;
    h.xi[1] = 1e-5;
    EXPECT_NEAR(evaluate(law, delta, 0.075, 0.005, kUp, kRest, h).f[1], -50 * 1e-5, 1e-18);
  }
}

// ---- classic gran/hooke/history (docs/contact.md §5) ----------------------------------------

HookeHistoryParams metachronal_hooke() {
  HookeHistoryParams p;  // pair_style gran/hooke/history 8000 8000 0.0 30.0 1 1
  p.kn = 8000;
  p.kt = 8000;
  p.gamma_n = 0;
  p.gamma_t = 30;
  p.xmu = 1;
  p.dampflag = true;
  return p;
}

TEST(ContactHookeHistory, NormalAndTangentialForces) {
  auto p = metachronal_hooke();
  p.gamma_n = 5;
  const auto law = make_hooke_history_law(p);
  const double delta = 1e-3, m = 0.0055, dt = 5e-4;
  TangentialHistory h;
  h.xi[0] = 1e-4;
  const V3 v{0.02, 0, -0.1};
  const auto r = evaluate(law, delta, 0.15, m, kUp, v, h, false, dt);
  EXPECT_NEAR(r.parts.normal_elastic, 8000 * delta, 1e-12);
  EXPECT_NEAR(r.f[2], 8000 * delta + m * 5 * 0.1, 1e-12);
  EXPECT_NEAR(h.xi[0], 1e-4 + 0.02 * dt, 1e-18);
  EXPECT_NEAR(r.f[0], -(8000 * h.xi[0] + m * 30 * 0.02), 1e-12);
  EXPECT_FALSE(r.parts.slipped);
}

TEST(ContactHookeHistory, HistoryIsProjectedWithoutRestoringMagnitude) {
  const auto law = make_hooke_history_law(metachronal_hooke());
  TangentialHistory h;
  h.xi[0] = 1e-4;
  h.xi[2] = 1e-4;  // out of the tangent plane
  // A setup step neither increments nor projects: the normal part acts as LAMMPS has it.
  const auto setup = evaluate(law, 1e-3, 0.15, 0.0055, kUp, kRest, h, true);
  EXPECT_EQ(h.xi[2], 1e-4);
  EXPECT_NEAR(setup.parts.tangential[2], -8000 * 1e-4, 1e-12);
  evaluate(law, 1e-3, 0.15, 0.0055, kUp, kRest, h);
  EXPECT_EQ(h.xi[0], 1e-4);  // pair_granular would have rescaled this to |xi| = 1.414e-4
  EXPECT_EQ(h.xi[2], 0);
}

TEST(ContactHookeHistory, SlipResetReproducesTheCappedForce) {
  const auto law = make_hooke_history_law(metachronal_hooke());
  const double delta = 1e-3, m = 0.0055;
  TangentialHistory h;
  h.xi[0] = 1e-2;
  const V3 v{0, 0.1, 0};
  const auto slip = evaluate(law, delta, 0.15, m, kUp, v, h);
  EXPECT_TRUE(slip.parts.slipped);
  EXPECT_NEAR(std::hypot(slip.f[0], slip.f[1]), 8000 * delta, 1e-12);  // xmu |F_n|
  const auto again = evaluate(law, delta, 0.15, m, kUp, v, h, /*setup=*/true);
  EXPECT_NEAR(again.f[0], slip.f[0], 1e-12);
  EXPECT_NEAR(again.f[1], slip.f[1], 1e-12);
}

TEST(ContactHookeHistory, NullDefaultsAndDampflag) {
  HookeHistoryParams p;
  p.kn = 7000;
  p.gamma_n = 4;
  p.xmu = 0.5;
  auto law = make_hooke_history_law(p);
  EXPECT_NEAR(law.k_t, 2000, 1e-12);
  EXPECT_EQ(law.hooke_gamma_t, 2);
  p.dampflag = false;
  EXPECT_EQ(make_hooke_history_law(p).hooke_gamma_t, 0);
}

// ---- one node on a rigid floor (explicit integration, LAMMPS velocity Verlet) ---------------

struct FloorRun {
  double x = 0, vx = 0;           // tangential position/velocity at the end
  double max_work = 0;            // max over time of the cumulative contact work
  double work = 0;                // cumulative contact work at the end
  ContactForceParts last;
};

// A node of mass m and radius R pressed onto the floor z = 0 by a constant load F_N and pulled
// along x by drag(t). The contact work is integrated with the trapezoid rule on the positions.
template <class Drag>
FloorRun run_floor(const ContactLaw& law, double F_N, Drag drag, int steps, double dt) {
  const double m = 0.01, R = 0.15;
  // Start at the loaded equilibrium overlap: F_ne(delta) = F_N.
  double delta_eq;
  if (law.classic_hooke_history || law.models.normal == NormalModel::kHooke)
    delta_eq = F_N / law.k_n;
  else
    delta_eq = std::pow((F_N + pulloff_force(law, R)) / (law.k_n * std::sqrt(R)), 2.0 / 3.0);
  V3 x{0, 0, R - delta_eq}, v{0, 0, 0};
  TangentialHistory h;
  auto contact = [&](bool setup, ContactForceParts& parts) {
    V3 f{};
    const double delta = R - x[2];
    if (!in_contact(law, delta, R, true)) {
      h = {};
      return f;
    }
    contact_force(law, delta, R, m, kUp.data(), v.data(), dt, setup, h, f.data(), &parts);
    return f;
  };
  FloorRun run;
  V3 fc = contact(true, run.last);  // the setup step of the run
  for (int step = 1; step <= steps; ++step) {
    const double t = step * dt;
    const V3 fext_old{drag((step - 1) * dt), 0, -F_N};
    for (int k = 0; k < 3; ++k) v[k] += 0.5 * dt * (fc[k] + fext_old[k]) / m;
    const V3 x_old = x;
    for (int k = 0; k < 3; ++k) x[k] += dt * v[k];
    const V3 fc_new = contact(false, run.last);  // uses the half-step velocity, like LAMMPS
    const V3 fext{drag(t), 0, -F_N};
    for (int k = 0; k < 3; ++k) {
      run.work += 0.5 * (fc[k] + fc_new[k]) * (x[k] - x_old[k]);
      v[k] += 0.5 * dt * (fc_new[k] + fext[k]) / m;
    }
    fc = fc_new;
    run.max_work = std::max(run.max_work, run.work);
  }
  run.x = x[0];
  run.vx = v[0];
  return run;
}

// A soft, well-damped floor so that a few thousand steps settle (omega ~ 50/ms, zeta ~ 0.5).
MaterialParams soft_floor() {
  MaterialParams p;
  p.youngs_modulus = 1000;
  p.poisson_ratio = 0.3;
  p.cohesion = 0.01;
  p.normal_damping = 50;
  p.tangential_damping_ratio = 1;
  p.friction = 0.5;
  p.tangential_stiffness = 0;
  return p;
}

TEST(ContactFloor, SticksBelowAndSlidesAboveTheCoulombLimit) {
  const auto law = make_wall_law(robot_models(), soft_floor(), false);
  const double F_N = 0.05, R = 0.15, dt = 1e-3;
  const double cap = 0.5 * (F_N + 2 * pulloff_force(law, R));  // mu |F_ne + 2 F_pulloff|
  auto ramp = [](double level) {
    return [level](double t) { return level * std::min(1.0, t / 0.2); };
  };

  const auto stick = run_floor(law, F_N, ramp(0.8 * cap), 3000, dt);
  EXPECT_FALSE(stick.last.slipped);
  EXPECT_NEAR(stick.vx, 0, 1e-9);
  EXPECT_NEAR(stick.last.tangential[0], -0.8 * cap, 1e-9);       // friction balances the drag
  const double k_T = law.k_t * stick.last.contact_radius;  // mindlin: k_t a
  EXPECT_NEAR(stick.x, 0.8 * cap / k_T, 1e-6 * stick.x);           // elastic, no sliding

  const auto slide = run_floor(law, F_N, ramp(1.2 * cap), 3000, dt);
  EXPECT_TRUE(slide.last.slipped);
  EXPECT_NEAR(slide.last.critical_force, cap, 1e-6 * cap);
  EXPECT_NEAR(std::hypot(slide.last.tangential[0], slide.last.tangential[1]),
              slide.last.critical_force, 1e-12);
  EXPECT_GT(slide.vx, 0.5);  // accelerating at (1.2 - 1) cap / m ~ 0.9 mm/ms^2
  EXPECT_GT(slide.x, 1.0);
}

TEST(ContactFloor, ContactWorkIsNeverPositiveOverDragCycles) {
  const double F_N = 0.05, R = 0.15, dt = 1e-3, period = 1.0;
  std::vector<std::pair<const char*, ContactLaw>> laws;
  auto models = robot_models();
  for (auto t : {TangentialModel::kMindlinRescale, TangentialModel::kMindlinRescaleForce,
                 TangentialModel::kMindlin, TangentialModel::kMindlinForce,
                 TangentialModel::kLinearNoHistory}) {
    models.tangential = t;
    laws.emplace_back("granular", make_wall_law(models, soft_floor(), false));
  }
  MaterialParams lin = soft_floor();
  lin.tangential_stiffness = 20;
  models.tangential = TangentialModel::kLinearHistory;
  laws.emplace_back("linear_history", make_wall_law(models, lin, true));
  HookeHistoryParams hooke;
  hooke.kn = 30;
  hooke.kt = 20;
  hooke.gamma_n = 50;
  hooke.gamma_t = 50;
  hooke.xmu = 0.5;
  laws.emplace_back("hooke/history", make_hooke_history_law(hooke));

  for (const auto& [name, law] : laws) {
    SCOPED_TRACE(std::string(name) + " tangential " +
                 std::to_string(static_cast<int>(law.models.tangential)));
    const double cap = 0.5 * (F_N + 2 * pulloff_force(law, R));
    for (double amplitude : {0.7 * cap, 1.5 * cap}) {  // sticking cycles, stick-slip cycles
      auto drag = [&](double t) { return amplitude * std::sin(2 * kPi * t / period); };
      const auto run = run_floor(law, F_N, drag, 3000, dt);  // three cycles
      // W(t) = -(stored elastic energy) - (dissipated energy) <= 0 at every instant.
      EXPECT_LE(run.max_work, 1e-12);
      EXPECT_LT(run.work, 0);
      if (amplitude > cap) {
        EXPECT_LT(run.work, -0.1 * cap * 0.1);  // slipping dissipates visibly
      }
    }
  }
}

// ---- validation --------------------------------------------------------------------------------

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

TEST(ContactValidation, ReferenceParametersAreValid) {
  const auto m = robot_models();
  EXPECT_EQ(validate(robot_pair_material(), m.normal, m.damping, m.tangential), "");
  EXPECT_EQ(validate(robot_wall_material(), m.normal, m.damping, m.tangential), "");
  EXPECT_TRUE(validate_all(metachronal_hooke()).empty());
}

TEST(ContactValidation, EachBadParameterIsNamedWithItsRange) {
  const auto dmt = NormalModel::kDmt;
  const auto mv = DampingModel::kMassVelocity;
  const auto mr = TangentialModel::kMindlinRescale;
  auto with = [](auto change) {
    MaterialParams p = robot_pair_material();
    change(p);
    return p;
  };
  EXPECT_EQ(validate(with([](auto& p) { p.poisson_ratio = 0.6; }), dmt, mv, mr),
            "poisson_ratio: 0.6 not in (-1, 0.5)");
  EXPECT_EQ(validate(with([](auto& p) { p.poisson_ratio = 0.5; }), dmt, mv, mr),
            "poisson_ratio: 0.5 not in (-1, 0.5)");
  EXPECT_EQ(validate(with([](auto& p) { p.poisson_ratio = -1; }), dmt, mv, mr),
            "poisson_ratio: -1 not in (-1, 0.5)");
  EXPECT_EQ(validate(with([](auto& p) { p.youngs_modulus = -185; }), dmt, mv, mr),
            "youngs_modulus_pa: -185000 not in (0, inf) for normal_model dmt");
  EXPECT_TRUE(starts_with(validate(with([](auto& p) { p.youngs_modulus = NAN; }), dmt, mv, mr),
                          "youngs_modulus_pa: nan not in (0, inf)"));
  EXPECT_EQ(validate(with([](auto& p) { p.friction = -0.1; }), dmt, mv, mr),
            "friction_coefficient: -0.1 not in [0, inf)");
  EXPECT_EQ(validate(with([](auto& p) { p.cohesion = -1; }), dmt, mv, mr),
            "cohesion_j_per_m2: -1 not in [0, inf)");
  EXPECT_EQ(validate(with([](auto& p) { p.cohesion = 0; }), NormalModel::kJkr, mv, mr),
            "cohesion_j_per_m2: 0 not in (0, inf) for normal_model jkr");
  EXPECT_EQ(validate(with([](auto& p) { p.normal_damping = -2; }), dmt, mv, mr),
            "normal_damping: -2 not in [0, inf)");
  EXPECT_EQ(validate(with([](auto& p) { p.tangential_damping_ratio = -1; }), dmt, mv, mr),
            "tangential_damping_ratio: -1 not in [0, inf)");
  EXPECT_EQ(validate(with([](auto& p) { p.tangential_stiffness = -3; }), dmt, mv, mr),
            "tangential_stiffness: -3 not in (0, inf) (or 0 for the derived value)");

  // Tsuji takes a coefficient of restitution.
  EXPECT_EQ(validate(with([](auto& p) { p.normal_damping = 1.0; }), dmt, DampingModel::kTsuji, mr),
            "");
  EXPECT_EQ(validate(with([](auto& p) { p.normal_damping = 0; }), dmt, DampingModel::kTsuji, mr),
            "normal_damping: 0 not in (0, 1] (coefficient of restitution for damping_model tsuji)");
  EXPECT_TRUE(starts_with(
      validate(with([](auto& p) { p.normal_damping = 1.2; }), dmt, DampingModel::kTsuji, mr),
      "normal_damping: 1.2 not in (0, 1]"));
}

TEST(ContactValidation, ModelCombinations) {
  MaterialParams p = robot_pair_material();  // tangential_stiffness 0 = NULL
  const auto mv = DampingModel::kMassVelocity;
  // NULL Mindlin stiffness needs material properties (LAMMPS rejects it with hooke/hertz).
  p.normal_stiffness = 100;
  for (auto normal : {NormalModel::kHooke, NormalModel::kHertz}) {
    EXPECT_TRUE(starts_with(validate(p, normal, mv, TangentialModel::kMindlin),
                            "tangential_stiffness: 0 (derived) needs a normal_model with material"));
  }
  EXPECT_EQ(validate(p, NormalModel::kHertzMaterial, mv, TangentialModel::kMindlinForce), "");
  EXPECT_EQ(validate(p, NormalModel::kJkr, mv, TangentialModel::kMindlinRescaleForce), "");
  p.tangential_stiffness = 30;
  EXPECT_EQ(validate(p, NormalModel::kHooke, mv, TangentialModel::kMindlin), "");
  // linear_history has no derived stiffness.
  p.tangential_stiffness = 0;
  EXPECT_EQ(validate(p, NormalModel::kDmt, mv, TangentialModel::kLinearHistory),
            "tangential_stiffness: 0 not in (0, inf) for tangential_model linear_history (it has "
            "no derived value)");
  EXPECT_EQ(validate(p, NormalModel::kDmt, mv, TangentialModel::kLinearNoHistory), "");
  // Hooke/Hertz take k_n directly.
  p.normal_stiffness = 0;
  EXPECT_EQ(validate(p, NormalModel::kHooke, mv, TangentialModel::kLinearNoHistory),
            "normal_stiffness: 0 not in (0, inf) (normal_model hooke takes k_n directly)");
  // limit_damping is rejected for the adhesive models.
  p = robot_pair_material();
  EXPECT_EQ(validate(p, NormalModel::kDmt, mv, TangentialModel::kMindlin, true),
            "limit_damping: not allowed with normal_model dmt (an adhesive model needs attractive "
            "normal forces)");
  EXPECT_TRUE(starts_with(validate(p, NormalModel::kJkr, mv, TangentialModel::kMindlin, true),
                          "limit_damping: not allowed with normal_model jkr"));
  EXPECT_EQ(validate(p, NormalModel::kHertzMaterial, mv, TangentialModel::kMindlin, true), "");
  // Out-of-range enums (e.g. from a wire value).
  EXPECT_TRUE(starts_with(validate(p, static_cast<NormalModel>(9), mv, TangentialModel::kMindlin),
                          "normal_model: 9 is not one of hooke"));
  EXPECT_TRUE(starts_with(
      validate(p, NormalModel::kDmt, static_cast<DampingModel>(-1), TangentialModel::kMindlin),
      "damping_model: -1 is not one of"));
  EXPECT_TRUE(starts_with(
      validate(p, NormalModel::kDmt, mv, static_cast<TangentialModel>(9)),
      "tangential_model: 9 is not one of"));
}

TEST(ContactValidation, AllProblemsAreReported) {
  MaterialParams p = robot_pair_material();
  p.poisson_ratio = 0.7;
  p.friction = -1;
  p.cohesion = -1;
  const auto errors = validate_all(p, robot_models());
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_TRUE(starts_with(errors[0], "poisson_ratio:"));
  EXPECT_TRUE(starts_with(errors[1], "cohesion_j_per_m2:"));
  EXPECT_TRUE(starts_with(errors[2], "friction_coefficient:"));
}

TEST(ContactValidation, HookeHistoryParameters) {
  auto p = metachronal_hooke();
  p.kn = 0;
  p.xmu = 20000;
  p.gamma_t = -1;
  const auto errors = validate_all(p);
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors[0], "normal_stiffness: 0 not in (0, inf)");
  EXPECT_EQ(errors[1], "tangential_damping: -1 not in [0, inf)");
  EXPECT_EQ(errors[2], "friction_coefficient: 20000 not in [0, 10000]");
}

}  // namespace
}  // namespace metachron::contact

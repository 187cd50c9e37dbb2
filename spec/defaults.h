#pragma once
// Values a spec gets when it leaves a field unset: the paper's / reference decks'
// (docs/model.md §1.2).
// SI units, like the spec.
namespace metachron::spec::defaults {

inline constexpr double kCiliaShearModulusPa = 62.08e3;
inline constexpr double kCiliaLameLambdaPa = 3.042e6;        // lambda = 49 mu (nu = 0.49)
inline constexpr double kCiliaDensityKgM3 = 3000;            // the crawling robot's cilia
inline constexpr double kSubstrateShearModulusPa = kCiliaShearModulusPa / 3;
inline constexpr double kSubstrateLameLambdaPa = kCiliaLameLambdaPa / 3;
inline constexpr double kSubstrateDensityKgM3 = 1070;
inline constexpr double kGravityMS2 = -9.8;                  // z-component: pulls towards -z
inline constexpr double kNodeDiameterM = 0.3e-3;             // contact sphere per node
inline constexpr int kExcludedBondHops = 2;                  // LAMMPS special_bonds 0 0 1
inline constexpr bool kUseFileCoefficients = true;

// Node and element-centroid selections are inclusive with this tolerance, so that zero-thickness
// boxes select the planes the decks select by exact equality (y == 2, z == 4.8). The core's
// compile() applies the same tolerance to Scene::constraints.
inline constexpr double kSelectToleranceM = 1e-9;

}  // namespace metachron::spec::defaults

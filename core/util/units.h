#pragma once
// The core works in the reference's LAMMPS "lj" units: mass 1 mg, length 1 mm, time 1 ms
// (force 1 mN, stress 1 kPa, density 1 g/cm^3, acceleration 1e3 m/s^2, stiffness 1 N/m).
// The API speaks SI; these factors convert at the boundary (spec/ on the way in;
// core/observe/ and wire/wire.cpp on the way out), nowhere else.
namespace metachron::units {

inline constexpr double kLengthPerM = 1e3;        // m -> mm
inline constexpr double kTimePerS = 1e3;          // s -> ms
inline constexpr double kMassPerKg = 1e6;         // kg -> mg
inline constexpr double kStressPerPa = 1e-3;      // Pa -> kPa
inline constexpr double kForcePerN = 1e3;         // N -> mN
inline constexpr double kDensityPerKgM3 = 1e-3;   // kg/m^3 -> g/cm^3
inline constexpr double kAccelPerMS2 = 1e-3;      // m/s^2 -> mm/ms^2
inline constexpr double kEnergyPerAreaPerJM2 = 1.0;  // J/m^2 -> (mN mm)/mm^2 = N/m
inline constexpr double kRatePerHz = 1e-3;        // 1/s -> 1/ms
inline constexpr double kEnergyPerJ = 1e6;        // J -> mN*mm = 1e-6 J

// Core -> SI, for what results report. Lengths, times and forces scale by the same 1e-3 (mm, ms,
// mN against m, s, N); the names say which one is meant.
inline constexpr double kMPerLength = 1 / kLengthPerM;  // mm -> m
inline constexpr double kSPerTime = 1 / kTimePerS;      // ms -> s
inline constexpr double kNPerForce = 1 / kForcePerN;    // mN -> N

}  // namespace metachron::units

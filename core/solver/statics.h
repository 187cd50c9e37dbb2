#pragma once
// Linear statics about the reference state: K u = f for the free degrees of freedom, with K the
// exact tangent stiffness of springs + volume term at the reference (sparse LDL^T). Clamped
// and axis-locked components are held at zero. For checks against beam theory and T16.
#include <vector>

#include "core/model/model.h"

namespace metachron {

struct StaticsResult {
  std::vector<double> displacement;  // 3N, mm
  double relative_residual = 0;
};

// Throws SimulationError when the stiffness is singular or the relative residual of the direct
// solve is above `tolerance` (at least 1e-8).
StaticsResult solve_linear_statics(const Model& model, const std::vector<double>& load, double tolerance = 1e-10);

}  // namespace metachron

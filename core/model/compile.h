#pragma once
// Scene -> Model, once per job. Throws ModelError (core/util/errors.h) with a readable reason when the
// scene cannot be compiled (bad mesh, missing file coefficients, no free node, ...).
#include "core/model/model.h"

namespace metachron {

Model compile(const Scene& scene);

// Largest angular frequency of the linearised, constrained lattice (1/ms), by power iteration
// on M^-1 K with K applied matrix-free (central differences of the internal forces).
double estimate_omega_max(const Model& model, int iterations = 300);

}  // namespace metachron

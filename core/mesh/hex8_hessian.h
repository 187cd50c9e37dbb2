#pragma once
// Second derivatives of the exact hex8 volume (core/mesh/hex8.h) with respect to the 24 nodal
// coordinates, for the tangent stiffness of the volume term in the implicit solver.
namespace metachron::hex8 {

// H (24x24, row-major, node-major xyz like the flat coordinates) = d^2 V / dx dx.
void volume_hessian_flat(const double* x, double* H);

}  // namespace metachron::hex8

#pragma once
// Internal: the native mesh generators' parameters (core/mesh/generators.h, mm) from the spec's
// geometry messages (m). Shared by validation (exact predicted sizes) and translation.
#include "core/mesh/generators.h"
#include "metachron/v1/jobspec.pb.h"

namespace metachron::spec::detail {

CarpetParams carpet_params(const v1::Carpet& g);
SingleCiliumParams single_cilium_params(const v1::SingleCilium& g);

}  // namespace metachron::spec::detail

#pragma once
// The short human summary `metachron run` prints on stdout at the end.
#include <ostream>
#include <string>

#include "core/observe/summary.h"

namespace metachron::cli {

void print_summary(std::ostream& out, const std::string& job_name, const Summary& s,
                   const std::string& out_dir, bool cancelled);

}  // namespace metachron::cli

// `metachron validate`: every problem of the spec, including those that need the mesh.
// (It does not compile the model: that is the run's first second, and validation stays cheap.)
#include <iostream>

#include "clients/cli/job.h"

namespace metachron::cli {

int cmd_validate(const Args& args) {
  const Job job = load_job(args, "validate");
  (void)build_scene(job);  // throws SpecError with every problem; warnings go to stderr
  std::cout << "OK\n";
  return kExitOk;
}

}  // namespace metachron::cli

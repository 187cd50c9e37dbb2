#pragma once
// The core's two kinds of failure, thrown by meaning so that the CLI, the daemon and the tests
// catch them by meaning (and map them to their exit codes and job errors in one way each):
//   ModelError       the scene cannot become a model: a mesh that does not hold together, per-
//                    element data missing, no stiffness, generator parameters out of range. The
//                    input is at fault (the daemon's BAD_MODEL, the CLI's exit 2).
//   SimulationError  the state left the model's domain while running: an inverted element,
//                    non-finite values (the daemon's DIVERGED).
// Spec-level problems are spec::SpecError (spec/spec_error.h), with the field path.
#include <stdexcept>

namespace metachron {

class ModelError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace metachron

#pragma once
// Problems with a job spec, each tied to the protobuf field path it concerns, so that the CLI,
// the daemon (INVALID_ARGUMENT details) and the tests report them the same way:
//   "magnetization.per_cilium_deg: 19 values given, geometry has 20 cilia".
#include <stdexcept>
#include <string>
#include <vector>

namespace metachron::spec {

struct FieldError {
  std::string path;     // dotted protobuf field path ("solver.duration_s"); empty = whole spec
  std::string message;  // what is wrong and the allowed range

  std::string to_string() const { return path.empty() ? message : path + ": " + message; }
  bool operator==(const FieldError&) const = default;
};

// Thrown by loading, overriding and translation; carries every problem found, not just the
// first. what() is all of them, one per line.
class SpecError : public std::runtime_error {
 public:
  explicit SpecError(std::vector<FieldError> errors);
  SpecError(std::string path, std::string message)
      : SpecError(std::vector<FieldError>{{std::move(path), std::move(message)}}) {}
  const std::vector<FieldError>& errors() const { return errors_; }

 private:
  std::vector<FieldError> errors_;
};

}  // namespace metachron::spec

#include "spec/spec_error.h"

namespace metachron::spec {

namespace {
std::string join(const std::vector<FieldError>& errors) {
  std::string all;
  for (const auto& e : errors) {
    if (!all.empty()) all += '\n';
    all += e.to_string();
  }
  return all;
}
}  // namespace

SpecError::SpecError(std::vector<FieldError> errors)
    : std::runtime_error(join(errors)), errors_(std::move(errors)) {}

}  // namespace metachron::spec

#pragma once
// Errors of the job manager and the store, with the API status they map to. The manager stays
// free of gRPC headers; service.cpp maps these codes to grpc::StatusCode, one to one.
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace metachron::server {

enum class ErrorCode {
  kInvalidArgument,
  kNotFound,
  kAlreadyExists,
  kResourceExhausted,
  kFailedPrecondition,
  kOutOfRange,
  kUnavailable,
  kDataLoss,
  kInternal,
};

// A problem with one field of a request: its path (e.g. "solver.duration_s") and what is wrong.
struct FieldViolation {
  std::string field;
  std::string description;
};

class ApiError : public std::runtime_error {
 public:
  ApiError(ErrorCode code, const std::string& message, std::vector<FieldViolation> fields = {})
      : std::runtime_error(message), code_(code), fields_(std::move(fields)) {}
  ErrorCode code() const { return code_; }
  // The fields the message names, one by one (for ValidateSpec); empty when it names none.
  const std::vector<FieldViolation>& fields() const { return fields_; }

 private:
  ErrorCode code_;
  std::vector<FieldViolation> fields_;
};

}  // namespace metachron::server

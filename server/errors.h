#pragma once
// Errors of the job manager and the store, with the API status they map to. The manager stays
// free of gRPC headers; service.cpp maps these codes to grpc::StatusCode, one to one.
#include <stdexcept>
#include <string>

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

class ApiError : public std::runtime_error {
 public:
  ApiError(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

}  // namespace metachron::server

#pragma once
// Bearer-token check of every Simulator call ("authorization: Bearer TOKEN" metadata). Done
// per call rather than with an AuthMetadataProcessor because those only run on TLS channels,
// and a token on a plain loopback channel is a supported setup. Health and reflection stay open.
#include <grpcpp/server_context.h>

#include <string>

namespace metachron::server {

class TokenAuth {
 public:
  TokenAuth() = default;  // no token: every call is allowed
  explicit TokenAuth(std::string token) : token_(std::move(token)) {}
  bool enabled() const { return !token_.empty(); }
  // OK, or UNAUTHENTICATED with a one-line reason.
  grpc::Status check(const grpc::ServerContextBase& context) const;

  // The token file's first line, trimmed; throws std::runtime_error if unreadable or empty.
  static std::string read_token_file(const std::string& path);

 private:
  std::string token_;
};

}  // namespace metachron::server

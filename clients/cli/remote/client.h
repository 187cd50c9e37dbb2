#pragma once
// A connection to metachrond for the CLI: address, TLS and token from the options or the
// environment, per-call deadlines and metadata, and gRPC failures turned into one-line errors
// with the CLI's exit codes.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

#include "clients/cli/remote/remote_args.h"
#include "metachron/v1/simulator.grpc.pb.h"

namespace metachron::cli {

// A failed call: what() is the one-line message, exit_code() 2 for a bad request (invalid
// spec or argument, unknown job), 1 otherwise.
class RpcError : public std::runtime_error {
 public:
  RpcError(const std::string& message, grpc::StatusCode code) : std::runtime_error(message), code_(code) {}
  grpc::StatusCode code() const { return code_; }
  int exit_code() const;

 private:
  grpc::StatusCode code_;
};

class Remote {
 public:
  explicit Remote(const RemoteArgs& args);
  v1::Simulator::Stub& stub() { return *stub_; }
  const std::string& address() const { return address_; }
  // Sets the deadline (none when timeout is zero) and the token on a fresh context.
  void prepare(grpc::ClientContext& ctx, std::chrono::milliseconds timeout = std::chrono::seconds(60)) const;
  // Throws RpcError "what: reason" unless s is OK.
  void check(const grpc::Status& s, const std::string& what) const;

 private:
  std::string address_, token_;
  bool tls_ = false;  // the channel uses TLS
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Simulator::Stub> stub_;
};

// Accepts "jobs/ID" or "ID"; throws UsageError otherwise.
std::string job_arg(const std::string& text);

}  // namespace metachron::cli

#pragma once
// metachron.v1.Simulator over the job manager: translation only (request -> manager call ->
// response, ApiError -> grpc::Status), plus the bearer-token check.
#include "metachron/v1/simulator.grpc.pb.h"
#include "server/work_pool.h"
#include "server/auth.h"
#include "server/jobs.h"

namespace metachron::server {

// Every method takes its request as bytes and parses it here (gRPC's raw callback form): a
// request that does not parse (malformed bytes, a string that is not UTF-8, messages nested
// deeper than protobuf's limit) is INVALID_ARGUMENT with a message, where gRPC's own parsing
// answers INTERNAL with none. No call's work runs on gRPC's callback threads, which every call
// and the health check share: SubmitJob's admission runs on the admission pool, the other unary
// calls (which may wait on a pool's store) on the calls' pool within their deadline, and
// StreamFrames, which waits for frames, on a thread of its own (service.cpp, FrameStream).
using SimulatorBase = v1::Simulator::WithRawCallbackMethod_SubmitJob<v1::Simulator::WithRawCallbackMethod_GetJob<
    v1::Simulator::WithRawCallbackMethod_ListJobs<v1::Simulator::WithRawCallbackMethod_CancelJob<
        v1::Simulator::WithRawCallbackMethod_DeleteJob<v1::Simulator::WithRawCallbackMethod_StreamFrames<
            v1::Simulator::WithRawCallbackMethod_ValidateSpec<
                v1::Simulator::WithRawCallbackMethod_GetPreset<v1::Simulator::Service>>>>>>>>;

class SimulatorService final : public SimulatorBase {
 public:
  // Submissions are admitted on `admission_threads` threads of their own, at most
  // `admission_backlog` waiting (work_pool.h).
  // The other unary calls run on `call_threads` threads of their own, at most `call_backlog`
  // waiting (a pool's store may make them wait, up to their deadline).
  SimulatorService(Jobs& jobs, TokenAuth auth, int admission_threads = 2, std::size_t admission_backlog = 32,
                   int call_threads = 8, std::size_t call_backlog = 256)
      : jobs_(jobs),
        auth_(std::move(auth)),
        calls_(call_threads, call_backlog),
        admissions_(admission_threads, admission_backlog) {}

  // Where GetPreset(decks) finds the decks' files ("" = this daemon has none: --decks).
  void set_decks_dir(std::string dir) { decks_dir_ = std::move(dir); }

  grpc::ServerUnaryReactor* SubmitJob(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* req,
                                      grpc::ByteBuffer* out) override;
  grpc::ServerUnaryReactor* GetJob(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* req,
                                   grpc::ByteBuffer* out) override;
  grpc::ServerUnaryReactor* ListJobs(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* req,
                                     grpc::ByteBuffer* out) override;
  grpc::ServerUnaryReactor* CancelJob(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* req,
                                      grpc::ByteBuffer* out) override;
  grpc::ServerUnaryReactor* DeleteJob(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* req,
                                      grpc::ByteBuffer* out) override;
  grpc::ServerWriteReactor<grpc::ByteBuffer>* StreamFrames(grpc::CallbackServerContext* ctx,
                                                           const grpc::ByteBuffer* req) override;
  grpc::ServerUnaryReactor* ValidateSpec(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* req,
                                         grpc::ByteBuffer* out) override;
  grpc::ServerUnaryReactor* GetPreset(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* req,
                                      grpc::ByteBuffer* out) override;

 private:
  template <class Req, class Resp, class F>
  grpc::ServerUnaryReactor* admission(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in,
                                      grpc::ByteBuffer* out, const char* method, F body);
  Jobs& jobs_;
  TokenAuth auth_;
  std::string decks_dir_;
  WorkPool calls_;
  WorkPool admissions_;  // last: destroyed (drained, joined) first
};

}  // namespace metachron::server

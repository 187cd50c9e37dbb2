#include "server/service.h"

#include <spdlog/spdlog.h>

#include "server/errors.h"

namespace metachron::server {

namespace {

grpc::StatusCode to_grpc(ErrorCode c) {
  switch (c) {
    case ErrorCode::kInvalidArgument:
      return grpc::StatusCode::INVALID_ARGUMENT;
    case ErrorCode::kNotFound:
      return grpc::StatusCode::NOT_FOUND;
    case ErrorCode::kAlreadyExists:
      return grpc::StatusCode::ALREADY_EXISTS;
    case ErrorCode::kResourceExhausted:
      return grpc::StatusCode::RESOURCE_EXHAUSTED;
    case ErrorCode::kFailedPrecondition:
      return grpc::StatusCode::FAILED_PRECONDITION;
    case ErrorCode::kOutOfRange:
      return grpc::StatusCode::OUT_OF_RANGE;
    case ErrorCode::kUnavailable:
      return grpc::StatusCode::UNAVAILABLE;
    case ErrorCode::kDataLoss:
      return grpc::StatusCode::DATA_LOSS;
    case ErrorCode::kInternal:
      break;
  }
  return grpc::StatusCode::INTERNAL;
}

// Authorises, runs the call and maps every exception to a status: nothing a client sends can
// take the daemon down.
template <class F>
grpc::Status handle(const TokenAuth& auth, const grpc::ServerContext& ctx, const char* method, F&& body) {
  if (grpc::Status s = auth.check(ctx); !s.ok()) return s;
  try {
    body();
    return grpc::Status::OK;
  } catch (const ApiError& e) {
    return {to_grpc(e.code()), e.what()};
  } catch (const std::bad_alloc&) {
    spdlog::error("{}: out of memory", method);
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, "the daemon ran out of memory for this request"};
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", method, e.what());
    return {grpc::StatusCode::INTERNAL, std::string("internal error: ") + e.what()};
  }
}

}  // namespace

grpc::Status SimulatorService::SubmitJob(grpc::ServerContext* ctx, const v1::SubmitJobRequest* req, v1::Job* out) {
  return handle(auth_, *ctx, "SubmitJob", [&] { *out = jobs_.submit(req->spec(), req->request_id()); });
}

grpc::Status SimulatorService::GetJob(grpc::ServerContext* ctx, const v1::GetJobRequest* req, v1::Job* out) {
  return handle(auth_, *ctx, "GetJob", [&] { *out = jobs_.get(req->name(), req->view() == v1::FULL); });
}

grpc::Status SimulatorService::ListJobs(grpc::ServerContext* ctx, const v1::ListJobsRequest* req,
                                        v1::ListJobsResponse* out) {
  return handle(auth_, *ctx, "ListJobs", [&] {
    const std::vector<int> states(req->states().begin(), req->states().end());
    JobPage page = jobs_.list(states, req->page_size(), req->page_token());
    for (auto& job : page.jobs) *out->add_jobs() = std::move(job);
    out->set_next_page_token(page.next_page_token);
  });
}

grpc::Status SimulatorService::CancelJob(grpc::ServerContext* ctx, const v1::CancelJobRequest* req, v1::Job* out) {
  return handle(auth_, *ctx, "CancelJob", [&] { *out = jobs_.cancel(req->name()); });
}

grpc::Status SimulatorService::DeleteJob(grpc::ServerContext* ctx, const v1::DeleteJobRequest* req,
                                         google::protobuf::Empty*) {
  return handle(auth_, *ctx, "DeleteJob", [&] { jobs_.remove(req->name()); });
}

grpc::Status SimulatorService::StreamFrames(grpc::ServerContext* ctx, const v1::StreamFramesRequest* req,
                                            grpc::ServerWriter<v1::Frame>* writer) {
  return handle(auth_, *ctx, "StreamFrames", [&] {
    jobs_.stream(
        req->name(), req->from_frame(), req->omit_positions(), [&](const v1::Frame& f) { return writer->Write(f); },
        [&] { return ctx->IsCancelled(); });
  });
}

}  // namespace metachron::server

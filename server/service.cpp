#include "server/service.h"

#include <spdlog/spdlog.h>

#include <grpcpp/support/proto_buffer_reader.h>
#include <grpcpp/support/proto_buffer_writer.h>

#include <atomic>
#include <memory>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <utility>

#include "server/call_deadline.h"
#include "server/errors.h"
#include "spec/presets.h"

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

// Runs the call and maps every exception to a status: nothing a client sends can take the
// daemon down.
template <class F>
grpc::Status guarded(const char* method, F&& body) {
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

// Authorises, then guarded().
template <class F>
grpc::Status handle(const TokenAuth& auth, const grpc::ServerContextBase& ctx, const char* method, F&& body) {
  if (grpc::Status s = auth.check(ctx); !s.ok()) return s;
  return guarded(method, std::forward<F>(body));
}

// A request from its bytes; INVALID_ARGUMENT naming the message when they do not parse.
template <class Req>
Req parse(const grpc::ByteBuffer& in) {
  Req req;
  grpc::ByteBuffer bytes(in);  // shares the slices; Deserialize consumes its argument
  if (!grpc::SerializationTraits<Req>::Deserialize(&bytes, &req).ok())
    throw ApiError(ErrorCode::kInvalidArgument,
                   std::string("the request is not a valid ") + Req::descriptor()->full_name() +
                       " (malformed bytes, a string that is not UTF-8, or messages nested more than 100 deep)");
  return req;
}

// Ends a unary call: the response serialized into `out` when the call succeeded.
template <class Resp>
void finish(grpc::ServerUnaryReactor* reactor, grpc::Status s, const Resp& resp, grpc::ByteBuffer* out) {
  if (s.ok()) {
    bool own = false;
    s = grpc::SerializationTraits<Resp>::Serialize(resp, out, &own);
  }
  reactor->Finish(s);
}

// When a call's work must be done: by the client's deadline, and within kRequestPatience of its
// arrival whatever the client allows, so that a request waiting on a hung store ends (UNAVAILABLE)
// while the client is still there to retry elsewhere.
constexpr std::chrono::seconds kRequestPatience{10};
CallDeadline::Clock::time_point work_deadline(const grpc::CallbackServerContext& ctx) {
  const auto now = CallDeadline::Clock::now();
  const auto own = now + kRequestPatience;
  const auto client = ctx.deadline();  // system_clock; far in the future when the client set none
  const auto left = client - std::chrono::system_clock::now();
  if (left >= kRequestPatience) return own;
  return now + std::chrono::duration_cast<CallDeadline::Clock::duration>(std::max(left, decltype(left)::zero()));
}

// A unary call in the raw callback form: the token checked and the request parsed on gRPC's
// thread (INVALID_ARGUMENT when it does not parse); `body(request, response)` under guarded()
// on the calls' work pool (it may wait on a store), within work_deadline; the response
// serialized back.
template <class Req, class Resp, class F>
grpc::ServerUnaryReactor* unary(WorkPool& pool, const TokenAuth& auth, grpc::CallbackServerContext* ctx,
                                const grpc::ByteBuffer* in, grpc::ByteBuffer* out, const char* method, F body) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  auto req = std::make_shared<Req>();
  const grpc::Status s = handle(auth, *ctx, method, [&] { *req = parse<Req>(*in); });
  if (!s.ok()) {
    reactor->Finish(s);
    return reactor;
  }
  const auto deadline = work_deadline(*ctx);
  const bool queued = pool.post([req, reactor, out, method, deadline, body = std::move(body)] {
    Resp resp;
    grpc::Status status;
    if (CallDeadline::Clock::now() >= deadline) {
      status = {grpc::StatusCode::UNAVAILABLE, "the daemon could not start this call before its deadline; retry"};
    } else {
      const CallDeadline scope(deadline);
      status = guarded(method, [&] { body(*req, resp); });
    }
    finish(reactor, status, resp, out);
  });
  if (!queued)
    reactor->Finish({grpc::StatusCode::UNAVAILABLE, "this daemon has " + std::to_string(pool.backlog()) +
                                                         " calls waiting already (its job store is slow); retry later "
                                                         "or call another daemon"});
  return reactor;
}

}  // namespace

// The request is checked (token, parse) here; `body` (which builds the mesh) runs on the admission
// pool, which finishes the call.
template <class Req, class Resp, class F>
grpc::ServerUnaryReactor* SimulatorService::admission(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in,
                                                      grpc::ByteBuffer* out, const char* method, F body) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  auto req = std::make_shared<Req>();
  grpc::Status s = handle(auth_, *ctx, method, [&] { *req = parse<Req>(*in); });
  if (!s.ok()) {
    reactor->Finish(s);
    return reactor;
  }
  const bool queued = admissions_.post([req, out, reactor, method, body = std::move(body)] {
    Resp resp;
    const grpc::Status status = guarded(method, [&] { body(*req, resp); });
    finish(reactor, status, resp, out);
  });
  if (!queued)
    reactor->Finish({grpc::StatusCode::RESOURCE_EXHAUSTED,
                     "this daemon is admitting " + std::to_string(admissions_.backlog()) +
                         " submissions already; retry later or submit to another daemon"});
  return reactor;
}

grpc::ServerUnaryReactor* SimulatorService::SubmitJob(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in,
                                                      grpc::ByteBuffer* out) {
  return admission<v1::SubmitJobRequest, v1::Job>(ctx, in, out, "SubmitJob", [this](const auto& req, auto& job) {
    job = jobs_.submit(req.spec(), req.request_id());
  });
}

// As SubmitJob, the mesh is built: on the admission pool.
grpc::ServerUnaryReactor* SimulatorService::ValidateSpec(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in,
                                                         grpc::ByteBuffer* out) {
  return admission<v1::ValidateSpecRequest, v1::ValidateSpecResponse>(
      ctx, in, out, "ValidateSpec", [this](const auto& req, auto& resp) { resp = jobs_.validate(req.spec()); });
}

grpc::ServerUnaryReactor* SimulatorService::GetPreset(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in,
                                                      grpc::ByteBuffer* out) {
  return unary<v1::GetPresetRequest, v1::JobSpec>(calls_, auth_, ctx, in, out, "GetPreset", [&](const auto& req, auto& spec) {
    if (!spec::find_preset(req.name())) {
      std::string known;
      for (const auto& p : spec::preset_list()) known += (known.empty() ? "" : ", ") + p.name;
      throw ApiError(ErrorCode::kNotFound, "no preset named '" + req.name() + "'; presets: " + known,
                     {{"name", "no preset named '" + req.name() + "'"}});
    }
    spec::PresetOptions o;
    if (req.decks()) {
      if (decks_dir_.empty())
        throw ApiError(ErrorCode::kFailedPrecondition,
                       "this daemon has no decks' data: start it with --decks (after scripts/fetch-reference.sh)",
                       {{"decks", "this daemon was started without --decks"}});
      o.reference_dir = decks_dir_;
    }
    spec = spec::make_preset(req.name(), o);
  });
}

grpc::ServerUnaryReactor* SimulatorService::GetJob(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in,
                                                   grpc::ByteBuffer* out) {
  return unary<v1::GetJobRequest, v1::Job>(calls_, auth_, ctx, in, out, "GetJob", [&](const auto& req, auto& job) {
    job = jobs_.get(req.name(), req.view() == v1::FULL);
  });
}

grpc::ServerUnaryReactor* SimulatorService::ListJobs(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in,
                                                     grpc::ByteBuffer* out) {
  return unary<v1::ListJobsRequest, v1::ListJobsResponse>(
      calls_, auth_, ctx, in, out, "ListJobs", [&](const auto& req, auto& resp) {
        const std::vector<int> states(req.states().begin(), req.states().end());
        JobPage page = jobs_.list(states, req.page_size(), req.page_token());
        for (auto& job : page.jobs) *resp.add_jobs() = std::move(job);
        resp.set_next_page_token(page.next_page_token);
      });
}

grpc::ServerUnaryReactor* SimulatorService::CancelJob(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in,
                                                      grpc::ByteBuffer* out) {
  return unary<v1::CancelJobRequest, v1::Job>(calls_, auth_, ctx, in, out, "CancelJob",
                                              [&](const auto& req, auto& job) { job = jobs_.cancel(req.name()); });
}

grpc::ServerUnaryReactor* SimulatorService::DeleteJob(grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in,
                                                      grpc::ByteBuffer* out) {
  return unary<v1::DeleteJobRequest, google::protobuf::Empty>(
      calls_, auth_, ctx, in, out, "DeleteJob", [&](const auto& req, auto&) { jobs_.remove(req.name()); });
}

namespace {

// StreamFrames as a write reactor whose frame loop (Jobs::stream, which blocks while it
// waits for the job's next frame) runs on a thread of its own: each frame is handed to gRPC with
// StartWrite and the loop waits for OnWriteDone before the next, so at most one write is in
// flight and a slow client slows only its own stream. The thread's last use of the reactor is
// Finish(); gRPC then calls OnDone, which frees it.
class FrameStream final : public grpc::ServerWriteReactor<grpc::ByteBuffer> {
 public:
  FrameStream(Jobs& jobs, const TokenAuth& auth, grpc::CallbackServerContext* ctx, const grpc::ByteBuffer* in)
      : jobs_(jobs), auth_(auth), ctx_(ctx), request_(*in) {
    std::thread([this] { run(); }).detach();
  }
  void OnWriteDone(bool ok) override {
    std::lock_guard lock(mu_);
    write_ok_ = ok;
    writing_ = false;
    cv_.notify_all();
  }
  void OnCancel() override { cancelled_ = true; }
  void OnDone() override { delete this; }

 private:
  void run() {
    const grpc::Status s = handle(auth_, *ctx_, "StreamFrames", [&] {
      const auto req = parse<v1::StreamFramesRequest>(request_);
      jobs_.stream(
          req.name(), req.from_frame(), req.omit_positions(), [&](const v1::Frame& f) { return write(f); },
          [&] { return cancelled_.load(); });
    });
    Finish(s);
  }
  bool write(const v1::Frame& f) {
    grpc::ByteBuffer bytes;
    bool own = false;
    if (!grpc::SerializationTraits<v1::Frame>::Serialize(f, &bytes, &own).ok()) return false;
    std::unique_lock lock(mu_);
    writing_ = true;
    StartWrite(&bytes);
    cv_.wait(lock, [&] { return !writing_; });
    return write_ok_;
  }

  Jobs& jobs_;
  const TokenAuth& auth_;
  grpc::CallbackServerContext* ctx_;
  grpc::ByteBuffer request_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool writing_ = false, write_ok_ = false;
  std::atomic<bool> cancelled_{false};
};

}  // namespace

grpc::ServerWriteReactor<grpc::ByteBuffer>* SimulatorService::StreamFrames(grpc::CallbackServerContext* ctx,
                                                                           const grpc::ByteBuffer* req) {
  return new FrameStream(jobs_, auth_, ctx, req);
}

}  // namespace metachron::server

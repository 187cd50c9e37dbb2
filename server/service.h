#pragma once
// metachron.v1.Simulator over the job manager: translation only (request -> manager call ->
// response, ApiError -> grpc::Status), plus the bearer-token check.
#include "metachron/v1/simulator.grpc.pb.h"
#include "server/auth.h"
#include "server/job_manager.h"

namespace metachron::server {

class SimulatorService final : public v1::Simulator::Service {
 public:
  SimulatorService(JobManager& jobs, TokenAuth auth) : jobs_(jobs), auth_(std::move(auth)) {}

  grpc::Status SubmitJob(grpc::ServerContext* ctx, const v1::SubmitJobRequest* req, v1::Job* out) override;
  grpc::Status GetJob(grpc::ServerContext* ctx, const v1::GetJobRequest* req, v1::Job* out) override;
  grpc::Status ListJobs(grpc::ServerContext* ctx, const v1::ListJobsRequest* req, v1::ListJobsResponse* out) override;
  grpc::Status CancelJob(grpc::ServerContext* ctx, const v1::CancelJobRequest* req, v1::Job* out) override;
  grpc::Status DeleteJob(grpc::ServerContext* ctx, const v1::DeleteJobRequest* req,
                         google::protobuf::Empty* out) override;
  grpc::Status StreamFrames(grpc::ServerContext* ctx, const v1::StreamFramesRequest* req,
                            grpc::ServerWriter<v1::Frame>* writer) override;

 private:
  JobManager& jobs_;
  TokenAuth auth_;
};

}  // namespace metachron::server

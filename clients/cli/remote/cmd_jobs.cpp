// `metachron status|list|cancel|delete`: one call each (status/cancel --watch then follow).
#include <iostream>

#include "clients/cli/remote/job_view.h"
#include "clients/cli/remote/remote_cmds.h"

namespace metachron::cli {

namespace {

v1::Job get_job(Remote& remote, const std::string& name, v1::JobView view = v1::BASIC) {
  grpc::ClientContext ctx;
  remote.prepare(ctx, std::chrono::seconds(30));
  v1::GetJobRequest req;
  req.set_name(name);
  req.set_view(view);
  v1::Job job;
  remote.check(remote.stub().GetJob(&ctx, req, &job), name);
  return job;
}

v1::JobState parse_state(const std::string& text) {
  std::string up;
  for (char c : text) up += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  v1::JobState s{};
  if (!v1::JobState_Parse(up, &s) || s == v1::JOB_STATE_UNSPECIFIED)
    throw UsageError("--state: '" + text + "' is not one of QUEUED, RUNNING, SUCCEEDED, FAILED, CANCELLED");
  return s;
}

}  // namespace

std::string one_job(const Args& args, const std::string& command) {
  if (args.positional.empty()) throw UsageError(command + ": missing JOB (a name printed by submit or list)");
  if (args.positional.size() > 1)
    throw UsageError(command + ": one JOB expected, got also '" + args.positional[1] + "'");
  return job_arg(args.positional[0]);
}

int cmd_status(const Args& args) {
  const std::string name = one_job(args, "status");
  Remote remote(args.remote);
  if (args.remote.watch) return watch_job(remote, name, args.quiet);
  const v1::Job job = get_job(remote, name);
  std::cout << (args.remote.json ? to_json(job) : job_block(job));
  return kExitOk;
}

int cmd_list(const Args& args) {
  if (!args.positional.empty()) throw UsageError("list: unexpected argument '" + args.positional[0] + "'");
  v1::ListJobsRequest req;
  for (const auto& s : args.remote.states) req.add_states(parse_state(s));
  Remote remote(args.remote);
  const int limit = args.remote.limit.value_or(1000000);
  v1::ListJobsResponse all;
  bool header = false;  // printed once the first page is in: a failure leaves stdout empty
  do {
    req.set_page_size(std::min(limit - all.jobs_size(), 500));
    grpc::ClientContext ctx;
    remote.prepare(ctx, std::chrono::seconds(30));
    v1::ListJobsResponse page;
    remote.check(remote.stub().ListJobs(&ctx, req, &page), "list");
    if (!args.remote.json && !header) {
      std::cout << list_header();
      header = true;
    }
    for (const auto& j : page.jobs()) {
      if (!args.remote.json) std::cout << list_row(j);
      *all.add_jobs() = j;
    }
    req.set_page_token(page.next_page_token());
  } while (!req.page_token().empty() && all.jobs_size() < limit);
  if (args.remote.json) std::cout << to_json(all);
  return kExitOk;
}

int cmd_cancel(const Args& args) {
  const std::string name = one_job(args, "cancel");
  Remote remote(args.remote);
  grpc::ClientContext ctx;
  remote.prepare(ctx, std::chrono::seconds(30));
  v1::CancelJobRequest req;
  req.set_name(name);
  v1::Job job;
  remote.check(remote.stub().CancelJob(&ctx, req, &job), "cancel " + name);
  if (args.remote.watch) {
    // Cancelling is the goal here: ending CANCELLED is a success.
    watch_job(remote, name, true);
    job = get_job(remote, name);
  }
  std::cout << job.name() << " " << v1::JobState_Name(job.state())
            << (job.state() == v1::RUNNING ? " (cancel requested; it stops within one frame interval)" : "") << "\n";
  return kExitOk;
}

int cmd_delete(const Args& args) {
  const std::string name = one_job(args, "delete");
  Remote remote(args.remote);
  grpc::ClientContext ctx;
  remote.prepare(ctx, std::chrono::seconds(30));
  v1::DeleteJobRequest req;
  req.set_name(name);
  google::protobuf::Empty empty;
  remote.check(remote.stub().DeleteJob(&ctx, req, &empty), "delete " + name);
  std::cout << name << " deleted\n";
  return kExitOk;
}

}  // namespace metachron::cli

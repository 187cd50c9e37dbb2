// `metachron submit SPEC.json|--preset NAME [--set ...] [--watch]`: the spec goes to the daemon,
// the new job's name comes back on stdout (job=$(metachron submit spec.json) works).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <thread>

#include "clients/cli/job.h"
#include "clients/cli/remote/client.h"
#include "clients/cli/remote/job_view.h"
#include "clients/cli/remote/remote_cmds.h"

namespace metachron::cli {

namespace {

// A request id per invocation: a submit retried after a lost answer cannot create two jobs.
std::string fresh_request_id() {
  std::random_device rd;
  char b[40];
  std::snprintf(b, sizeof b, "cli-%08x%08x%08x", rd(), rd(), rd());
  return b;
}

// --inline-data: the daemon reads files only from its own allowed directory, so a local mesh
// travels as content instead.
void inline_data_file(Job& job) {
  auto* lam = job.spec.mutable_geometry()->mutable_lammps_data();
  namespace fs = std::filesystem;
  fs::path p(lam->path());
  if (p.is_relative() && !job.options.base_dir.empty()) p = fs::path(job.options.base_dir) / p;
  std::ifstream in(p, std::ios::binary);
  if (!in) throw UsageError("--inline-data: cannot read '" + p.string() + "' (geometry.lammps_data.path)");
  lam->set_content(std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()));
  lam->clear_path();
}

}  // namespace

int cmd_submit(const Args& args) {
  Job job = load_job(args, "submit");
  if (args.remote.inline_data && job.spec.geometry().has_lammps_data() &&
      !job.spec.geometry().lammps_data().path().empty())
    inline_data_file(job);
  Remote remote(args.remote);
  v1::SubmitJobRequest req;
  *req.mutable_spec() = job.spec;
  req.set_request_id(args.remote.request_id.value_or(fresh_request_id()));
  v1::Job created;
  for (int attempt = 0;; ++attempt) {
    grpc::ClientContext ctx;
    remote.prepare(ctx, std::chrono::minutes(5));  // admission builds the mesh
    const grpc::Status s = remote.stub().SubmitJob(&ctx, req, &created);
    // Retrying is safe: the request id makes the daemon answer with the first job.
    if (s.error_code() == grpc::StatusCode::UNAVAILABLE && attempt < 2 &&
        s.error_message().find("shutting down") == std::string::npos) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500 << attempt));
      continue;
    }
    // A daemon that may not read the spec's data file: say which flag sends it along.
    if (s.error_code() == grpc::StatusCode::INVALID_ARGUMENT && !args.remote.inline_data &&
        s.error_message().find("geometry.lammps_data.path") != std::string::npos)
      remote.check(grpc::Status(s.error_code(), s.error_message() + " (metachron submit --inline-data does that)"),
                   "submit");
    remote.check(s, "submit");
    break;
  }
  std::cout << created.name() << std::endl;
  if (!args.remote.watch) return kExitOk;
  return watch_job(remote, created.name(), args.quiet);
}

int watch_job(Remote& remote, const std::string& name, bool quiet) {
  const bool tty = !quiet && isatty(STDERR_FILENO) == 1;
  v1::JobState last_state = v1::JOB_STATE_UNSPECIFIED;
  int unreachable = 0;
  v1::Job job;
  for (;;) {
    grpc::ClientContext ctx;
    remote.prepare(ctx, std::chrono::seconds(10));
    v1::GetJobRequest req;
    req.set_name(name);
    const grpc::Status s = remote.stub().GetJob(&ctx, req, &job);
    // A daemon restart (it resumes its jobs) should not end the watch: wait for it a while.
    if ((s.error_code() == grpc::StatusCode::UNAVAILABLE || s.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) &&
        ++unreachable < 60) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      continue;
    }
    remote.check(s, "watch " + name);
    unreachable = 0;
    if (tty) {
      std::cerr << "\r\033[K" << progress_line(job) << std::flush;
    } else if (!quiet && job.state() != last_state) {
      std::cerr << progress_line(job) << "\n";
    }
    last_state = job.state();
    if (job_ended(job)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  if (tty) std::cerr << "\n";
  if (job.state() == v1::SUCCEEDED) return kExitOk;
  std::cerr << "metachron: " << name << " " << v1::JobState_Name(job.state())
            << (job.has_error() ? ": " + job.error().message() : "") << "\n";
  return kExitFailure;
}

}  // namespace metachron::cli

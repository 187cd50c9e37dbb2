// `metachron results JOB --out DIR`: downloads the job's frames and writes the same files as
// `metachron run` (tips.csv, friction.csv, centroid.csv, summary.json, spec.json, and vtk/ for
// full-state frames).
//
// The download is resumable: frames land first in DIR/.frames (the daemon's own record format,
// wire/frame_log.h: one checksummed record per frame, a torn tail dropped on reopen), so a
// lost connection, a daemon restart or a killed `results` continue from the next frame, in
// this invocation (automatic reconnects) or the next one. The CSV files are written from that
// cache once the stream is complete; DIR/.job records which job DIR holds.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "clients/cli/job.h"
#include "clients/cli/progress.h"
#include "clients/cli/remote/job_view.h"
#include "clients/cli/remote/remote_cmds.h"
#include "core/observe/output.h"
#include "spec/spec_io.h"
#include "wire/frame_log.h"
#include "wire/wire.h"

namespace metachron::cli {

namespace {

using wire::FrameLog;

v1::Job get_full(Remote& remote, const std::string& name) {
  grpc::ClientContext ctx;
  remote.prepare(ctx, std::chrono::seconds(60));
  v1::GetJobRequest req;
  req.set_name(name);
  req.set_view(v1::FULL);
  v1::Job job;
  remote.check(remote.stub().GetJob(&ctx, req, &job), "results " + name);
  return job;
}

void claim_dir(const std::string& dir, const std::string& name) {
  std::filesystem::create_directories(dir);
  const std::string marker = dir + "/.job";
  std::ifstream in(marker);
  std::string held;
  if (in && std::getline(in, held) && !held.empty() && held != name)
    throw UsageError("results: " + dir + " holds the results of " + held + "; choose another --out");
  if (held.empty()) {
    std::ofstream out(marker);
    out << name << "\n";
    if (!out) throw std::runtime_error(marker + ": cannot write");
  }
}

bool retryable(grpc::StatusCode c) {
  return c == grpc::StatusCode::UNAVAILABLE || c == grpc::StatusCode::DEADLINE_EXCEEDED ||
         c == grpc::StatusCode::ABORTED || c == grpc::StatusCode::INTERNAL || c == grpc::StatusCode::UNKNOWN;
}

// Streams frames cache.count(), ... into the cache until the job's stream ends.
// How `results` shows its progress while it follows a job: a line redrawn in place (a
// terminal), or for logs (--progress log) a line every 10 s of wall time and one at the end.
struct DownloadProgress {
  bool bar = false, log = false;
  std::chrono::steady_clock::time_point next_log = std::chrono::steady_clock::now();
  void frame(const std::string& name, std::int64_t n, std::int64_t total) {
    if (bar) std::cerr << "\r\033[K" << name << ": frame " << n << "/" << total << std::flush;
    if (log && std::chrono::steady_clock::now() >= next_log) {
      std::cerr << "results " << name << ": frame " << n << "/" << total << "\n" << std::flush;
      next_log = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    }
  }
  void end(const std::string& name, std::int64_t n) {
    if (bar) std::cerr << "\n";
    if (log) std::cerr << "results " << name << ": " << n << " frames downloaded\n";
  }
};

void download(Remote& remote, const std::string& name, FrameLog& cache, std::int64_t total, DownloadProgress& show) {
  int failures = 0;
  for (;;) {
    const std::int64_t from = cache.count();
    grpc::ClientContext ctx;
    remote.prepare(ctx, std::chrono::milliseconds(0));  // a live job may run for hours
    v1::StreamFramesRequest req;
    req.set_name(name);
    req.set_from_frame(from);
    auto reader = remote.stub().StreamFrames(&ctx, req);
    v1::Frame frame;
    while (reader->Read(&frame)) {
      if (frame.index() != cache.count()) {
        ctx.TryCancel();
        throw std::runtime_error("results " + name + ": the daemon sent frame " + std::to_string(frame.index()) +
                                 ", expected " + std::to_string(cache.count()));
      }
      cache.append(frame.SerializeAsString());
      show.frame(name, cache.count(), total);
    }
    const grpc::Status s = reader->Finish();
    if (s.ok()) return;
    if (cache.count() > from) failures = 0;  // progress: the connection was fine for a while
    if (retryable(s.error_code()) && ++failures <= 20) {
      std::this_thread::sleep_for(std::chrono::milliseconds(std::min(250 << std::min(failures, 5), 5000)));
      continue;
    }
    remote.check(s, "results " + name);
  }
}

}  // namespace

int cmd_results(const Args& args) {
  const std::string name = one_job(args, "results");
  const std::string dir = require_out(args, "results");
  Remote remote(args.remote);
  v1::Job job = get_full(remote, name);
  claim_dir(dir, name);
  FrameLog cache(dir + "/.frames", FrameLog::Mode::kAppend);
  DownloadProgress show;
  const ProgressMode mode = resolve_progress_mode(args.quiet ? ProgressMode::kNone : parse_progress_mode(args.progress));
  show.bar = mode == ProgressMode::kBar;
  show.log = mode == ProgressMode::kLog;
  download(remote, name, cache, job.progress().total_frames(), show);
  show.end(name, cache.count());
  cache.sync();
  job = get_full(remote, name);  // the final state and summary

  ResultWriter writer(dir);
  v1::Frame frame;
  for (std::int64_t i = 0; i < cache.count(); ++i) {
    if (!frame.ParseFromString(cache.read(i)))
      throw std::runtime_error(dir + "/.frames: frame " + std::to_string(i) + " is damaged");
    writer.write_frame(wire::from_proto(frame));
  }
  writer.flush();
  if (job.has_summary()) {  // verbatim: the daemon wrote it with the core's summary_json()
    std::ofstream out(dir + "/summary.json", std::ios::binary);
    out << job.summary().summary_json();
    if (!out) throw std::runtime_error(dir + "/summary.json: write failed");
  }
  spec::save_spec_file(job.spec(), dir + "/spec.json");
  write_results_vtk(job.spec(), cache, dir);
  if (!args.quiet)
    std::cerr << "metachron: " << name << " " << v1::JobState_Name(job.state()) << ": " << cache.count()
              << " frames -> " << dir << "/{tips,friction,centroid}.csv" << (job.has_summary() ? ", summary.json" : "")
              << ", spec.json\n";
  if (job.state() == v1::FAILED) {
    std::cerr << "metachron: " << name << " FAILED: " << job.error().message() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace metachron::cli

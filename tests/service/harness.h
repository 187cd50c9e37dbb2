#pragma once
// Test harness of the service tests: a metachrond child process on 127.0.0.1 with a port it
// picked itself (--listen 127.0.0.1:0 --port-file), a private data directory, small
// deterministic job specs, and the same specs run in-process for comparison.
#include <grpcpp/grpcpp.h>
#include <sys/types.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/simulation.h"
#include "metachron/v1/simulator.grpc.pb.h"

namespace metachron::test {

// A fresh directory under $TMPDIR (or /tmp), removed with everything in it at destruction
// (kept when METACHRON_TEST_KEEP is set, for a look at the daemons' logs).
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

class Daemon {
 public:
  // Starts metachrond on data_dir with extra options; waits (at most 30 s) until it serves.
  // file_size_limit > 0: every file the daemon writes may grow to at most that many bytes
  // (RLIMIT_FSIZE, SIGXFSZ ignored: a write past it fails with EFBIG), a disk that fills up.
  explicit Daemon(std::string data_dir, std::vector<std::string> extra = {}, long file_size_limit = 0);
  // Starts metachrond without waiting for it to serve (a start that may hang or fail).
  static std::unique_ptr<Daemon> starting(std::string data_dir, std::vector<std::string> extra = {});
  // The exit status once it has exited within `within` (-1 on a signal), nullopt while it runs.
  std::optional<int> exited_within(std::chrono::milliseconds within);
  ~Daemon();  // SIGTERM, then SIGKILL if it is still there after 15 s
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::shared_ptr<grpc::Channel> channel() const;
  std::unique_ptr<v1::Simulator::Stub> stub() const;
  void kill9();             // SIGKILL and reap: a crash
  int terminate();          // SIGTERM and wait; the exit status (-1 on a signal)
  std::string log() const;  // its stderr so far
  pid_t pid() const { return pid_; }

 private:
  struct NoWait {};
  Daemon(NoWait, std::string data_dir, std::vector<std::string> extra, long file_size_limit);
  std::string data_dir_, log_path_, port_file_;
  pid_t pid_ = -1;
  int port_ = 0;
};

// A clamped single cilium (187 nodes) in a rotating field with Langevin noise, so that the
// frames depend on every step and on the seed. About 25,000 steps per wall second on one core:
// duration_s = 0.02 runs in ~0.3 s.
v1::JobSpec tiny_spec(double duration_s, double frame_interval_s, std::uint64_t seed = 7);

// The spec run in-process, frames converted exactly as the daemon converts them.
struct LocalRun {
  std::vector<v1::Frame> frames;
  v1::JobSummary summary;
};
LocalRun run_local(const v1::JobSpec& spec);

// Every frame of the job's stream from `from` until it ends; the final status in *status.
std::vector<v1::Frame> stream_all(v1::Simulator::Stub& stub, const std::string& job, std::int64_t from = 0,
                                  grpc::Status* status = nullptr);

v1::Job submit(v1::Simulator::Stub& stub, const v1::JobSpec& spec, const std::string& request_id = "");
v1::Job get_job(v1::Simulator::Stub& stub, const std::string& job);
// Polls GetJob until the job has ended (or the timeout passes: the test fails then).
v1::Job wait_ended(v1::Simulator::Stub& stub, const std::string& job,
                   std::chrono::seconds timeout = std::chrono::seconds(60));
// Polls until the job has at least n frames stored.
v1::Job wait_frames(v1::Simulator::Stub& stub, const std::string& job, std::int64_t n,
                    std::chrono::seconds timeout = std::chrono::seconds(60));

// Exact equality of the summaries' simulated quantities (wall time, threads and the JSON's
// timing lines aside).
void expect_same_summary(const v1::JobSummary& a, const v1::JobSummary& b);
// Exact equality of two frame sequences, with a readable first difference.
void expect_same_frames(const std::vector<v1::Frame>& got, const std::vector<v1::Frame>& want);

bool ended(const v1::Job& job);

}  // namespace metachron::test

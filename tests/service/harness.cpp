#include "tests/service/harness.h"

#include <fcntl.h>
#include <google/protobuf/util/field_comparator.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/model/compile.h"
#include "spec/translate.h"
#include "wire/wire.h"

extern char** environ;

namespace metachron::test {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string tmpl = std::string(base && *base ? base : "/tmp") + "/metachron-svc-XXXXXX";
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  if (std::getenv("METACHRON_TEST_KEEP")) return;  // debugging: keep data dirs and daemon logs
  std::error_code ec;
  fs::remove_all(path_, ec);
}

Daemon::Daemon(NoWait, std::string data_dir, std::vector<std::string> extra, long file_size_limit)
    : data_dir_(std::move(data_dir)) {
  fs::create_directories(data_dir_);
  port_file_ = data_dir_ + ".port";
  log_path_ = data_dir_ + ".log";
  fs::remove(port_file_);
  std::vector<std::string> args = {METACHROND_PATH, "--listen", "127.0.0.1:0", "--port-file", port_file_,
                                   "--data-dir",    data_dir_,  "--log-level", "debug"};
  args.insert(args.end(), extra.begin(), extra.end());
  if (file_size_limit > 0)  // bash's ulimit -f counts KiB; the ignored SIGXFSZ survives the exec
    args.insert(args.begin(), {"/bin/bash", "-c",
                               "ulimit -f " + std::to_string((file_size_limit + 1023) / 1024) +
                                   " && trap '' XFSZ && exec \"$0\" \"$@\""});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start metachrond");
}

Daemon::Daemon(std::string data_dir, std::vector<std::string> extra, long file_size_limit)
    : Daemon(NoWait{}, std::move(data_dir), std::move(extra), file_size_limit) {
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < deadline) {
    std::ifstream in(port_file_);
    if (in >> port_ && port_ > 0) return;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("metachrond exited at start: " + log());
    }
    std::this_thread::sleep_for(20ms);
  }
  throw std::runtime_error("metachrond did not start in 30 s: " + log());
}

std::unique_ptr<Daemon> Daemon::starting(std::string data_dir, std::vector<std::string> extra) {
  return std::unique_ptr<Daemon>(new Daemon(NoWait{}, std::move(data_dir), std::move(extra), 0));
}

std::optional<int> Daemon::exited_within(std::chrono::milliseconds within) {
  if (pid_ <= 0) return std::nullopt;
  const auto until = std::chrono::steady_clock::now() + within;
  do {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    std::this_thread::sleep_for(10ms);
  } while (std::chrono::steady_clock::now() < until);
  return std::nullopt;
}

Daemon::~Daemon() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  for (int i = 0; i < 1500; ++i) {
    if (::waitpid(pid_, nullptr, WNOHANG) == pid_) return;
    std::this_thread::sleep_for(10ms);
  }
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, nullptr, 0);
}

std::shared_ptr<grpc::Channel> Daemon::channel() const {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  return grpc::CreateCustomChannel(address(), grpc::InsecureChannelCredentials(), args);
}

std::unique_ptr<v1::Simulator::Stub> Daemon::stub() const { return v1::Simulator::NewStub(channel()); }

void Daemon::kill9() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

int Daemon::terminate() {
  if (pid_ <= 0) return -1;
  ::kill(pid_, SIGTERM);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Daemon::log() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

v1::JobSpec tiny_spec(double duration_s, double frame_interval_s, std::uint64_t seed) {
  v1::JobSpec s;
  s.set_name("tiny-" + std::to_string(seed));
  auto* g = s.mutable_geometry()->mutable_single_cilium();
  g->set_length_m(0.004);
  g->set_diameter_m(0.0008);
  g->set_mesh_size_m(0.0004);
  s.mutable_magnetization()->set_magnitude_a_per_m(40000);
  s.mutable_magnetization()->set_uniform_angle_deg(0);
  s.mutable_field()->set_magnitude_t(0.04);
  s.mutable_field()->set_rotation_rate_deg_per_s(3600);
  s.mutable_gravity()->set_enabled(true);
  auto* sol = s.mutable_solver();
  sol->set_duration_s(duration_s);
  sol->set_drag_time_s(0.001);
  sol->set_temperature_j(1e-9);
  sol->set_seed(seed);
  s.mutable_output()->set_frame_interval_s(frame_interval_s);
  s.mutable_output()->set_full_state_every(5);
  return s;
}

LocalRun run_local(const v1::JobSpec& spec) {
  LocalRun out;
  const Model model = compile(spec::to_scene(spec));
  RunHooks hooks;
  hooks.on_frame = [&](const Frame& f) { out.frames.push_back(wire::to_proto(f)); };
  const RunResult r = run(model, hooks);
  wire::to_proto(r.summary, &out.summary);
  return out;
}

std::vector<v1::Frame> stream_all(v1::Simulator::Stub& stub, const std::string& job, std::int64_t from,
                                  grpc::Status* status) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 120s);
  v1::StreamFramesRequest req;
  req.set_name(job);
  req.set_from_frame(from);
  auto reader = stub.StreamFrames(&ctx, req);
  std::vector<v1::Frame> frames;
  v1::Frame f;
  while (reader->Read(&f)) frames.push_back(f);
  const grpc::Status s = reader->Finish();
  if (status)
    *status = s;
  else
    EXPECT_TRUE(s.ok()) << s.error_message();
  return frames;
}

v1::Job submit(v1::Simulator::Stub& stub, const v1::JobSpec& spec, const std::string& request_id) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 60s);
  v1::SubmitJobRequest req;
  *req.mutable_spec() = spec;
  req.set_request_id(request_id);
  v1::Job job;
  const grpc::Status s = stub.SubmitJob(&ctx, req, &job);
  if (!s.ok()) throw std::runtime_error("SubmitJob: " + s.error_message());
  return job;
}

v1::Job get_job(v1::Simulator::Stub& stub, const std::string& job) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 30s);
  v1::GetJobRequest req;
  req.set_name(job);
  v1::Job out;
  const grpc::Status s = stub.GetJob(&ctx, req, &out);
  if (!s.ok()) throw std::runtime_error("GetJob: " + s.error_message());
  return out;
}

bool ended(const v1::Job& j) {
  return j.state() == v1::SUCCEEDED || j.state() == v1::FAILED || j.state() == v1::CANCELLED;
}

v1::Job wait_ended(v1::Simulator::Stub& stub, const std::string& job, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    v1::Job j = get_job(stub, job);
    if (ended(j)) return j;
    if (std::chrono::steady_clock::now() > deadline) {
      ADD_FAILURE() << job << " did not end in " << timeout.count() << " s (state " << v1::JobState_Name(j.state())
                    << ")";
      return j;
    }
    std::this_thread::sleep_for(20ms);
  }
}

v1::Job wait_frames(v1::Simulator::Stub& stub, const std::string& job, std::int64_t n, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    v1::Job j = get_job(stub, job);
    if (j.progress().frames() >= n || ended(j)) return j;
    if (std::chrono::steady_clock::now() > deadline) {
      ADD_FAILURE() << job << " did not reach " << n << " frames in " << timeout.count() << " s";
      return j;
    }
    std::this_thread::sleep_for(5ms);
  }
}

void expect_same_summary(const v1::JobSummary& a, const v1::JobSummary& b) {
  v1::JobSummary x = a, y = b;
  for (auto* s : {&x, &y}) {
    s->clear_wall_seconds();
    s->clear_threads();
    s->clear_summary_json();
  }
  // Exact doubles; NaN (a speed per cycle below one cycle) equals NaN.
  google::protobuf::util::DefaultFieldComparator cmp;
  cmp.set_float_comparison(google::protobuf::util::DefaultFieldComparator::EXACT);
  cmp.set_treat_nan_as_equal(true);
  google::protobuf::util::MessageDifferencer d;
  d.set_field_comparator(&cmp);
  std::string diff;
  d.ReportDifferencesToString(&diff);
  EXPECT_TRUE(d.Compare(x, y)) << diff;
}

void expect_same_frames(const std::vector<v1::Frame>& got, const std::vector<v1::Frame>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    // MessageDifferencer compares doubles exactly (its default): bit-identical frames.
    google::protobuf::util::MessageDifferencer d;
    std::string diff;
    d.ReportDifferencesToString(&diff);
    ASSERT_TRUE(d.Compare(got[i], want[i])) << "frame " << i << ": " << diff;
  }
}

}  // namespace metachron::test

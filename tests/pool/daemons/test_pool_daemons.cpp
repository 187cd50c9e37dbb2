// A pool of metachrond processes sharing one throwaway PostgreSQL store (issue 20): jobs
// submitted through a round-robin channel all finish exactly once with the frames of an
// in-process run; a daemon killed with SIGKILL loses its job to another within the lease; a
// stream on one daemon follows a job running on another; a cancel made on one daemon stops the
// run on another; a restart of PostgreSQL under load loses and duplicates nothing.
#include <gtest/gtest.h>
#include <libpq-fe.h>

#include <sys/mount.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "tests/common/pg_server.h"
#include "tests/service/harness.h"
#include "tests/service/proto/health_min.grpc.pb.h"

namespace metachron::test {
namespace {
using namespace std::chrono_literals;

// A database of its own for each test on the shared throwaway server.
std::string fresh_database(const std::string& name) {
  const std::string base = testing::pg_server().conninfo();
  PGconn* c = PQconnectdb(base.c_str());
  EXPECT_EQ(PQstatus(c), CONNECTION_OK) << PQerrorMessage(c);
  PQsetNoticeProcessor(c, [](void*, const char*) {}, nullptr);
  PQclear(PQexec(c, ("DROP DATABASE IF EXISTS " + name + " WITH (FORCE)").c_str()));
  PGresult* r = PQexec(c, ("CREATE DATABASE " + name).c_str());
  EXPECT_EQ(PQresultStatus(r), PGRES_COMMAND_OK) << PQerrorMessage(c);
  PQclear(r);
  PQfinish(c);
  std::string info = base;
  const std::string key = "dbname=postgres";
  info.replace(info.find(key), key.size(), "dbname=" + name);
  return info;
}

// A daemon of the pool: its own (unused) data directory, the shared store, a short lease.
std::unique_ptr<Daemon> pool_daemon(const TempDir& dir, const std::string& db, const std::string& name,
                                    std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"--store", db, "--daemon-name", name, "--lease-s", "2"};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<Daemon>(dir / name, args);
}

// One channel over all the daemons, balanced by gRPC's round_robin policy.
std::unique_ptr<v1::Simulator::Stub> round_robin(const std::vector<const Daemon*>& daemons) {
  std::string target = "ipv4:";
  for (std::size_t i = 0; i < daemons.size(); ++i) {
    if (i) target += ',';
    target += daemons[i]->address();
  }
  grpc::ChannelArguments args;
  args.SetLoadBalancingPolicyName("round_robin");
  return v1::Simulator::NewStub(grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args));
}

TEST(PoolDaemons, ThirtyJobsThroughARoundRobinChannelFinishOnceAsInProcess) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_thirty");
  TempDir dir;
  auto a = pool_daemon(dir, db, "a"), b = pool_daemon(dir, db, "b"), c = pool_daemon(dir, db, "c");
  auto stub = round_robin({a.get(), b.get(), c.get()});
  std::vector<std::string> names;
  for (int i = 0; i < 30; ++i) names.push_back(submit(*stub, tiny_spec(0.01, 0.002, 100 + i)).name());
  std::set<std::string> ran_on;
  auto a_stub = a->stub();
  for (int i = 0; i < 30; ++i) {
    const v1::Job job = wait_ended(*a_stub, names[i], 120s);  // through one daemon: any job
    ASSERT_EQ(job.state(), v1::SUCCEEDED) << job.name() << ": " << job.error().message();
    EXPECT_EQ(job.attempts(), 1u) << job.name() << " ran more than once";
    ran_on.insert(job.daemon());
  }
  EXPECT_GE(ran_on.size(), 2u) << "one daemon ran every job";
  // The pool's view: 30 jobs, none lost, none twice.
  v1::ListJobsRequest req;
  req.set_page_size(100);
  v1::ListJobsResponse resp;
  grpc::ClientContext ctx;
  ASSERT_TRUE(c->stub()->ListJobs(&ctx, req, &resp).ok());
  EXPECT_EQ(resp.jobs_size(), 30);
  // The same view from the CLI through the pool's addresses: which daemon ran what.
  const std::string cli = std::string(METACHRON_CLI_PATH) + " list --server " + a->address() + "," + b->address() +
                          "," + c->address() + " 2>&1";
  std::string out;
  if (FILE* p = ::popen(cli.c_str(), "r")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    EXPECT_EQ(::pclose(p), 0) << out;
  }
  EXPECT_NE(out.find("DAEMON"), std::string::npos) << out;
  for (const auto& d : ran_on) EXPECT_NE(out.find(" " + d + " "), std::string::npos) << d << " missing in:\n" << out;
  // Results through another daemon than the one that ran them, byte for byte as in-process.
  for (int i : {0, 7, 29}) {
    const LocalRun local = run_local(tiny_spec(0.01, 0.002, 100 + i));
    grpc::Status status;
    expect_same_frames(stream_all(*b->stub(), names[i], 0, &status), local.frames);
    EXPECT_TRUE(status.ok()) << status.error_message();
    expect_same_summary(get_job(*c->stub(), names[i]).summary(), local.summary);
  }
}

TEST(PoolDaemons, AJobOfADaemonKilledOutrightIsFinishedByAnotherWithTheSameFrames) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_kill");
  TempDir dir;
  std::map<std::string, std::unique_ptr<Daemon>> pool;
  pool["a"] = pool_daemon(dir, db, "a");
  pool["b"] = pool_daemon(dir, db, "b");
  const v1::JobSpec spec = tiny_spec(0.4, 0.004, 11);  // ~100 frames, several seconds
  const std::string name = submit(*pool["a"]->stub(), spec).name();
  v1::Job job = wait_frames(*pool["a"]->stub(), name, 20);
  const std::string first_owner = job.daemon();
  ASSERT_TRUE(pool.count(first_owner)) << "Job.daemon '" << first_owner << "'";
  const std::string other = first_owner == "a" ? "b" : "a";
  // Frames streamed before the crash, through the survivor.
  std::vector<v1::Frame> before;
  {
    grpc::ClientContext ctx;
    v1::StreamFramesRequest req;
    req.set_name(name);
    auto reader = pool[other]->stub()->StreamFrames(&ctx, req);
    v1::Frame f;
    while (before.size() < 15 && reader->Read(&f)) before.push_back(f);
    ctx.TryCancel();
  }
  ASSERT_EQ(before.size(), 15u);
  pool[first_owner]->kill9();
  const auto killed_at = std::chrono::steady_clock::now();
  job = wait_ended(*pool[other]->stub(), name, 120s);
  ASSERT_EQ(job.state(), v1::SUCCEEDED) << job.error().message();
  EXPECT_EQ(job.daemon(), other);
  EXPECT_EQ(job.attempts(), 2u);
  // Taken over within the lease (2 s) plus a few seconds, then run to its end.
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  EXPECT_LT(took, 2.0 + 5.0 + job.progress().wall_time_s()) << "taken over late";
  const LocalRun local = run_local(spec);
  const auto after = stream_all(*pool[other]->stub(), name);
  expect_same_frames(after, local.frames);
  ASSERT_GE(after.size(), before.size());
  expect_same_frames(std::vector<v1::Frame>(after.begin(), after.begin() + before.size()), before);
  expect_same_summary(job.summary(), local.summary);
}

TEST(PoolDaemons, ADaemonStoppedWithSigtermReleasesItsJobToAnotherAtOnce) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_drain");
  TempDir dir;
  auto runner = pool_daemon(dir, db, "runner", {"--lease-s", "60"});  // a takeover may not wait for it
  const v1::JobSpec spec = tiny_spec(0.4, 0.004, 14);
  const std::string name = submit(*runner->stub(), spec).name();
  wait_frames(*runner->stub(), name, 10);
  auto heir = pool_daemon(dir, db, "heir");
  EXPECT_EQ(runner->terminate(), 0);
  const v1::Job job = wait_ended(*heir->stub(), name, 40s);  // well inside the 60-s lease
  ASSERT_EQ(job.state(), v1::SUCCEEDED) << job.error().message();
  EXPECT_EQ(job.daemon(), "heir");
  EXPECT_EQ(job.attempts(), 2u);
  const LocalRun local = run_local(spec);
  expect_same_frames(stream_all(*heir->stub(), name), local.frames);
  expect_same_summary(job.summary(), local.summary);
}

// A byte of a finished job's stored frame changed in the database: every daemon's stream ends
// with DATA_LOSS naming the frame after serving the frames before it, and the job records the
// loss (Job.data_loss), as the single daemon's store does; a changed frame is never a success.
TEST(PoolDaemons, AChangedFrameRowIsDataLossNotASuccess) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_corrupt");
  TempDir dir;
  auto a = pool_daemon(dir, db, "a"), b = pool_daemon(dir, db, "b");
  const std::string name = submit(*a->stub(), tiny_spec(0.02, 0.001, 15)).name();
  const v1::Job done = wait_ended(*a->stub(), name, 60s);
  ASSERT_EQ(done.state(), v1::SUCCEEDED) << done.error().message();
  ASSERT_TRUE(done.data_loss().empty());
  PGconn* c = PQconnectdb(db.c_str());
  ASSERT_EQ(PQstatus(c), CONNECTION_OK) << PQerrorMessage(c);
  PGresult* r = PQexec(c, "UPDATE frames SET record = overlay(record placing '\\xff'::bytea from 12 for 1) WHERE idx = 7");
  ASSERT_EQ(PQresultStatus(r), PGRES_COMMAND_OK) << PQerrorMessage(c);
  ASSERT_STREQ(PQcmdTuples(r), "1");
  PQclear(r);
  PQfinish(c);
  for (Daemon* d : {a.get(), b.get()}) {
    grpc::Status status;
    const auto frames = stream_all(*d->stub(), name, 0, &status);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::DATA_LOSS) << status.error_message();
    EXPECT_NE(status.error_message().find("frame 7 of"), std::string::npos) << status.error_message();
    EXPECT_EQ(frames.size(), 7u) << "the frames before the damaged one are served";
  }
  const v1::Job after = get_job(*b->stub(), name);
  EXPECT_NE(after.data_loss().find("frame 7 of"), std::string::npos) << after.data_loss();
  EXPECT_NE(after.data_loss().find("checksum"), std::string::npos) << after.data_loss();
  EXPECT_EQ(after.data_loss().find("frame 7 of"), after.data_loss().rfind("frame 7 of")) << "recorded once";
}

// Runs `sql` on the database; false with the server's message in `why`.
bool exec_sql(const std::string& db, const std::string& sql, std::string* why = nullptr) {
  PGconn* c = PQconnectdb(db.c_str());
  PGresult* r = PQexec(c, sql.c_str());
  const bool ok = PQresultStatus(r) == PGRES_COMMAND_OK;
  if (!ok && why) *why = PQerrorMessage(c);
  PQclear(r);
  PQfinish(c);
  return ok;
}

// A small tmpfs of the server's OS user (in a folder of its own under the system's temporary
// directory, which that user can reach), unmounted and removed when the test ends.
struct SmallDisk {
  std::string path;
  bool mounted = false;
  explicit SmallDisk(const char* size) {
    std::string pattern = (std::filesystem::temp_directory_path() / "metachron-disk-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) return;
    path = pattern;
    mounted = ::mount("tmpfs", path.c_str(), "tmpfs", 0, (std::string("size=") + size + ",mode=0700").c_str()) == 0;
    if (mounted && std::system(("chown postgres " + path).c_str()) != 0) mounted = false;
  }
  ~SmallDisk() {
    if (mounted) ::umount2(path.c_str(), MNT_DETACH);
    if (!path.empty()) ::rmdir(path.c_str());
  }
};

// The frames' table on a 256-KiB tablespace that fills while a job runs: the store answers
// "could not extend file: No space left on device" (SQLSTATE 53100), which no retry cures. The
// job FAILS with that reason after a few tries instead of retrying forever as if the store were
// unreachable (RUNNING, "ETA 0:03", a worker held); the frames the store took before it filled
// are kept, served and counted in the job's record; the daemon goes on to the next job.
TEST(PoolDaemons, AFullFramesTablespaceFailsTheJobWithTheReason) {
  METACHRON_NEED_POSTGRES();
  if (geteuid() != 0) GTEST_SKIP() << "needs root, to mount a small tmpfs for the full tablespace";
  const std::string db = fresh_database("pool_full");
  TempDir dir;
  SmallDisk disk("256k");
  ASSERT_TRUE(disk.mounted) << "cannot mount a tmpfs for the postgres user at " << disk.path;
  auto a = pool_daemon(dir, db, "a", {"--sync-interval-s", "0.02"});  // creates the schema; small batches
  std::string why;
  ASSERT_TRUE(exec_sql(db, "CREATE TABLESPACE pool_full_space LOCATION '" + disk.path + "'", &why)) << why;
  ASSERT_TRUE(exec_sql(db, "ALTER TABLE frames SET TABLESPACE pool_full_space", &why)) << why;
  const std::string name = submit(*a->stub(), tiny_spec(2.0, 0.0005, 16)).name();
  const v1::Job job = wait_ended(*a->stub(), name, 120s);
  EXPECT_EQ(job.state(), v1::FAILED);
  EXPECT_EQ(job.attempts(), 1u) << "the job was run again instead of failing";
  EXPECT_NE(job.error().message().find("53100"), std::string::npos) << job.error().message();
  EXPECT_NE(job.error().message().find("refused the job's data 3 times"), std::string::npos) << job.error().message();
  grpc::Status status;
  const auto kept = stream_all(*a->stub(), name, 0, &status);
  EXPECT_TRUE(status.ok()) << status.error_message();
  // What the store took before it filled (batches of the sync interval) is kept, and is what
  // the job's record says it has.
  EXPECT_GT(kept.size(), 0u) << "no batch fitted before the disk filled";
  EXPECT_EQ(static_cast<std::int64_t>(kept.size()), job.progress().frames());
  EXPECT_LT(kept.size(), 4001u);
  std::printf("[ pool ] full tablespace: FAILED after %zu stored frames: %s\n", kept.size(), job.error().message().c_str());
  // The tablespace back on the default disk: the daemon runs the next job.
  ASSERT_TRUE(exec_sql(db, "ALTER TABLE frames SET TABLESPACE pg_default", &why)) << why;
  const v1::Job next = wait_ended(*a->stub(), submit(*a->stub(), tiny_spec(0.01, 0.002, 17)).name(), 60s);
  EXPECT_EQ(next.state(), v1::SUCCEEDED) << next.error().message();
  exec_sql(db, "DROP TABLESPACE pool_full_space");
}

TEST(PoolDaemons, AStreamOnOneDaemonReceivesEveryFrameOfAJobRunningOnAnother) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_stream");
  TempDir dir;
  auto runner = pool_daemon(dir, db, "runner");
  const v1::JobSpec spec = tiny_spec(0.3, 0.003, 12);
  const std::string name = submit(*runner->stub(), spec).name();
  wait_frames(*runner->stub(), name, 1);  // running on `runner`: the other daemon starts only now
  auto reader = pool_daemon(dir, db, "reader");
  grpc::Status status;
  const auto frames = stream_all(*reader->stub(), name, 0, &status);
  EXPECT_TRUE(status.ok()) << status.error_message();
  expect_same_frames(frames, run_local(spec).frames);
  EXPECT_EQ(get_job(*reader->stub(), name).daemon(), "runner");
}

TEST(PoolDaemons, ACancelMadeOnOneDaemonStopsTheRunOnAnother) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_cancel");
  TempDir dir;
  auto runner = pool_daemon(dir, db, "runner");
  const std::string name = submit(*runner->stub(), tiny_spec(5.0, 0.01, 13)).name();  // over a minute
  wait_frames(*runner->stub(), name, 2);
  auto other = pool_daemon(dir, db, "other");
  grpc::ClientContext ctx;
  v1::CancelJobRequest req;
  req.set_name(name);
  v1::Job resp;
  ASSERT_TRUE(other->stub()->CancelJob(&ctx, req, &resp).ok());
  const v1::Job job = wait_ended(*other->stub(), name, 20s);
  EXPECT_EQ(job.state(), v1::CANCELLED);
  EXPECT_EQ(job.error().reason(), v1::JobError::CANCELLED_BY_USER);
  EXPECT_EQ(job.daemon(), "runner");
}

TEST(PoolDaemons, APostgresRestartUnderLoadLosesAndDuplicatesNothing) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_restart");
  TempDir dir;
  auto a = pool_daemon(dir, db, "a"), b = pool_daemon(dir, db, "b");
  auto stub = round_robin({a.get(), b.get()});
  std::vector<std::string> names;
  for (int i = 0; i < 6; ++i) names.push_back(submit(*stub, tiny_spec(0.15, 0.003, 200 + i)).name());
  wait_frames(*a->stub(), names[0], 5);
  ASSERT_TRUE(testing::pg_server().restart());
  for (int i = 0; i < 6; ++i) {
    // Reads are UNAVAILABLE while the server is down; the helpers retry until the deadline.
    v1::Job job;
    for (auto deadline = std::chrono::steady_clock::now() + 120s;;) {
      grpc::ClientContext ctx;
      v1::GetJobRequest req;
      req.set_name(names[i]);
      const grpc::Status s = a->stub()->GetJob(&ctx, req, &job);
      if (s.ok() && ended(job)) break;
      ASSERT_LT(std::chrono::steady_clock::now(), deadline) << names[i] << " did not end";
      std::this_thread::sleep_for(100ms);
    }
    ASSERT_EQ(job.state(), v1::SUCCEEDED) << job.name() << ": " << job.error().message();
    const LocalRun local = run_local(tiny_spec(0.15, 0.003, 200 + i));
    expect_same_frames(stream_all(*b->stub(), names[i]), local.frames);
    expect_same_summary(job.summary(), local.summary);
  }
}

// A store password stays out of what the daemon prints: a malformed --store is refused without
// echoing it, and a URL that carries one starts with a warning to move it to PGPASSWORD or a
// password file — which does not repeat it either (the throwaway server trusts every login,
// so the password is never checked).
TEST(PoolDaemons, AStorePasswordIsNeverPrinted) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_password");
  TempDir dir;
  try {
    pool_daemon(dir, "mysql://metachron:s3cret-pw@db.example/jobs", "bad");
    FAIL() << "a daemon started on a malformed --store";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--store"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("s3cret-pw"), std::string::npos) << e.what();
  }
  auto d = pool_daemon(dir, db + " password=s3cret-pw", "with-password");
  EXPECT_NE(d->log().find("carries a password"), std::string::npos) << d->log();
  EXPECT_EQ(d->log().find("s3cret-pw"), std::string::npos) << d->log();
}

// grpc.health.v1 of a daemon ("" and the Simulator service).
grpc::health::v1::HealthCheckResponse::ServingStatus health_of(const Daemon& d) {
  auto stub = grpc::health::v1::Health::NewStub(d.channel());
  grpc::health::v1::HealthCheckRequest req;
  grpc::health::v1::HealthCheckResponse resp;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 2s);
  if (!stub->Check(&ctx, req, &resp).ok()) return grpc::health::v1::HealthCheckResponse::UNKNOWN;
  return resp.status();
}

bool health_becomes(const Daemon& d, grpc::health::v1::HealthCheckResponse::ServingStatus want,
                    std::chrono::seconds within) {
  const auto until = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < until) {
    if (health_of(d) == want) return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

// Readiness follows the store: NOT_SERVING within seconds of PostgreSQL stopping, SERVING again
// once it is back, and the daemon then runs jobs as before.
TEST(PoolDaemons, HealthIsNotServingWhileTheStoreIsDown) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_health");
  TempDir dir;
  auto d = pool_daemon(dir, db, "d");
  using grpc::health::v1::HealthCheckResponse;
  ASSERT_EQ(health_of(*d), HealthCheckResponse::SERVING);
  ASSERT_TRUE(testing::pg_server().stop(false));
  EXPECT_TRUE(health_becomes(*d, HealthCheckResponse::NOT_SERVING, 10s)) << "still SERVING with the store down";
  ASSERT_TRUE(testing::pg_server().restart());  // started again (its stop finds it stopped)
  EXPECT_TRUE(health_becomes(*d, HealthCheckResponse::SERVING, 15s)) << d->log();
  const v1::Job job = wait_ended(*d->stub(), submit(*d->stub(), tiny_spec(0.01, 0.002, 18)).name(), 60s);
  EXPECT_EQ(job.state(), v1::SUCCEEDED) << job.error().message();
  EXPECT_NE(d->log().find("NOT_SERVING"), std::string::npos);
}

// A database that hangs (every PostgreSQL process stopped, its connections left open) makes the
// calls that need it fail within their deadline instead of holding the daemon: health answers at
// once and turns NOT_SERVING, every GetJob ends UNAVAILABLE, SIGTERM stops the daemon and a daemon
// starting meanwhile; once the database continues, the pool serves the job as before.
TEST(PoolDaemons, AHungStoreMakesCallsFailInsteadOfHangingTheDaemon) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_hung");
  TempDir dir;
  auto d = pool_daemon(dir, db, "d");
  const std::string name = wait_ended(*d->stub(), submit(*d->stub(), tiny_spec(0.01, 0.002, 21)).name(), 60s).name();
  using grpc::health::v1::HealthCheckResponse;
  ASSERT_TRUE(testing::pg_server().freeze());
  struct Thaw {  // whatever fails below, the server continues (its cleanup needs it)
    ~Thaw() { testing::pg_server().thaw(); }
  } thaw_at_exit;
  struct Call {
    grpc::StatusCode code = grpc::StatusCode::OK;
    double seconds = 0;
  };
  std::vector<Call> calls(6);
  std::vector<std::thread> threads;
  for (auto& call : calls)
    threads.emplace_back([&d, &name, &call] {
      auto stub = d->stub();
      v1::GetJobRequest req;
      req.set_name(name);
      v1::Job job;
      grpc::ClientContext ctx;
      ctx.set_deadline(std::chrono::system_clock::now() + 60s);
      const auto t0 = std::chrono::steady_clock::now();
      call.code = stub->GetJob(&ctx, req, &job).error_code();
      call.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    });
  std::this_thread::sleep_for(500ms);
  EXPECT_NE(health_of(*d), HealthCheckResponse::UNKNOWN) << "the health check did not answer within 2 s";
  EXPECT_TRUE(health_becomes(*d, HealthCheckResponse::NOT_SERVING, 15s)) << "still SERVING with the store hung";
  // A daemon starting meanwhile waits for the hung store (its connect timeout is 10 s): SIGTERM
  // well within that wait, whatever the GetJob calls above are doing.
  auto late = Daemon::starting(dir / "late", {"--store", db, "--daemon-name", "late", "--lease-s", "2"});
  std::this_thread::sleep_for(1s);
  ::kill(late->pid(), SIGTERM);
  EXPECT_EQ(late->exited_within(2s), std::optional<int>(0)) << "a daemon starting on the hung store ignored SIGTERM";
  EXPECT_NE(late->log().find("before the daemon was serving"), std::string::npos) << late->log();
  for (auto& t : threads) t.join();
  for (const auto& call : calls) {
    EXPECT_TRUE(call.code == grpc::StatusCode::UNAVAILABLE || call.code == grpc::StatusCode::DEADLINE_EXCEEDED)
        << "GetJob with the store hung: status " << call.code;
    EXPECT_LT(call.seconds, 20.0) << "GetJob waited for the hung store";
  }
  ::kill(d->pid(), SIGTERM);
  EXPECT_TRUE(d->exited_within(15s).has_value()) << "SIGTERM did not stop the daemon with the store hung";
  ASSERT_TRUE(testing::pg_server().thaw());
  auto again = pool_daemon(dir, db, "again");
  EXPECT_EQ(wait_ended(*again->stub(), name, 30s).state(), v1::SUCCEEDED);
}

std::string token_file(const TempDir& dir, const std::string& name, const std::string& token) {
  const std::string path = dir / name;
  std::ofstream(path) << token << "\n";
  return path;
}

// The expected start failure of a pool daemon, its message.
std::string refused_start(const TempDir& dir, const std::string& db, const std::string& name,
                          std::vector<std::string> extra) {
  try {
    pool_daemon(dir, db, name, std::move(extra));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << name << " started";
  return "";
}

// Auth is the pool's, not a daemon's: the first daemon records its settings, and one whose token
// or TLS differ refuses to start naming the difference (a daemon without the token would answer
// for every job of the pool); --adopt-pool-auth makes a daemon's settings the pool's.
TEST(PoolDaemons, ADaemonWithoutThePoolsTokenRefusesToJoin) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_auth");
  TempDir dir;
  const std::string t1 = token_file(dir, "t1", "s3cret-one"), t2 = token_file(dir, "t2", "s3cret-two");
  auto first = pool_daemon(dir, db, "first", {"--token-file", t1});
  EXPECT_NE(first->log().find("auth settings recorded"), std::string::npos) << first->log();
  const std::string none = refused_start(dir, db, "none", {});
  EXPECT_NE(none.find("--token-file: the pool's daemons require a bearer token; this one has none"), std::string::npos)
      << none;
  const std::string other = refused_start(dir, db, "other", {"--token-file", t2});
  EXPECT_NE(other.find("this daemon's token is not the pool's"), std::string::npos) << other;
  EXPECT_EQ(other.find("s3cret"), std::string::npos) << other;
  { auto same = pool_daemon(dir, db, "same", {"--token-file", t1}); }  // joins
  PGconn* c = PQconnectdb(db.c_str());
  PGresult* r = PQexec(c, "SELECT value FROM pool_settings WHERE key = 'auth'");
  ASSERT_EQ(PQntuples(r), 1);
  EXPECT_EQ(std::string(PQgetvalue(r, 0, 0)).find("s3cret"), std::string::npos) << "the token itself is stored";
  PQclear(r);
  PQfinish(c);
  first.reset();
  { auto adopting = pool_daemon(dir, db, "adopting", {"--adopt-pool-auth"}); }  // no token from now on
  const std::string with = refused_start(dir, db, "with", {"--token-file", t1});
  EXPECT_NE(with.find("the pool's daemons require no token; this one does"), std::string::npos) << with;
  { auto plain = pool_daemon(dir, db, "plain", {}); }
}

TEST(PoolDaemons, ADaemonRefusesAStoreWhoseSchemaIsNewerThanItKnows) {
  METACHRON_NEED_POSTGRES();
  const std::string db = fresh_database("pool_schema");
  TempDir dir;
  { auto first = pool_daemon(dir, db, "first"); }  // creates the schema
  PGconn* c = PQconnectdb(db.c_str());
  PQclear(PQexec(c, "INSERT INTO metachron_schema VALUES (999)"));
  PQfinish(c);
  try {
    pool_daemon(dir, db, "second");
    FAIL() << "a daemon started on a schema it does not know";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("version 999"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace metachron::test

// The CLI's daemon commands end to end: submit prints the job name alone, status/list --json
// print protobuf JSON, results writes the same files as `run` (and resumes a download that was
// killed), bad input exits 2 and an unreachable daemon 1, each with one line on stderr.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "spec/spec_io.h"
#include "tests/service/harness.h"

namespace metachron::test {
namespace {

using namespace std::chrono_literals;

struct Cli {
  int code;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

// `env`: NAME=value pairs the command runs with.
Cli cli(const TempDir& tmp, const std::string& args, const std::vector<std::pair<std::string, std::string>>& env = {}) {
  const std::string out = tmp / "cli.out", err = tmp / "cli.err";
  std::string prefix;
  for (const auto& [k, v] : env) prefix += k + "=" + quote(v) + " ";
  const int rc =
      std::system((prefix + quote(METACHRON_CLI_PATH) + " " + args + " >" + quote(out) + " 2>" + quote(err)).c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(out), slurp(err)};
}

std::string without_timing(const std::string& json) {  // wall time differs between runs
  std::stringstream in(json), out;
  for (std::string line; std::getline(in, line);)
    if (line.find("wall_seconds") == std::string::npos && line.find("us_per_node_step") == std::string::npos)
      out << line << "\n";
  return out.str();
}

TEST(ServiceCli, SubmitStatusListResultsMatchRun) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  const std::string spec_path = tmp / "spec.json";
  spec::save_spec_file(tiny_spec(0.03, 0.001), spec_path);
  const std::string server = " --server " + daemon.address();

  Cli sub = cli(tmp, "submit " + quote(spec_path) + server + " --set solver.seed=21");
  ASSERT_EQ(sub.code, 0) << sub.err;
  ASSERT_EQ(sub.out.rfind("jobs/", 0), 0u) << sub.out;
  const std::string job = sub.out.substr(0, sub.out.find('\n'));
  EXPECT_EQ(sub.out, job + "\n");  // the name alone: job=$(metachron submit ...) works

  Cli watch = cli(tmp, "status " + job + server + " --watch");
  EXPECT_EQ(watch.code, 0) << watch.err;
  Cli status = cli(tmp, "status " + job + server + " --json");
  ASSERT_EQ(status.code, 0) << status.err;
  v1::Job parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(status.out, &parsed).ok()) << status.out;
  EXPECT_EQ(parsed.state(), v1::SUCCEEDED);
  Cli list = cli(tmp, "list --json --state succeeded" + server);
  ASSERT_EQ(list.code, 0) << list.err;
  v1::ListJobsResponse jobs;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(list.out, &jobs).ok()) << list.out;
  ASSERT_EQ(jobs.jobs_size(), 1);
  EXPECT_EQ(jobs.jobs(0).name(), job);

  Cli res = cli(tmp, "results " + job + server + " --out " + quote(tmp / "remote"));
  ASSERT_EQ(res.code, 0) << res.err;
  Cli run = cli(tmp, "run " + quote(spec_path) + " --set solver.seed=21 --quiet --out " + quote(tmp / "local"));
  ASSERT_EQ(run.code, 0) << run.err;
  for (const char* f : {"tips.csv", "friction.csv", "centroid.csv"}) {
    const std::string a = slurp(tmp / ("remote/" + std::string(f))), b = slurp(tmp / ("local/" + std::string(f)));
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between results and run";
  }
  EXPECT_EQ(without_timing(slurp(tmp / "remote/summary.json")), without_timing(slurp(tmp / "local/summary.json")));
  EXPECT_TRUE(std::filesystem::exists(tmp / "remote/spec.json"));
  // Full-state frames (every 5th): the same VTK files for ParaView.
  int vtk_files = 0;
  for (const auto& e : std::filesystem::directory_iterator(tmp / "local/vtk")) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(slurp(e.path().string()) == slurp(tmp / ("remote/vtk/" + name))) << name;
    ++vtk_files;
  }
  EXPECT_EQ(vtk_files, 8);  // frames 0, 5, ..., 30 and frames.pvd
  // Run again into the same directory: nothing left to fetch, same files.
  EXPECT_EQ(cli(tmp, "results " + job + server + " --out " + quote(tmp / "remote")).code, 0);
  EXPECT_TRUE(slurp(tmp / "remote/tips.csv") == slurp(tmp / "local/tips.csv"));
}

// solver.replicas: each replica's folder holds the files of a plain run with its seed, byte for
// byte; replicas.json lists every replica's crawl and their scatter; a resumed replicas folder
// finishes the replicas that were stopped and leaves the finished ones alone; the daemon refuses
// replicas naming the field.
TEST(ServiceCli, RunReplicasAreTheRunsOfTheirSeeds) {
  TempDir tmp;
  const std::string spec_path = tmp / "spec.json";
  spec::save_spec_file(tiny_spec(0.02, 0.001, 40), spec_path);
  Cli reps = cli(tmp, "run " + quote(spec_path) + " --set solver.replicas=4 --threads 2 --out " + quote(tmp / "reps"));
  ASSERT_EQ(reps.code, 0) << reps.err;
  EXPECT_NE(reps.out.find("replicas: 4 runs with seeds 40..43"), std::string::npos) << reps.out;
  for (int seed : {40, 41, 42, 43}) {
    const std::string one = tmp / ("one" + std::to_string(seed));
    ASSERT_EQ(cli(tmp, "run " + quote(spec_path) + " --set solver.seed=" + std::to_string(seed) + " --quiet --out " +
                           quote(one)).code, 0);
    const std::string rep = tmp / ("reps/seed-" + std::to_string(seed));
    for (const char* f : {"tips.csv", "friction.csv", "centroid.csv"}) {
      EXPECT_FALSE(slurp(one + "/" + f).empty()) << f;
      EXPECT_TRUE(slurp(one + "/" + f) == slurp(rep + "/" + f)) << f << " of seed " << seed << " differs";
    }
    EXPECT_EQ(without_timing(slurp(one + "/summary.json")), without_timing(slurp(rep + "/summary.json")));
  }
  EXPECT_NE(slurp(tmp / "reps/seed-40/tips.csv"), slurp(tmp / "reps/seed-41/tips.csv")) << "the seeds must differ";
  google::protobuf::Struct summary;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(slurp(tmp / "reps/replicas.json"), &summary).ok());
  EXPECT_TRUE(summary.fields().at("complete").bool_value());
  const auto& tip = summary.fields().at("figures").struct_value().fields().at("wall_seconds").struct_value().fields();
  EXPECT_EQ(tip.at("n").number_value(), 4);
  EXPECT_EQ(tip.at("values").list_value().values_size(), 4);
  EXPECT_TRUE(tip.at("standard_error").has_number_value());

  // Stopped: one replica after a checkpoint (its summary removed, as a kill leaves it), one
  // before its first (no checkpoint either), and one never begun (no folder).
  std::filesystem::remove(tmp / "reps/seed-41/summary.json");
  std::filesystem::remove(tmp / "reps/seed-42/summary.json");
  std::filesystem::remove(tmp / "reps/seed-42/checkpoint.bin");
  std::filesystem::remove_all(tmp / "reps/seed-43");
  const std::string kept = slurp(tmp / "reps/seed-40/summary.json");
  Cli resumed = cli(tmp, "run --resume " + quote(tmp / "reps"));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(slurp(tmp / "reps/seed-40/summary.json"), kept) << "a finished replica is left alone";
  for (int seed : {41, 42, 43})
    EXPECT_TRUE(slurp(tmp / ("one" + std::to_string(seed) + "/tips.csv")) ==
                slurp(tmp / ("reps/seed-" + std::to_string(seed) + "/tips.csv")))
        << seed;
  EXPECT_NE(slurp(tmp / "reps/replicas.json").find("\"complete\": true"), std::string::npos);

  // Without noise every replica would be the same run: refused, naming the field.
  Cli same = cli(tmp, "run " + quote(spec_path) + " --set solver.replicas=3 --set solver.temperature_j=0 --out " +
                          quote(tmp / "same"));
  EXPECT_EQ(same.code, 2);
  EXPECT_NE(same.err.find("solver.replicas"), std::string::npos) << same.err;
  Daemon daemon(tmp / "data");
  Cli sub = cli(tmp, "submit " + quote(spec_path) + " --server " + daemon.address() + " --set solver.replicas=3");
  EXPECT_EQ(sub.code, 2) << sub.out;
  EXPECT_NE(sub.err.find("solver.replicas"), std::string::npos) << sub.err;
}

// `run --resume DIR` after a kill -9 (partial lines past the checkpoint, no summary): the same
// files, byte for byte, as the run that was never stopped; a finished run is left alone.
TEST(ServiceCli, RunResumesFromItsLastCheckpoint) {
  TempDir tmp;
  const std::string spec_path = tmp / "spec.json";
  spec::save_spec_file(tiny_spec(0.4, 0.001), spec_path);
  const std::string common = "run " + quote(spec_path) + " --checkpoint-every 0.01 --quiet --out ";
  Cli whole = cli(tmp, common + quote(tmp / "whole"));
  ASSERT_EQ(whole.code, 0) << whole.err;
  // Killed once its second checkpoint is on disk.
  const std::string dir = tmp / "killed";
  const std::string script = "(" + quote(METACHRON_CLI_PATH) + " " + common + quote(dir) +
                             " & p=$!; n=0; while [ \"$n\" -lt 2 ] && kill -0 $p 2>/dev/null; do "
                             "[ -f " + quote(dir + "/checkpoint.bin") + " ] && n=$((n+1)); sleep 0.3; done; "
                             "kill -9 $p; wait $p) >/dev/null 2>&1";
  std::system(script.c_str());
  ASSERT_FALSE(std::filesystem::exists(dir + "/summary.json")) << "the run finished before it was killed";
  Cli resumed = cli(tmp, "run --resume " + quote(dir) + " --quiet");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  for (const char* f : {"tips.csv", "friction.csv", "centroid.csv", "vtk/frames.pvd", "vtk/frame_000400.vtu"})
    EXPECT_TRUE(slurp(tmp / ("whole/" + std::string(f))) == slurp(dir + "/" + f)) << f << " differs after the resume";
  EXPECT_EQ(without_timing(slurp(tmp / "whole/summary.json")), without_timing(slurp(dir + "/summary.json")));
  Cli again = cli(tmp, "run --resume " + quote(dir));
  EXPECT_EQ(again.code, 0);
  EXPECT_NE(again.out.find("finished already"), std::string::npos) << again.out;
  // Not a run directory, or a damaged checkpoint: exit 2 with one line naming the file.
  EXPECT_EQ(cli(tmp, "run --resume " + quote(tmp / "nowhere")).code, 2);
  std::filesystem::remove(dir + "/summary.json");
  {
    std::fstream f(dir + "/checkpoint.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  Cli damaged = cli(tmp, "run --resume " + quote(dir));
  EXPECT_EQ(damaged.code, 2);
  EXPECT_NE(damaged.err.find("checkpoint.bin"), std::string::npos) << damaged.err;
}

// `run --resume DIR --set solver.duration_s=S` extends a finished run from its last checkpoint:
// the files of a run of S seconds from the start. Any other --set, or an end before the
// checkpoint, is refused naming the field.
TEST(ServiceCli, RunResumeExtendsAFinishedRun) {
  TempDir tmp;
  const std::string spec_path = tmp / "spec.json";
  spec::save_spec_file(tiny_spec(0.3, 0.001), spec_path);
  const std::string common = "run " + quote(spec_path) + " --checkpoint-every 0.01 --quiet ";
  Cli longer = cli(tmp, common + "--set solver.duration_s=0.45 --out " + quote(tmp / "longer"));
  ASSERT_EQ(longer.code, 0) << longer.err;
  const std::string dir = tmp / "extended";
  Cli shorter = cli(tmp, common + "--out " + quote(dir));
  ASSERT_EQ(shorter.code, 0) << shorter.err;
  Cli other = cli(tmp, "run --resume " + quote(dir) + " --set field.magnitude_t=0.01");
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("solver.duration_s"), std::string::npos) << other.err;
  Cli before = cli(tmp, "run --resume " + quote(dir) + " --set solver.duration_s=0.1");
  EXPECT_EQ(before.code, 2);
  EXPECT_NE(before.err.find("solver.duration_s"), std::string::npos) << before.err;
  EXPECT_NE(before.err.find("checkpoint"), std::string::npos) << before.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json")) << "a refused extension must leave the run as it was";

  Cli extended = cli(tmp, "run --resume " + quote(dir) + " --set solver.duration_s=0.45");
  ASSERT_EQ(extended.code, 0) << extended.err;
  EXPECT_NE(extended.out.find("extended from 0.3 to 0.45 s"), std::string::npos) << extended.out;
  const auto at = extended.out.find("at t = ");  // from the shorter run's last checkpoint, not from 0
  ASSERT_NE(at, std::string::npos) << extended.out;
  EXPECT_GT(std::atof(extended.out.c_str() + at + 7), 0.25) << extended.out;
  for (const char* f : {"tips.csv", "friction.csv", "centroid.csv", "spec.json"})
    EXPECT_TRUE(slurp(tmp / ("longer/" + std::string(f))) == slurp(dir + "/" + f)) << f << " differs after the extension";
  EXPECT_EQ(without_timing(slurp(tmp / "longer/summary.json")), without_timing(slurp(dir + "/summary.json")));
  EXPECT_NE(cli(tmp, "run --resume " + quote(dir)).out.find("finished already"), std::string::npos);
}

TEST(ServiceCli, ResultsResumesAKilledDownload) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  const std::string server = " --server " + daemon.address();
  auto stub = daemon.stub();
  // Long enough (about 30 s) that the killed download is certainly mid-job; cancelled below.
  const v1::Job job = submit(*stub, tiny_spec(2.0, 0.001, 31));
  wait_frames(*stub, job.name(), 10);
  // `results` follows the running job; kill it part-way, as a lost terminal would.
  const std::string out = tmp / "dl";
  const pid_t pid = fork();
  if (pid == 0) {
    execl(METACHRON_CLI_PATH, METACHRON_CLI_PATH, "results", job.name().c_str(), "--server", daemon.address().c_str(),
          "--out", out.c_str(), "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(400ms);
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
  EXPECT_GT(std::filesystem::file_size(out + "/.frames"), 8u) << "frames arrived before the kill";
  grpc::ClientContext ctx;
  v1::CancelJobRequest cancel;
  cancel.set_name(job.name());
  v1::Job cancelled;
  ASSERT_TRUE(stub->CancelJob(&ctx, cancel, &cancelled).ok());
  const std::int64_t frames = wait_ended(*stub, job.name()).progress().frames();
  // The second `results` fetches the rest: every frame once, in order.
  Cli res = cli(tmp, "results " + job.name() + server + " --out " + quote(out));
  ASSERT_EQ(res.code, 0) << res.err;
  std::stringstream centroid(slurp(out + "/centroid.csv"));
  std::string line;
  std::getline(centroid, line);  // header
  int n = 0;
  while (std::getline(centroid, line)) {
    EXPECT_EQ(line.substr(0, line.find(',')), std::to_string(n)) << line;
    ++n;
  }
  EXPECT_EQ(n, frames);
  EXPECT_TRUE(std::filesystem::exists(out + "/summary.json"));  // a cancelled job has one too
  // Another job's results are not mixed into this directory.
  const v1::Job other = submit(*stub, tiny_spec(0.005, 0.001, 32));
  Cli clash = cli(tmp, "results " + other.name() + server + " --out " + quote(out));
  EXPECT_EQ(clash.code, 2);
  EXPECT_NE(clash.err.find("holds the results of"), std::string::npos) << clash.err;
}

// --progress=log, off a terminal: a line at the start and one at the end (100 %); --progress
// with an unknown mode is a usage error.
TEST(ServiceCli, ProgressLogWorksOffATerminal) {
  TempDir tmp;
  spec::save_spec_file(tiny_spec(0.01, 0.001), tmp / "spec.json");
  Cli run = cli(tmp, "run " + quote(tmp / "spec.json") + " --out " + quote(tmp / "out") + " --progress=log");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(run.err.find("\033["), std::string::npos) << "terminal codes in a log";
  EXPECT_NE(run.err.find("progress "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("progress 100.0 %"), std::string::npos) << run.err;
  // The compile phase before the run: one line when it starts, one with its time and sizes.
  EXPECT_LT(run.err.find("compiling the model"), run.err.find("compiled in ")) << run.err;
  EXPECT_LT(run.err.find("compiled in "), run.err.find("progress ")) << run.err;
  EXPECT_NE(run.err.find(" nodes, "), std::string::npos) << run.err;
  // results follows a job with progress lines too.
  Daemon daemon(tmp / "data");
  const std::string job = submit(*daemon.stub(), tiny_spec(0.01, 0.001)).name();
  Cli got = cli(tmp, "results " + job + " --out " + quote(tmp / "got") + " --server " + daemon.address() +
                         " --progress log");
  ASSERT_EQ(got.code, 0) << got.err;
  EXPECT_NE(got.err.find("results " + job + ": frame "), std::string::npos) << got.err;
  EXPECT_NE(got.err.find("results " + job + ": 11 frames downloaded"), std::string::npos) << got.err;
  Cli bad = cli(tmp, "run " + quote(tmp / "spec.json") + " --out " + quote(tmp / "out") + " --progress=fancy");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("auto, bar, log or none"), std::string::npos) << bad.err;
}

// The printout says what matters for the run: the explicit step against its stability limit,
// for the implicit solver (which picks its own steps) no such limit; no crawl for a clamped cilium.
TEST(ServiceCli, AnImplicitRunPrintsNoExplicitStabilityMargin) {
  TempDir tmp;
  spec::save_spec_file(tiny_spec(0.01, 0.001), tmp / "spec.json");
  Cli expl = cli(tmp, "run " + quote(tmp / "spec.json") + " --out " + quote(tmp / "e") + " --progress=none");
  ASSERT_EQ(expl.code, 0) << expl.err;
  EXPECT_NE(expl.out.find("x margin"), std::string::npos) << expl.out;
  // A clamped cilium bends in place: no crawl speed is printed for it.
  EXPECT_NE(expl.out.find("clamped: it bends in place"), std::string::npos) << expl.out;
  EXPECT_EQ(expl.out.find("per field cycle"), std::string::npos) << expl.out;
  Cli impl = cli(tmp, "run " + quote(tmp / "spec.json") + " --out " + quote(tmp / "i") +
                          " --progress=none --set solver.method=IMPLICIT --set solver.temperature_j=0 "
                          "--set solver.time_step_s=0");
  ASSERT_EQ(impl.code, 0) << impl.err;
  EXPECT_EQ(impl.out.find("margin"), std::string::npos) << impl.out;
  EXPECT_EQ(impl.out.find("stable limit"), std::string::npos) << impl.out;
  EXPECT_NE(impl.out.find("us on average (implicit-euler"), std::string::npos) << impl.out;
  // A maximum implicit step far above the explicit limit is no warning either.
  Cli big = cli(tmp, "run " + quote(tmp / "spec.json") + " --out " + quote(tmp / "b") +
                         " --progress=none --set solver.method=IMPLICIT --set solver.temperature_j=0 "
                         "--set solver.time_step_s=0.001");
  ASSERT_EQ(big.code, 0) << big.err;
  EXPECT_EQ(big.err.find("stability limit"), std::string::npos) << big.err;
}

// --cycles N: whole field cycles after the field's start, whatever the period; the decks' files
// are found by --decks as everything else finds them, and the CLI says where.
TEST(ServiceCli, CyclesSetTheDurationAndDecksSayWhereTheyAre) {
  TempDir tmp;
  Cli two = cli(tmp, "preset rolling --cycles 2");
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_NE(two.out.find("\"duration_s\": 24.3009600384"), std::string::npos) << two.out.substr(0, 2000);
  Cli zero = cli(tmp, "preset rolling --cycles 0");
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.err.find("--cycles: '0' must be a whole number"), std::string::npos) << zero.err;
  spec::JobSpec still = tiny_spec(0.01, 0.001);
  still.mutable_field()->set_rotation_rate_deg_per_s(0);
  spec::save_spec_file(still, tmp / "still.json");
  Cli no_rate = cli(tmp, "run " + quote(tmp / "still.json") + " --cycles 1 --out " + quote(tmp / "o"));
  EXPECT_EQ(no_rate.code, 2);
  EXPECT_NE(no_rate.err.find("--cycles needs a field that turns"), std::string::npos) << no_rate.err;
  // With METACHRON_REFERENCE_DIR naming a folder without the decks, --decks says it looked there
  // (and then uses the next place that has them, or fails naming every place).
  Cli decks = cli(tmp, "preset crawl-anti-6d --decks", {{"METACHRON_REFERENCE_DIR", std::string(tmp / "none")}});
  EXPECT_NE(decks.err.find(std::string(tmp / "none") + " (METACHRON_REFERENCE_DIR)"), std::string::npos) << decks.err;
  EXPECT_TRUE(decks.code == 0 || decks.err.find("scripts/fetch-reference.sh") != std::string::npos) << decks.err;
}

TEST(ServiceCli, ErrorsAreOneLineWithExitCodes) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  const std::string server = " --server " + daemon.address();
  v1::JobSpec bad = tiny_spec(0.01, 0.001);
  bad.mutable_field()->set_magnitude_t(-3);
  spec::save_spec_file(bad, tmp / "bad.json");
  auto one_line = [](const std::string& s) { return !s.empty() && s.find('\n') == s.size() - 1; };

  // The daemon's validation: exit 2, the field path in one line.
  Cli invalid = cli(tmp, "submit " + quote(tmp / "bad.json") + server);
  EXPECT_EQ(invalid.code, 2);
  EXPECT_NE(invalid.err.find("field.magnitude_t"), std::string::npos) << invalid.err;
  EXPECT_TRUE(one_line(invalid.err)) << invalid.err;

  v1::JobSpec unbounded = tiny_spec(0.01, 0.001);
  unbounded.mutable_solver()->set_duration_s(5000);
  spec::save_spec_file(unbounded, tmp / "long.json");
  Cli limit = cli(tmp, "submit " + quote(tmp / "long.json") + server);
  EXPECT_EQ(limit.code, 1);  // the spec is fine; this daemon will not run it
  EXPECT_NE(limit.err.find("solver.duration_s"), std::string::npos) << limit.err;
  EXPECT_TRUE(one_line(limit.err)) << limit.err;

  spec::save_spec_file(tiny_spec(0.01, 0.001), tmp / "ok.json");
  Cli bad_set = cli(tmp, "submit " + quote(tmp / "ok.json") + server + " --set field.magnitude_t=-1");
  EXPECT_EQ(bad_set.code, 2);
  EXPECT_NE(bad_set.err.find("field.magnitude_t"), std::string::npos) << bad_set.err;

  Cli unknown = cli(tmp, "status jobs/000000000000" + server);
  EXPECT_EQ(unknown.code, 2);
  EXPECT_NE(unknown.err.find("not found"), std::string::npos) << unknown.err;
  EXPECT_TRUE(one_line(unknown.err)) << unknown.err;

  Cli malformed = cli(tmp, "cancel 'Not A Job'" + server);
  EXPECT_EQ(malformed.code, 2);
  EXPECT_TRUE(one_line(malformed.err)) << malformed.err;

  Cli unreachable = cli(tmp, "list --server 127.0.0.1:1");
  EXPECT_EQ(unreachable.code, 1);
  EXPECT_NE(unreachable.err.find("cannot reach metachrond"), std::string::npos) << unreachable.err;
  EXPECT_TRUE(one_line(unreachable.err)) << unreachable.err;

  Cli no_out = cli(tmp, "results jobs/000000000000" + server);
  EXPECT_EQ(no_out.code, 2);
  EXPECT_NE(no_out.err.find("--out"), std::string::npos);
}

}  // namespace
}  // namespace metachron::test

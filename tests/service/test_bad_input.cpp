// Bad requests get the right status code and a message naming the field; nothing crashes the
// daemon. Table-driven over malformed specs, then names, pages, tokens and limits.
#include <grpcpp/impl/client_unary_call.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <future>
#include <fstream>
#include <iterator>
#include <sys/wait.h>

#include "tests/common/reference_dir.h"
#include "tests/service/harness.h"

namespace metachron::test {
namespace {

using namespace std::chrono_literals;

grpc::Status try_submit(v1::Simulator::Stub& stub, const v1::JobSpec& spec, const std::string& rid = "",
                        v1::Job* out = nullptr) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 60s);
  v1::SubmitJobRequest req;
  *req.mutable_spec() = spec;
  req.set_request_id(rid);
  v1::Job job;
  const grpc::Status s = stub.SubmitJob(&ctx, req, &job);
  if (out) *out = job;
  return s;
}

v1::JobSpec carpet_spec() {
  v1::JobSpec s = tiny_spec(0.01, 0.001);
  auto* c = s.mutable_geometry()->mutable_carpet();
  c->set_cilia_count(3);
  c->set_cilium_length_m(0.004);
  c->set_cilium_diameter_m(0.0008);
  c->set_pitch_m(0.004);
  c->set_substrate_thickness_m(0.0008);
  c->set_substrate_width_m(0.004);
  c->set_substrate_margin_m(0.002);
  c->set_mesh_size_m(0.0004);
  return s;
}

struct Case {
  const char* name;
  std::function<void(v1::JobSpec&)> mutate;
  grpc::StatusCode code;
  const char* path;  // must appear in the message
};

TEST(ServiceBadInput, MalformedSpecsAreRejectedWithTheFieldPath) {
  TempDir tmp;
  Daemon daemon(tmp / "data", {"--max-nodes", "5000", "--max-duration-s", "100", "--max-frames", "10000",
                               "--max-content-bytes", "1048576"});
  auto stub = daemon.stub();
  const double nan = std::nan("");
  const std::vector<Case> cases = {
      {"missing geometry", [](v1::JobSpec& s) { s.clear_geometry(); }, grpc::StatusCode::INVALID_ARGUMENT, "geometry"},
      {"missing duration", [](v1::JobSpec& s) { s.mutable_solver()->clear_duration_s(); },
       grpc::StatusCode::INVALID_ARGUMENT, "solver.duration_s"},
      {"wrong list length",
       [](v1::JobSpec& s) {
         s = carpet_spec();
         auto* l = s.mutable_magnetization()->mutable_per_cilium_deg();
         l->add_values()->set_number_value(90);
         l->add_values()->set_number_value(0);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "magnetization.per_cilium_deg"},
      {"NaN", [&](v1::JobSpec& s) { s.mutable_field()->set_magnitude_t(nan); }, grpc::StatusCode::INVALID_ARGUMENT,
       "field.magnitude_t"},
      {"infinite vector component",
       [](v1::JobSpec& s) { s.mutable_geometry()->mutable_placement_offset_m()->set_z(INFINITY); },
       grpc::StatusCode::INVALID_ARGUMENT, "geometry.placement_offset_m.z"},
      {"negative modulus", [](v1::JobSpec& s) { s.mutable_materials()->mutable_cilia()->set_shear_modulus_pa(-1); },
       grpc::StatusCode::INVALID_ARGUMENT, "materials.cilia.shear_modulus_pa"},
      {"absurd cilia count",
       [](v1::JobSpec& s) {
         s = carpet_spec();
         s.mutable_geometry()->mutable_carpet()->set_cilia_count(4000000000u);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "geometry.carpet.cilia_count"},
      {"absurd mesh",
       [](v1::JobSpec& s) {
         s.mutable_geometry()->mutable_single_cilium()->set_length_m(0.9);
         s.mutable_geometry()->mutable_single_cilium()->set_mesh_size_m(0.00004);
       },
       grpc::StatusCode::INVALID_ARGUMENT, "geometry.single_cilium"},
      {"mesh above the daemon's node limit",
       [](v1::JobSpec& s) { s.mutable_geometry()->mutable_single_cilium()->set_mesh_size_m(0.00005); },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "--max-nodes"},
      {"absurd duration", [](v1::JobSpec& s) { s.mutable_solver()->set_duration_s(1e300); },
       grpc::StatusCode::INVALID_ARGUMENT, "solver.duration_s"},
      {"duration above the daemon's limit", [](v1::JobSpec& s) { s.mutable_solver()->set_duration_s(500); },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "solver.duration_s"},
      {"too many frames", [](v1::JobSpec& s) { s.mutable_output()->set_frame_interval_s(1e-6); },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "output.frame_interval_s"},
      {"unknown enum", [](v1::JobSpec& s) { s.mutable_solver()->set_method(static_cast<v1::Solver::Method>(42)); },
       grpc::StatusCode::INVALID_ARGUMENT, "solver.method"},
      {"unknown contact model",
       [](v1::JobSpec& s) {
         s.mutable_contact()->mutable_wall()->set_enabled(true);
         s.mutable_contact()->mutable_wall()->set_normal_model(static_cast<v1::Contact::NormalModel>(-3));
       },
       grpc::StatusCode::INVALID_ARGUMENT, "contact.wall.normal_model"},
      {"huge content",
       [](v1::JobSpec& s) { s.mutable_geometry()->mutable_lammps_data()->set_content(std::string(2 << 20, 'x')); },
       grpc::StatusCode::RESOURCE_EXHAUSTED, "geometry.lammps_data.content"},
      {"garbage content",
       [](v1::JobSpec& s) {
         s.mutable_geometry()->mutable_lammps_data()->set_content("not a LAMMPS data file\n\x01\x02");
       },
       grpc::StatusCode::INVALID_ARGUMENT, "geometry.lammps_data"},
      {"data path without --allowed-data-dir",
       [](v1::JobSpec& s) { s.mutable_geometry()->mutable_lammps_data()->set_path("/etc/passwd"); },
       grpc::StatusCode::INVALID_ARGUMENT, "geometry.lammps_data.path"},
      {"absurd thread count", [](v1::JobSpec& s) { s.mutable_solver()->set_threads(1000); },
       grpc::StatusCode::INVALID_ARGUMENT, "solver.threads"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    v1::JobSpec spec = tiny_spec(0.01, 0.001);
    c.mutate(spec);
    const grpc::Status s = try_submit(*stub, spec);
    EXPECT_EQ(s.error_code(), c.code) << s.error_message();
    EXPECT_NE(s.error_message().find(c.path), std::string::npos) << s.error_message();
    EXPECT_EQ(s.error_message().find('\n'), std::string::npos) << "one line: " << s.error_message();
  }
  // Several problems at once: all of them, each with its path.
  v1::JobSpec many = tiny_spec(0.01, 0.001);
  many.mutable_field()->set_magnitude_t(-1);
  many.mutable_materials()->mutable_cilia()->set_density_kg_m3(nan);
  const grpc::Status s = try_submit(*stub, many);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("field.magnitude_t"), std::string::npos) << s.error_message();
  EXPECT_NE(s.error_message().find("materials.cilia.density_kg_m3"), std::string::npos) << s.error_message();

  // A request id must be printable.
  EXPECT_EQ(try_submit(*stub, tiny_spec(0.01, 0.001), "has space").error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // Still serving after all of that.
  EXPECT_NO_THROW(submit(*stub, tiny_spec(0.005, 0.001)));
}

// Budgets (issue: a ~264-GB job and a 1e-12-s step were accepted): the stored frames' estimated
// size against --max-job-bytes, fixed explicit steps against --max-steps, an automatic step that
// gives too many steps once compiled, and an attempt's wall time; constraint lists are capped.
TEST(ServiceBadInput, JobsBeyondTheStorageStepAndWallBudgetsAreRefused) {
  TempDir tmp;
  Daemon daemon(tmp / "data", {"--max-job-bytes", "1000000", "--max-steps", "400000", "--max-job-wall-s", "1"});
  auto stub = daemon.stub();
  // 187 nodes, full state every frame: 1001 frames of ~5 kB are ~5 MB > 1 MB.
  v1::JobSpec big = tiny_spec(1.0, 0.001);
  big.mutable_output()->set_full_state_every(1);
  grpc::Status s = try_submit(*stub, big);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
  EXPECT_NE(s.error_message().find("output.full_state_every"), std::string::npos) << s.error_message();
  EXPECT_NE(s.error_message().find("--max-job-bytes"), std::string::npos) << s.error_message();

  v1::JobSpec tiny_step = tiny_spec(0.0005, 0.0001);
  tiny_step.mutable_solver()->set_time_step_s(1e-12);
  s = try_submit(*stub, tiny_step);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
  EXPECT_NE(s.error_message().find("solver.time_step_s"), std::string::npos) << s.error_message();
  EXPECT_NE(s.error_message().find("--max-steps"), std::string::npos) << s.error_message();

  v1::JobSpec boxes = tiny_spec(0.01, 0.001);
  for (int i = 0; i < 1001; ++i) boxes.mutable_constraints()->add_clamped()->mutable_max_m()->set_z(1e-3);
  s = try_submit(*stub, boxes);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  EXPECT_NE(s.error_message().find("constraints.clamped: 1001 boxes; at most 1000"), std::string::npos)
      << s.error_message();

  // The automatic step (a few us for this cilium) over 2 s: more than 4e5 steps, found once compiled.
  const v1::Job automatic = submit(*stub, tiny_spec(2.0, 0.01));
  v1::Job done = wait_ended(*stub, automatic.name());
  EXPECT_EQ(done.state(), v1::FAILED);
  EXPECT_EQ(done.error().reason(), v1::JobError::LIMIT_EXCEEDED);
  EXPECT_NE(done.error().message().find("--max-steps"), std::string::npos) << done.error().message();

  // Within the step budget, but longer than the 1-s wall limit: FAILED, its frames kept.
  v1::JobSpec slow = tiny_spec(0.15, 0.001);
  slow.mutable_solver()->set_time_step_s(5e-7);  // 3e5 steps at ~25k steps per wall second
  const v1::Job walled = submit(*stub, slow);
  done = wait_ended(*stub, walled.name());
  EXPECT_EQ(done.state(), v1::FAILED);
  EXPECT_EQ(done.error().reason(), v1::JobError::LIMIT_EXCEEDED);
  EXPECT_NE(done.error().message().find("--max-job-wall-s"), std::string::npos) << done.error().message();
  EXPECT_GT(done.progress().frames(), 0);
  EXPECT_EQ(static_cast<std::int64_t>(stream_all(*stub, walled.name()).size()), done.progress().frames());
}

// Requests that do not parse as their message (issue: INTERNAL with an empty message): a string
// that is not UTF-8, messages nested 60 deep. INVALID_ARGUMENT naming the message, and the
// daemon goes on serving.
TEST(ServiceBadInput, UnparseableRequestsAreInvalidArgumentWithAMessage) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  auto channel = daemon.channel();
  auto raw_call = [&](const char* method, const std::string& bytes) {
    grpc::Slice slice(bytes);
    grpc::ByteBuffer request(&slice, 1), response;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    return grpc::internal::BlockingUnaryCall<grpc::ByteBuffer, grpc::ByteBuffer>(
        channel.get(), grpc::internal::RpcMethod(method, grpc::internal::RpcMethod::NORMAL_RPC), &ctx, request,
        &response);
  };
  // SubmitJobRequest.request_id (field 2) and GetJobRequest.name (field 1), not UTF-8.
  grpc::Status s = raw_call("/metachron.v1.Simulator/SubmitJob", std::string("\x12\x02\xff\xfe", 4));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  EXPECT_NE(s.error_message().find("not a valid metachron.v1.SubmitJobRequest"), std::string::npos)
      << s.error_message();
  s = raw_call("/metachron.v1.Simulator/GetJob", std::string("\x0a\x02\xc3\x28", 4));
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  EXPECT_NE(s.error_message().find("metachron.v1.GetJobRequest"), std::string::npos) << s.error_message();
  // magnetization.per_cilium_deg as lists of lists, 60 deep.
  v1::SubmitJobRequest deep;
  auto* list = deep.mutable_spec()->mutable_magnetization()->mutable_per_cilium_deg();
  for (int i = 0; i < 60; ++i) list = list->add_values()->mutable_list_value();
  s = raw_call("/metachron.v1.Simulator/SubmitJob", deep.SerializeAsString());
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
  // StreamFrames too (it streams; the bytes are StreamFramesRequest.name, not UTF-8).
  {
    grpc::Slice slice(std::string("\x0a\x02\xff\xfe", 4));
    grpc::ByteBuffer request(&slice, 1), frame;
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    std::unique_ptr<grpc::ClientReader<grpc::ByteBuffer>> reader(grpc::internal::ClientReaderFactory<grpc::ByteBuffer>::Create(
        channel.get(),
        grpc::internal::RpcMethod("/metachron.v1.Simulator/StreamFrames", grpc::internal::RpcMethod::SERVER_STREAMING),
        &ctx, request));
    EXPECT_FALSE(reader->Read(&frame));
    s = reader->Finish();
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << s.error_message();
    EXPECT_NE(s.error_message().find("not a valid metachron.v1.StreamFramesRequest"), std::string::npos)
        << s.error_message();
  }
  // A well-formed request through the same path still works, and so does the daemon.
  v1::SubmitJobRequest good;
  *good.mutable_spec() = tiny_spec(0.005, 0.001);
  EXPECT_TRUE(raw_call("/metachron.v1.Simulator/SubmitJob", good.SerializeAsString()).ok());
  const v1::Job job = submit(*daemon.stub(), tiny_spec(0.005, 0.001));
  EXPECT_EQ(wait_ended(*daemon.stub(), job.name()).state(), v1::SUCCEEDED);
  EXPECT_EQ(stream_all(*daemon.stub(), job.name()).size(), 6u);  // frames at 0, 1, ..., 5 ms
}

// Admission (validation, the mesh, an inline data file parsed) runs on the daemon's admission
// threads, not on gRPC's: with one admission thread and room for one waiting submission, a
// burst of submissions that each take a while to admit (12 MB of inline data-file text each)
// gets some refused at once with RESOURCE_EXHAUSTED naming --max-admitting, the others their own
// answer, and other calls are served meanwhile.
TEST(ServiceBadInput, AdmissionHasThreadsOfItsOwnAndABoundedBacklog) {
  TempDir tmp;
  Daemon daemon(tmp / "data", {"--admission-threads", "1", "--max-admitting", "1", "--max-content-bytes",
                               std::to_string(16 << 20)});
  v1::JobSpec heavy = tiny_spec(0.01, 0.001);
  std::string content = "LAMMPS Description\n\n10 atoms\n1 impropers\n1 improper types\n1 atom types\n\nMasses\n\n";
  while (content.size() < (12u << 20)) content += "1 2.5e-3 # a mass line, repeated to make the file large\n";
  heavy.mutable_geometry()->mutable_lammps_data()->set_content(content);
  std::vector<std::future<grpc::Status>> calls;
  for (int i = 0; i < 6; ++i)
    calls.push_back(std::async(std::launch::async, [&] { return try_submit(*daemon.stub(), heavy); }));
  // Served while the admissions run.
  grpc::ClientContext list_ctx;
  list_ctx.set_deadline(std::chrono::system_clock::now() + 30s);
  v1::ListJobsResponse listed;
  EXPECT_TRUE(daemon.stub()->ListJobs(&list_ctx, v1::ListJobsRequest(), &listed).ok());
  int refused = 0, invalid = 0;
  for (auto& c : calls) {
    const grpc::Status st = c.get();
    if (st.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      ++refused;
      EXPECT_NE(st.error_message().find("admitting 1 submissions already"), std::string::npos) << st.error_message();
    } else {
      ++invalid;
      EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << st.error_message();
      EXPECT_NE(st.error_message().find("geometry.lammps_data.content"), std::string::npos) << st.error_message();
    }
  }
  EXPECT_GE(refused, 1);
  EXPECT_GE(invalid, 1);
  std::printf("6 heavy submissions: %d refused at once, %d admitted (and found invalid)\n", refused, invalid);
  // Once the burst is over the daemon admits again.
  const v1::Job after = submit(*daemon.stub(), tiny_spec(0.002, 0.001));
  EXPECT_EQ(wait_ended(*daemon.stub(), after.name()).state(), v1::SUCCEEDED);
}

TEST(ServiceBadInput, DataFilesOnlyFromTheAllowedDirectory) {
  const std::filesystem::path ref = std::filesystem::path(::metachron::testing::reference_dir()) / "single_cilium";
  REQUIRE_REFERENCE_PATH((ref / "cilium.lam").string());
  TempDir tmp;
  Daemon daemon(tmp / "data", {"--allowed-data-dir", ref.string()});
  auto stub = daemon.stub();
  v1::JobSpec spec = tiny_spec(1e-5, 1e-5);
  spec.mutable_geometry()->mutable_lammps_data()->set_path("../crawling/robot_20x1.lam");
  grpc::Status s = try_submit(*stub, spec);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("outside the allowed data directory"), std::string::npos) << s.error_message();
  spec.mutable_geometry()->mutable_lammps_data()->set_path("cilium.lam");
  spec.mutable_constraints()->add_clamped()->mutable_max_m()->set_z(0.001);
  s = try_submit(*stub, spec);
  EXPECT_TRUE(s.ok()) << s.error_message();
}

TEST(ServiceBadInput, UnknownAndMalformedJobNames) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  auto stub = daemon.stub();
  for (const std::string name : {"jobs/000000000000", "nosuchjob"}) {
    SCOPED_TRACE(name);
    grpc::ClientContext c1, c2, c3;
    v1::GetJobRequest g;
    g.set_name(name);
    v1::Job j;
    EXPECT_EQ(stub->GetJob(&c1, g, &j).error_code(), grpc::StatusCode::NOT_FOUND);
    v1::CancelJobRequest c;
    c.set_name(name);
    EXPECT_EQ(stub->CancelJob(&c2, c, &j).error_code(), grpc::StatusCode::NOT_FOUND);
    v1::DeleteJobRequest d;
    d.set_name(name);
    google::protobuf::Empty e;
    EXPECT_EQ(stub->DeleteJob(&c3, d, &e).error_code(), grpc::StatusCode::NOT_FOUND);
    grpc::Status s;
    stream_all(*stub, name, 0, &s);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_NE(s.error_message().find("not found"), std::string::npos);
  }
  for (const std::string& name :
       std::vector<std::string>{"", "jobs/../../etc/passwd", "jobs/ABC", std::string(500, 'a')}) {
    grpc::ClientContext ctx;
    v1::GetJobRequest g;
    g.set_name(name);
    v1::Job j;
    const grpc::Status s = stub->GetJob(&ctx, g, &j);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << name;
    EXPECT_NE(s.error_message().find("name"), std::string::npos);
  }
  grpc::Status s;
  const v1::Job job = submit(*stub, tiny_spec(0.01, 0.001));
  stream_all(*stub, job.name(), -1, &s);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST(ServiceBadInput, RequestIdsPagesAndQueueLimit) {
  TempDir tmp;
  Daemon daemon(tmp / "data", {"--max-queued", "2"});
  auto stub = daemon.stub();
  // Idempotent retries: the same request id gives the same job, a different spec is refused.
  const v1::Job a = submit(*stub, tiny_spec(2.0, 0.01, 1), "req-1");
  const v1::Job a2 = submit(*stub, tiny_spec(2.0, 0.01, 1), "req-1");
  EXPECT_EQ(a.name(), a2.name());
  EXPECT_EQ(try_submit(*stub, tiny_spec(2.0, 0.01, 2), "req-1").error_code(), grpc::StatusCode::ALREADY_EXISTS);
  wait_frames(*stub, a.name(), 1);  // a runs; the next two wait, the one after finds the queue full
  const v1::Job b = submit(*stub, tiny_spec(0.01, 0.001, 3));
  const v1::Job c = submit(*stub, tiny_spec(0.01, 0.001, 4));
  const grpc::Status full = try_submit(*stub, tiny_spec(0.01, 0.001, 5));
  EXPECT_EQ(full.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(full.error_message().find("--max-queued"), std::string::npos) << full.error_message();

  // Deleting a running job is refused; paging covers every job once, newest first.
  grpc::ClientContext dctx;
  v1::DeleteJobRequest del;
  del.set_name(a.name());
  google::protobuf::Empty e;
  EXPECT_EQ(stub->DeleteJob(&dctx, del, &e).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  std::vector<std::string> names;
  v1::ListJobsRequest lr;
  lr.set_page_size(2);
  do {
    grpc::ClientContext ctx;
    v1::ListJobsResponse page;
    ASSERT_TRUE(stub->ListJobs(&ctx, lr, &page).ok());
    EXPECT_LE(page.jobs_size(), 2);
    for (const auto& j : page.jobs()) names.push_back(j.name());
    lr.set_page_token(page.next_page_token());
  } while (!lr.page_token().empty());
  EXPECT_EQ(names, (std::vector<std::string>{c.name(), b.name(), a.name()}));
  {
    grpc::ClientContext ctx;
    v1::ListJobsRequest filtered;
    filtered.add_states(v1::RUNNING);
    v1::ListJobsResponse page;
    ASSERT_TRUE(stub->ListJobs(&ctx, filtered, &page).ok());
    ASSERT_EQ(page.jobs_size(), 1);
    EXPECT_EQ(page.jobs(0).name(), a.name());
  }
  {
    grpc::ClientContext ctx;
    v1::ListJobsRequest bad;
    bad.set_page_token("garbage");
    v1::ListJobsResponse page;
    const grpc::Status s = stub->ListJobs(&ctx, bad, &page);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(s.error_message().find("page_token"), std::string::npos);
  }
  grpc::ClientContext cctx;
  v1::CancelJobRequest cancel;
  cancel.set_name(a.name());
  v1::Job out;
  ASSERT_TRUE(stub->CancelJob(&cctx, cancel, &out).ok());
  EXPECT_EQ(wait_ended(*stub, c.name()).state(), v1::SUCCEEDED);
  // An ended job can be deleted; then it is gone.
  grpc::ClientContext d2;
  del.set_name(b.name());
  EXPECT_TRUE(stub->DeleteJob(&d2, del, &e).ok());
  EXPECT_THROW(get_job(*stub, b.name()), std::runtime_error);
}

}  // namespace
}  // namespace metachron::test

namespace metachron::test {
namespace {
// An out-of-range port in --listen is refused (gRPC would take it modulo 2^16 and serve on
// another port), and so is an address without one.
TEST(ServiceBadInput, ListenAddressWithABadPortIsRefused) {
  TempDir tmp;
  for (const std::string addr : {"127.0.0.1:99999", "127.0.0.1:-1", "127.0.0.1", "127.0.0.1:http"}) {
    const std::string err = tmp / "err";
    const std::string cmd = std::string(METACHROND_PATH) + " --listen '" + addr + "' --data-dir '" +
                            tmp / "data" + "' 2>'" + err + "' >/dev/null";
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc)) << addr;
    EXPECT_EQ(WEXITSTATUS(rc), 2) << addr;
    std::ifstream in(err);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("--listen"), std::string::npos) << addr << ": " << text;
  }
}
}  // namespace
// ValidateSpec answers what SubmitJob would refuse, every problem as its own field, and stores
// nothing; a spec over the daemon's limits is RESOURCE_EXHAUSTED there too. GetPreset serves the
// presets by name.
TEST(ServiceBadInput, ValidateSpecListsEveryProblemAndStoresNothing) {
  TempDir tmp;
  Daemon daemon(tmp / "data", {"--max-duration-s", "100"});
  auto stub = daemon.stub();
  auto validate = [&](const v1::JobSpec& spec) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + 60s);
    v1::ValidateSpecRequest req;
    *req.mutable_spec() = spec;
    v1::ValidateSpecResponse resp;
    EXPECT_TRUE(stub->ValidateSpec(&ctx, req, &resp).ok());
    return resp;
  };
  EXPECT_TRUE(validate(tiny_spec(0.01, 0.001)).ok());
  v1::JobSpec bad = tiny_spec(0.01, 0.001);
  bad.mutable_field()->set_magnitude_t(-1);
  bad.mutable_solver()->set_drag_time_s(-1);
  bad.mutable_output()->set_frame_interval_s(-1);
  const v1::ValidateSpecResponse r = validate(bad);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.status(), "INVALID_ARGUMENT");
  std::vector<std::string> fields;
  for (const auto& v : r.violations()) fields.push_back(v.field());
  for (const char* f : {"field.magnitude_t", "solver.drag_time_s", "output.frame_interval_s"})
    EXPECT_NE(std::find(fields.begin(), fields.end(), f), fields.end()) << f << " in " << r.message();
  v1::JobSpec long_run = tiny_spec(0.01, 0.001);
  long_run.mutable_solver()->set_duration_s(500);
  const v1::ValidateSpecResponse big = validate(long_run);
  EXPECT_EQ(big.status(), "RESOURCE_EXHAUSTED");
  ASSERT_GE(big.violations_size(), 1);
  EXPECT_EQ(big.violations(0).field(), "solver.duration_s") << big.message();

  grpc::ClientContext lctx;
  v1::ListJobsResponse page;
  ASSERT_TRUE(stub->ListJobs(&lctx, v1::ListJobsRequest(), &page).ok());
  EXPECT_EQ(page.jobs_size(), 0) << "ValidateSpec stores nothing";

  grpc::ClientContext pctx;
  v1::GetPresetRequest preq;
  preq.set_name("rolling");
  v1::JobSpec preset;
  ASSERT_TRUE(stub->GetPreset(&pctx, preq, &preset).ok());
  EXPECT_EQ(preset.preset(), "rolling");
  grpc::ClientContext uctx;
  preq.set_name("rolling-fast");
  const grpc::Status unknown = stub->GetPreset(&uctx, preq, &preset);
  EXPECT_EQ(unknown.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(unknown.error_message().find("crawl-anti-6d"), std::string::npos) << unknown.error_message();
}

}  // namespace metachron::test

// Streams: a client that drops the connection and reconnects from its next frame loses and
// duplicates nothing; many clients on several running jobs all get every frame.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "tests/service/harness.h"

namespace metachron::test {
namespace {

// Reads up to `count` frames of a live stream, then drops the connection (as a client that
// loses its network would).
std::vector<v1::Frame> read_then_drop(v1::Simulator::Stub& stub, const std::string& job, std::int64_t from, int count) {
  grpc::ClientContext ctx;
  v1::StreamFramesRequest req;
  req.set_name(job);
  req.set_from_frame(from);
  auto reader = stub.StreamFrames(&ctx, req);
  std::vector<v1::Frame> got;
  v1::Frame f;
  while (static_cast<int>(got.size()) < count && reader->Read(&f)) got.push_back(f);
  ctx.TryCancel();
  while (reader->Read(&f)) {
  }
  (void)reader->Finish();
  return got;
}

// Byte offset of record k's header in a frame file (8-byte magic, then [u32 size][u32 crc][payload]).
std::int64_t record_offset(const std::filesystem::path& file, std::int64_t k) {
  std::ifstream in(file, std::ios::binary);
  std::int64_t off = 8;
  for (std::int64_t i = 0; i < k; ++i) {
    in.seekg(off);
    unsigned char b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    off += 8 + (b[0] | b[1] << 8 | b[2] << 16 | std::int64_t(b[3]) << 24);
  }
  return off;
}

void overwrite(const std::filesystem::path& file, std::int64_t offset, const std::string& bytes) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(offset);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A finished job's frame file damaged on disk (the reproduction: 4 bytes overwritten):
// never a short successful result. A damaged payload: the stream delivers the frames before it
// and ends DATA_LOSS at it (the frames after it are intact and stream from there); a damaged
// length field: every frame from it on is lost, and a stream from past it is DATA_LOSS too, not
// OUT_OF_RANGE. Either is logged and recorded in the job (Job.data_loss).
TEST(ServiceStream, ADamagedFrameFileIsDataLossNotAShortResult) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  auto stub = daemon.stub();
  const v1::Job job = submit(*stub, tiny_spec(0.1, 0.001));
  ASSERT_EQ(wait_ended(*stub, job.name()).state(), v1::SUCCEEDED);
  ASSERT_EQ(get_job(*stub, job.name()).progress().frames(), 101);
  const std::filesystem::path file = tmp / ("data/frames/" + job.name().substr(5) + ".frames");
  ASSERT_TRUE(std::filesystem::exists(file)) << file;

  overwrite(file, record_offset(file, 12) + 8 + 20, "\xde\xad\xbe\xef");  // inside frame 12's payload
  grpc::Status status;
  auto frames = stream_all(*stub, job.name(), 0, &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DATA_LOSS) << status.error_message();
  EXPECT_EQ(frames.size(), 12u);
  EXPECT_NE(status.error_message().find("frame 12 of 101 is lost"), std::string::npos) << status.error_message();
  frames = stream_all(*stub, job.name(), 13, &status);
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(frames.size(), 101u - 13u);

  overwrite(file, record_offset(file, 27), "\xff\xff\xff\xff");  // frame 27's length
  frames = stream_all(*stub, job.name(), 13, &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DATA_LOSS) << status.error_message();
  EXPECT_EQ(frames.size(), 27u - 13u);
  EXPECT_NE(status.error_message().find("frames 27..100 of 101 are lost"), std::string::npos) << status.error_message();
  stream_all(*stub, job.name(), 50, &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DATA_LOSS) << status.error_message();
  stream_all(*stub, job.name(), 102, &status);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::OUT_OF_RANGE) << status.error_message();

  const v1::Job after = get_job(*stub, job.name());
  EXPECT_EQ(after.state(), v1::SUCCEEDED);  // it ran to its end; its stored frames are what broke
  EXPECT_NE(after.data_loss().find("frame 12 of 101 is lost"), std::string::npos) << after.data_loss();
  EXPECT_NE(after.data_loss().find("frames 27..100 of 101 are lost"), std::string::npos) << after.data_loss();
}

TEST(ServiceStream, ResumeAfterDisconnectLosesAndDuplicatesNothing) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  auto stub = daemon.stub();
  const v1::JobSpec spec = tiny_spec(0.1, 0.001, 11);
  const v1::Job job = submit(*stub, spec);

  std::vector<v1::Frame> got;
  // Three connections that each drop after a few frames while the job runs, then one to the end.
  for (int count : {15, 20, 25}) {
    const std::int64_t next = got.empty() ? 0 : got.back().index() + 1;
    auto part = read_then_drop(*stub, job.name(), next, count);
    EXPECT_EQ(static_cast<int>(part.size()), count);
    got.insert(got.end(), part.begin(), part.end());
  }
  EXPECT_NE(get_job(*stub, job.name()).state(), v1::SUCCEEDED) << "the job should still be running (slow it down?)";
  auto rest = stream_all(*stub, job.name(), got.back().index() + 1);
  got.insert(got.end(), rest.begin(), rest.end());

  ASSERT_EQ(got.size(), 101u);
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i].index(), static_cast<std::int64_t>(i));
  expect_same_frames(got, run_local(spec).frames);

  // Past the end of an ended job: OUT_OF_RANGE; at the end exactly: an empty, OK stream.
  grpc::Status s;
  EXPECT_TRUE(stream_all(*stub, job.name(), 101, &s).empty());
  EXPECT_TRUE(s.ok()) << s.error_message();
  stream_all(*stub, job.name(), 500, &s);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::OUT_OF_RANGE);
  EXPECT_NE(s.error_message().find("from_frame"), std::string::npos) << s.error_message();
}

TEST(ServiceStream, SixteenClientsOnFourRunningJobsGetEveryFrame) {
  TempDir tmp;
  Daemon daemon(tmp / "data", {"--workers", "4"});
  auto stub = daemon.stub();
  std::vector<v1::Job> jobs;
  for (int i = 0; i < 4; ++i) jobs.push_back(submit(*stub, tiny_spec(0.06, 0.001, 100 + i)));
  // Each client has its own channel (its own connection), as separate processes would.
  std::vector<std::vector<v1::Frame>> received(16);
  std::vector<grpc::Status> status(16);
  std::vector<std::thread> clients;
  for (int c = 0; c < 16; ++c)
    clients.emplace_back([&, c] {
      auto own = daemon.stub();
      received[c] = stream_all(*own, jobs[c % 4].name(), 0, &status[c]);
    });
  bool all_running = false;
  for (int t = 0; t < 200 && !all_running; ++t) {  // the four run at the same time
    all_running = true;
    for (const auto& j : jobs) all_running = all_running && get_job(*stub, j.name()).state() == v1::RUNNING;
    if (!all_running) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (auto& t : clients) t.join();
  EXPECT_TRUE(all_running) << "the four jobs were not all running at once";
  for (int c = 0; c < 16; ++c) {
    ASSERT_TRUE(status[c].ok()) << "client " << c << ": " << status[c].error_message();
    ASSERT_EQ(received[c].size(), 61u) << "client " << c;
    for (std::size_t i = 0; i < 61; ++i) ASSERT_EQ(received[c][i].index(), static_cast<std::int64_t>(i));
    expect_same_frames(received[c], received[c % 4]);  // clients of one job agree
  }
  for (int j = 0; j < 4; ++j) EXPECT_EQ(wait_ended(*stub, jobs[j].name()).state(), v1::SUCCEEDED);
}

}  // namespace
}  // namespace metachron::test

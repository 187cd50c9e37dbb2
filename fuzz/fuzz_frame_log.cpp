// libFuzzer target: a job's frame-record file (wire/frame_log.h) with arbitrary bytes after
// its magic (half the inputs) or in place of it. Reading as a stream does (kRead, every record,
// each parsed as a metachron.v1.Frame) must end in a clean std::runtime_error or a frame, never a
// crash or an over-read; reopening for append (the daemon's recovery) must drop a damaged tail
// and leave a file whose every record verifies.
#include <fcntl.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "metachron/v1/simulator.pb.h"
#include "wire/frame_log.h"

using metachron::wire::FrameLog;

namespace {
const std::string& scratch_path() {
  static const std::string path = [] {
    const char* dir = std::getenv("TMPDIR");
    std::string p = std::string(dir && *dir ? dir : "/tmp") + "/metachron-fuzz-frames-" + std::to_string(::getpid());
    return p;
  }();
  return path;
}

void write_file(const std::string& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) std::abort();
  if (!bytes.empty() && ::write(fd, bytes.data(), bytes.size()) != static_cast<ssize_t>(bytes.size())) std::abort();
  ::close(fd);
}

// Reads every record; returns how many verified.
std::int64_t read_all(const std::string& path) {
  FrameLog log(path, FrameLog::Mode::kRead);
  std::int64_t good = 0;
  for (std::int64_t i = 0; i < log.count(); ++i) {
    try {
      metachron::v1::Frame frame;
      if (frame.ParseFromString(log.read(i))) ++good;
    } catch (const std::runtime_error&) {  // a bad checksum: the stream reports DATA_LOSS
    }
  }
  return good;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (size > 0 && (data[0] & 1)) bytes = std::string("MCFRAME1", 8) + bytes.substr(1);
  const std::string& path = scratch_path();
  write_file(path, bytes);
  try {
    read_all(path);
  } catch (const std::runtime_error&) {  // not a frame file
    return 0;
  }
  std::int64_t kept = 0;
  try {
    FrameLog log(path, FrameLog::Mode::kAppend);
    kept = log.count();
  } catch (const std::runtime_error&) {
    return 0;
  }
  // After the recovery's scan the file holds whole records only, each verifying.
  FrameLog again(path, FrameLog::Mode::kRead);
  if (again.count() != kept) std::abort();
  for (std::int64_t i = 0; i < kept; ++i) (void)again.read(i);  // throws (a crash here) if one does not verify
  return 0;
}

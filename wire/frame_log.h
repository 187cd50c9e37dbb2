#pragma once
// Append-only file of a job's frames: an 8-byte magic, then one record per frame,
//   [u32 payload length][u32 CRC-32C of the payload][payload = serialized metachron.v1.Frame]
// (little-endian). Record i is frame i: frames are appended in order, never rewritten.
//
// Durability: each record goes to the kernel with a single write() as soon as the frame
// exists, so a killed daemon (kill -9) loses nothing that was appended; fdatasync() runs at most
// every sync interval and whenever the job changes state (the owner calls sync()), which bounds
// what a power loss can take. Opening for append checks every record and truncates a torn or
// garbled tail (a crash in the middle of a write), so the file always ends on a whole frame.
//
// One writer (the job's worker), any number of readers (streams), concurrently.
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace metachron::wire {

class FrameLog {
 public:
  enum class Mode { kAppend, kRead };
  // kAppend creates the file if missing and drops a damaged tail; kRead trusts the lengths
  // (checksums are verified per record by read()). Throws std::runtime_error on I/O failure.
  FrameLog(const std::string& path, Mode mode);
  ~FrameLog();
  FrameLog(const FrameLog&) = delete;
  FrameLog& operator=(const FrameLog&) = delete;

  std::int64_t count() const;
  // Bytes dropped from the tail when the file was opened (0 normally).
  std::int64_t dropped_bytes() const { return dropped_; }
  void append(const std::string& payload);
  // The payload of record i (0 <= i < count()); throws std::runtime_error on a bad checksum.
  std::string read(std::int64_t i) const;
  void sync();
  const std::string& path() const { return path_; }

  static constexpr std::uint32_t kMaxRecordBytes = 64u << 20;

 private:
  struct Slot {
    std::int64_t offset;  // of the payload
    std::uint32_t size;
    std::uint32_t crc;
  };
  void scan(bool verify, std::int64_t file_size);

  std::string path_;
  int fd_ = -1;
  std::int64_t end_ = 0;  // end of the last whole record
  std::int64_t dropped_ = 0;
  mutable std::mutex mu_;  // guards slots_ and end_
  std::vector<Slot> slots_;
};

}  // namespace metachron::wire

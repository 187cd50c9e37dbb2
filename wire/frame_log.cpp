#include "wire/frame_log.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "wire/crc32c.h"

namespace metachron::wire {

namespace {

constexpr char kMagic[8] = {'M', 'C', 'F', 'R', 'A', 'M', 'E', '1'};
constexpr std::int64_t kHeader = sizeof kMagic;

[[noreturn]] void fail(const std::string& path, const char* what) {
  throw std::runtime_error(path + ": " + what + ": " + std::strerror(errno));
}

void put_u32(char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}

std::uint32_t get_u32(const char* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

// Reads exactly n bytes at offset; false on a short read (end of file).
bool pread_all(int fd, char* buf, std::size_t n, std::int64_t off) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd, buf + done, n - done, off + static_cast<std::int64_t>(done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    done += static_cast<std::size_t>(r);
  }
  return true;
}

void write_all(int fd, const char* buf, std::size_t n, const std::string& path) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t r = ::write(fd, buf + done, n - done);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) fail(path, "write failed");
    done += static_cast<std::size_t>(r);
  }
}

}  // namespace

FrameLog::FrameLog(const std::string& path, Mode mode) : path_(path) {
  const bool append = mode == Mode::kAppend;
  fd_ = ::open(path.c_str(), append ? (O_RDWR | O_CREAT | O_CLOEXEC) : (O_RDONLY | O_CLOEXEC), 0644);
  if (fd_ < 0) fail(path, "cannot open frame file");
  struct stat st {};
  if (::fstat(fd_, &st) != 0) fail(path, "cannot stat frame file");
  char magic[kHeader];
  const bool has_magic = st.st_size >= kHeader && pread_all(fd_, magic, kHeader, 0);
  if (has_magic && std::memcmp(magic, kMagic, kHeader) != 0) {
    ::close(fd_);
    throw std::runtime_error(path + ": not a metachron frame file");
  }
  if (!has_magic) {
    if (!append) {  // created but never written (crash right after creation): no frames
      end_ = 0;
      return;
    }
    // A new file, or a crash before the header was complete: start over.
    if (::ftruncate(fd_, 0) != 0) fail(path, "cannot truncate frame file");
    if (::pwrite(fd_, kMagic, kHeader, 0) != kHeader) fail(path, "cannot write frame file header");
    dropped_ = st.st_size;
    end_ = kHeader;
  } else {
    scan(append, st.st_size);
    if (append && end_ < st.st_size) {
      dropped_ = st.st_size - end_;
      if (::ftruncate(fd_, end_) != 0) fail(path, "cannot truncate the damaged tail");
    }
  }
  if (append && ::lseek(fd_, end_, SEEK_SET) < 0) fail(path, "cannot seek");
}

FrameLog::~FrameLog() {
  if (fd_ >= 0) ::close(fd_);
}

void FrameLog::scan(bool verify, std::int64_t file_size) {
  std::int64_t off = kHeader;
  std::string payload;
  for (;;) {
    char head[8];
    if (!pread_all(fd_, head, sizeof head, off)) break;
    const std::uint32_t size = get_u32(head), crc = get_u32(head + 4);
    if (size > kMaxRecordBytes) break;
    if (verify) {
      payload.resize(size);
      if (!pread_all(fd_, payload.data(), size, off + 8)) break;
      if (crc32c(payload.data(), size) != crc) break;
    } else if (off + 8 + std::int64_t(size) > file_size) {
      break;
    }
    slots_.push_back({off + 8, size, crc});
    off += 8 + std::int64_t(size);
  }
  end_ = off;
}

std::int64_t FrameLog::count() const {
  std::lock_guard lock(mu_);
  return static_cast<std::int64_t>(slots_.size());
}

void FrameLog::append(const std::string& payload) {
  if (payload.size() > kMaxRecordBytes) throw std::runtime_error(path_ + ": frame record too large");
  std::string rec(8 + payload.size(), '\0');
  put_u32(rec.data(), static_cast<std::uint32_t>(payload.size()));
  const std::uint32_t crc = crc32c(payload.data(), payload.size());
  put_u32(rec.data() + 4, crc);
  std::memcpy(rec.data() + 8, payload.data(), payload.size());
  // One write per record: after it returns the record survives the process (kill -9).
  write_all(fd_, rec.data(), rec.size(), path_);
  std::lock_guard lock(mu_);
  slots_.push_back({end_ + 8, static_cast<std::uint32_t>(payload.size()), crc});
  end_ += static_cast<std::int64_t>(rec.size());
}

std::string FrameLog::read(std::int64_t i) const {
  Slot s{};
  {
    std::lock_guard lock(mu_);
    if (i < 0 || i >= static_cast<std::int64_t>(slots_.size()))
      throw std::out_of_range(path_ + ": no frame " + std::to_string(i));
    s = slots_[static_cast<std::size_t>(i)];
  }
  std::string payload(s.size, '\0');
  if (!pread_all(fd_, payload.data(), s.size, s.offset) || crc32c(payload.data(), s.size) != s.crc)
    throw std::runtime_error(path_ + ": frame " + std::to_string(i) + " is damaged (checksum mismatch)");
  return payload;
}

void FrameLog::sync() {
  if (::fdatasync(fd_) != 0) fail(path_, "fdatasync failed");
}

}  // namespace metachron::wire

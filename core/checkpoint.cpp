#include "core/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/util/bytes.h"

namespace metachron {

namespace {
constexpr char kMagic[8] = {'M', 'C', 'C', 'K', 'P', 'T', '0', '2'};

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

void save_state(ByteWriter& w, const State& s) {
  w.put(s.time);
  w.put(s.step);
  w.put_vector(s.x);
  w.put_vector(s.v);
  w.put_vector(s.f);
  w.put(s.forces_valid);
  w.put_vector(s.wall.history);
  w.put_vector(s.wall.force);
  w.put_vector(s.wall.touching);
  w.put_vector(s.self.pairs);
  w.put_vector(s.self.x_at_build);
  w.put_vector(s.self.force);
  w.put_vector(s.self.forced_nodes);
  w.put(s.self.rebuilds);
  w.put(s.self.touching);
}

void load_state(ByteReader& r, State& s) {
  r.get(s.time);
  r.get(s.step);
  r.get_vector(s.x);
  r.get_vector(s.v);
  r.get_vector(s.f);
  r.get(s.forces_valid);
  r.get_vector(s.wall.history);
  r.get_vector(s.wall.force);
  r.get_vector(s.wall.touching);
  r.get_vector(s.self.pairs);
  r.get_vector(s.self.x_at_build);
  r.get_vector(s.self.force);
  r.get_vector(s.self.forced_nodes);
  r.get(s.self.rebuilds);
  r.get(s.self.touching);
}
}  // namespace

std::string checkpoint_bytes(const Checkpoint& c) {
  ByteWriter w;
  save_state(w, c.state);
  w.put(c.frame_index);
  c.summary.save(w);
  w.put_string(c.integrator);
  w.put(c.interval);
  w.put(c.wall_seconds);
  w.put_string(c.fingerprint);
  w.put_string(c.base_dir);
  w.put<std::uint64_t>(c.files.size());
  for (const auto& [name, size] : c.files) {
    w.put_string(name);
    w.put(size);
  }
  std::string out(kMagic, sizeof kMagic);
  const std::uint64_t n = w.bytes().size(), sum = fnv1a(w.bytes());
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  out += w.bytes();
  return out;
}

Checkpoint checkpoint_from_bytes(const std::string& bytes) {
  constexpr std::size_t head = sizeof kMagic + 16;
  if (bytes.size() < head || bytes.compare(0, sizeof kMagic, kMagic, sizeof kMagic) != 0)
    throw CheckpointError("not a metachron checkpoint (or of another version)");
  std::uint64_t n = 0, sum = 0;
  std::memcpy(&n, bytes.data() + sizeof kMagic, 8);
  std::memcpy(&sum, bytes.data() + sizeof kMagic + 8, 8);
  if (n != bytes.size() - head) throw CheckpointError("truncated checkpoint");
  const std::string payload = bytes.substr(head);
  if (fnv1a(payload) != sum) throw CheckpointError("damaged checkpoint (checksum mismatch)");
  Checkpoint c;
  try {
    ByteReader r(payload);
    load_state(r, c.state);
    r.get(c.frame_index);
    c.summary.load(r);
    c.integrator = r.get_string();
    r.get(c.interval);
    r.get(c.wall_seconds);
    c.fingerprint = r.get_string();
    c.base_dir = r.get_string();
    const auto files = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < files; ++k) {
      std::string name = r.get_string();
      c.files.emplace_back(std::move(name), r.get<std::uint64_t>());
    }
    if (!r.done()) throw std::runtime_error("trailing data");
  } catch (const std::runtime_error& e) {
    throw CheckpointError(std::string("damaged checkpoint: ") + e.what());
  }
  c.state.forces_valid = c.state.forces_valid && !c.state.f.empty();
  return c;
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  const std::string bytes = checkpoint_bytes(c), tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw CheckpointError(tmp + ": cannot write the checkpoint");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t k = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (k <= 0) {
      ::close(fd);
      std::remove(tmp.c_str());
      throw CheckpointError(tmp + ": write failed (disk full?)");
    }
    done += static_cast<std::size_t>(k);
  }
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (!synced || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw CheckpointError(path + ": cannot store the checkpoint");
  }
  // The rename itself survives a crash only once the directory is synced.
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

Checkpoint read_checkpoint(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw CheckpointError(path + ": no checkpoint");
  std::ostringstream buf;
  buf << f.rdbuf();
  try {
    return checkpoint_from_bytes(buf.str());
  } catch (const CheckpointError& e) {
    throw CheckpointError(path + ": " + e.what());
  }
}

}  // namespace metachron

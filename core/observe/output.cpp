#include "core/observe/output.h"
#include "core/util/units.h"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace metachron {

namespace {
std::ofstream open_csv(const std::string& path, const char* header) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << header << '\n';
  return f;
}
std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}
// Results are in SI (m, s, N) like the API.
std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}
}  // namespace

ResultWriter::ResultWriter(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
  tips_ = open_csv(dir + "/tips.csv", "frame,time_s,cilium,x_m,y_m,z_m");
  friction_ = open_csv(dir + "/friction.csv", "frame,time_s,cilium,fx_n,fy_n,fz_n,contact_nodes,fx_mean_n,fy_mean_n,fz_mean_n");
  centroid_ = open_csv(dir + "/centroid.csv", "frame,time_s,field_angle_deg,x_m,y_m,z_m");
}

namespace {
constexpr const char* kResultFiles[3] = {"tips.csv", "friction.csv", "centroid.csv"};
}

ResultWriter::ResultWriter(const std::string& dir, const FileSizes& resume_from) : dir_(dir) {
  std::ofstream* streams[3] = {&tips_, &friction_, &centroid_};
  for (int k = 0; k < 3; ++k) {
    const std::string path = dir + "/" + kResultFiles[k];
    std::uint64_t size = 0;
    bool recorded = false;
    for (const auto& [name, bytes] : resume_from)
      if (name == kResultFiles[k]) size = bytes, recorded = true;
    std::error_code ec;
    const auto have = std::filesystem::file_size(path, ec);
    if (!recorded || ec || have < size)
      throw std::runtime_error(path + ": missing or shorter than at the checkpoint; cannot resume");
    if (k == 1) friction_means_ = first_line(path).find(",fx_mean_n") != std::string::npos;
    std::filesystem::resize_file(path, size, ec);
    if (ec) throw std::runtime_error(path + ": cannot cut back to the checkpoint: " + ec.message());
    streams[k]->open(path, std::ios::app);
    if (!*streams[k]) throw std::runtime_error(path + ": cannot write");
  }
}

ResultWriter::FileSizes ResultWriter::sizes() {
  flush();
  FileSizes out;
  for (int k = 0; k < 3; ++k) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(dir_ + "/" + kResultFiles[k], ec);
    if (ec) throw std::runtime_error(dir_ + "/" + kResultFiles[k] + ": " + ec.message());
    out.emplace_back(kResultFiles[k], size);
  }
  return out;
}

void ResultWriter::write_frame(const Frame& f) {
  const std::string fr = std::to_string(f.index), t = g(f.time * units::kSPerTime);
  // One friction row: the force at the frame, its nodes on the floor, the interval's mean force.
  auto friction_row = [&](size_t row, const CiliumFrame& cf) {
    const Vec3 a = cf.contact_force * units::kNPerForce, b = cf.mean_contact_force * units::kNPerForce;
    friction_ << fr << ',' << t << ',' << row << ',' << g(a.x) << ',' << g(a.y) << ',' << g(a.z) << ','
              << cf.contact_nodes;
    if (friction_means_) friction_ << ',' << g(b.x) << ',' << g(b.y) << ',' << g(b.z);
    friction_ << '\n';
  };
  for (size_t c = 0; c < f.cilia.size(); ++c) {
    const auto& cf = f.cilia[c];
    tips_ << fr << ',' << t << ',' << c + 1 << ',' << g(cf.tip.x * units::kMPerLength) << ',' << g(cf.tip.y * units::kMPerLength) << ','
          << g(cf.tip.z * units::kMPerLength) << '\n';
    friction_row(c + 1, cf);
  }
  // Row "cilium 0" is the substrate / body (nodes of no cilium), so the floor force on the
  // whole robot is the sum over all rows of a frame.
  friction_row(0, f.substrate);
  centroid_ << fr << ',' << t << ',' << g(f.field_angle * 180.0 / 3.14159265358979323846) << ','
            << g(f.centroid.x * units::kMPerLength) << ',' << g(f.centroid.y * units::kMPerLength) << ',' << g(f.centroid.z * units::kMPerLength) << '\n';
}

void ResultWriter::write_summary(const Summary& s) {
  std::ofstream f(dir_ + "/summary.json");
  f << summary_json(s);
  if (!f) throw std::runtime_error(dir_ + "/summary.json: write failed");
}

void ResultWriter::flush() {
  tips_.flush();
  friction_.flush();
  centroid_.flush();
  if (!tips_ || !friction_ || !centroid_) throw std::runtime_error(dir_ + ": write failed");
}

}  // namespace metachron

#pragma once
// Result files of a run (same files for `metachron run` and `metachron results`):
// tips.csv, friction.csv, centroid.csv, summary.json. Frames are appended as they come.
#include <fstream>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/observe/frame.h"
#include "core/observe/summary.h"

namespace metachron {

class ResultWriter {
 public:
  using FileSizes = std::vector<std::pair<std::string, std::uint64_t>>;
  explicit ResultWriter(const std::string& dir);  // creates dir; throws on I/O failure
  // Resume (core/checkpoint.h): the files cut back to the sizes a checkpoint recorded, then
  // appended to. Throws std::runtime_error when one is missing or shorter than recorded.
  ResultWriter(const std::string& dir, const FileSizes& resume_from);
  void write_frame(const Frame& f);
  void write_summary(const Summary& s);
  void flush();
  // Flushes and returns each file's name (relative to dir) and size, for a checkpoint.
  FileSizes sizes();
 private:
  std::string dir_;
  std::ofstream tips_, friction_, centroid_;
  // friction.csv's interval-mean columns; false when resuming a file begun by a build that
  // wrote none, which keeps its own columns to the end.
  bool friction_means_ = true;
};

}  // namespace metachron

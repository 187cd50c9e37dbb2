#pragma once
// Result files of a run (same files for `metachron run` and `metachron results`):
// tips.csv, friction.csv, centroid.csv, summary.json. Frames are appended as they come.
#include <fstream>
#include <string>

#include "core/observe/frame.h"
#include "core/observe/summary.h"

namespace metachron {

class ResultWriter {
 public:
  explicit ResultWriter(const std::string& dir);  // creates dir; throws on I/O failure
  void write_frame(const Frame& f);
  void write_summary(const Summary& s);
  void flush();
 private:
  std::string dir_;
  std::ofstream tips_, friction_, centroid_;
};

}  // namespace metachron

#pragma once
// One-line progress bar on stderr, redrawn in place (only when stderr is a terminal):
//   [##########----------]  50.0 %  t 0.0250/0.0500 s  8.1e+04 steps/s  ETA 0:00:03
#include "core/simulation.h"

namespace metachron::cli {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled);
  ~ProgressBar();  // ends the line if one was drawn
  void update(const Progress& p);
  void finish();

 private:
  bool enabled_;
  bool drawn_ = false;
};

// "1:02:03" / "0:12"
std::string format_duration(double seconds);

}  // namespace metachron::cli

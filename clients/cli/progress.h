#pragma once
// Progress on stderr: a one-line bar redrawn in place (on a terminal),
//   [##########----------]  50.0 %  t 0.0250/0.0500 s  8.1e+04 steps/s  ETA 0:00:03
// or, off a terminal (--progress=log: logs, CI, nohup), a line at the start, every 10 s of wall
// time and at the end:
//   progress  50.0 %  t 0.025/0.05 s  steps 81234  wall 0:04  ETA 0:04
#include <chrono>
#include <string>

#include "core/simulation.h"

namespace metachron::cli {

enum class ProgressMode { kAuto, kBar, kLog, kNone };  // kAuto: the bar on a terminal, else none

// "auto", "bar", "log", "none"; throws std::invalid_argument otherwise.
ProgressMode parse_progress_mode(const std::string& text);
// kAuto made concrete: the bar on a terminal (stderr), nothing otherwise.
ProgressMode resolve_progress_mode(ProgressMode mode);

class ProgressBar {
 public:
  explicit ProgressBar(ProgressMode mode);
  ~ProgressBar();  // ends the line if one was drawn
  void update(const Progress& p);
  void finish();

 private:
  ProgressMode mode_;
  bool drawn_ = false;
  bool logged_ = false;
  Progress last_{};
  std::chrono::steady_clock::time_point next_log_{};
};

// The compile phase before a run (meshing, lattice springs, contact lists, the stable step:
// seconds for a large mesh) as one line when it starts and one when it ends, where progress is
// shown (the bar's mode on a terminal, every mode but none):
//   compiling the model ...
//   compiled in 1.84 s: 7603 nodes, 4448 elements, time step 1.888 us
class CompileNotice {
 public:
  explicit CompileNotice(ProgressMode mode);
  void done(int nodes, int elements, double time_step_ms);

 private:
  bool shown_;
  std::chrono::steady_clock::time_point start_;
};

// "1:02:03" / "0:12"
std::string format_duration(double seconds);

}  // namespace metachron::cli

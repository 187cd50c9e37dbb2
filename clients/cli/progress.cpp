#include "clients/cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace metachron::cli {

ProgressBar::ProgressBar(bool enabled) : enabled_(enabled && isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() { finish(); }

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

void ProgressBar::update(const Progress& p) {
  if (!enabled_) return;
  constexpr int kWidth = 24;
  const double frac = p.total_steps > 0 ? std::clamp(double(p.step) / double(p.total_steps), 0.0, 1.0) : 0.0;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(filled, '#');
  bar.append(kWidth - filled, '-');
  const double rate = p.wall_seconds > 0 ? double(p.step) / p.wall_seconds : 0.0;
  // \r + clear-to-end-of-line: redraw in place without leaving a tail of a longer line.
  std::fprintf(stderr, "\r\033[K[%s] %5.1f %%  t %.4g/%.4g s  %.3g steps/s  ETA %s", bar.c_str(),
               100 * frac, p.time * 1e-3, p.duration * 1e-3, rate,
               format_duration(p.eta_seconds).c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (drawn_) std::fputc('\n', stderr);
  drawn_ = false;
}

}  // namespace metachron::cli

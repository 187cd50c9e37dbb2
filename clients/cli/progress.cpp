#include "clients/cli/progress.h"
#include "core/util/units.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace metachron::cli {

ProgressMode parse_progress_mode(const std::string& text) {
  if (text == "auto") return ProgressMode::kAuto;
  if (text == "bar") return ProgressMode::kBar;
  if (text == "log") return ProgressMode::kLog;
  if (text == "none") return ProgressMode::kNone;
  throw std::invalid_argument("--progress: '" + text + "' must be auto, bar, log or none");
}

ProgressMode resolve_progress_mode(ProgressMode mode) {
  if (mode != ProgressMode::kAuto) return mode;
  return isatty(STDERR_FILENO) == 1 ? ProgressMode::kBar : ProgressMode::kNone;
}

ProgressBar::ProgressBar(ProgressMode mode) : mode_(resolve_progress_mode(mode)) {}

CompileNotice::CompileNotice(ProgressMode mode)
    : shown_(resolve_progress_mode(mode) != ProgressMode::kNone),
      start_(std::chrono::steady_clock::now()) {
  if (!shown_) return;
  std::fprintf(stderr, "compiling the model (mesh, lattice springs, contact lists, stable time step) ...\n");
  std::fflush(stderr);
}

void CompileNotice::done(int nodes, int elements, double time_step_ms) {
  if (!shown_) return;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "compiled in %.3g s: %d nodes, %d elements, time step %.4g us\n", s, nodes, elements,
               time_step_ms * 1e3);
  std::fflush(stderr);
}

namespace {
// The simulated time's fraction (the implicit solver has no step count to go by).
double done_fraction(const Progress& p) {
  if (p.duration > 0) return std::clamp(p.time / p.duration, 0.0, 1.0);
  return p.total_steps > 0 ? std::clamp(double(p.step) / double(p.total_steps), 0.0, 1.0) : 0.0;
}

void log_line(const Progress& p, double frac) {
  std::fprintf(stderr, "progress %5.1f %%  t %.4g/%.4g s  steps %lld  frames %lld  wall %s  ETA %s\n", 100 * frac,
               p.time * units::kSPerTime, p.duration * units::kSPerTime, static_cast<long long>(p.step), static_cast<long long>(p.frames),
               format_duration(p.wall_seconds).c_str(), format_duration(p.eta_seconds).c_str());
  std::fflush(stderr);
}
}  // namespace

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
  if (mode_ == ProgressMode::kNone) return;
  const double frac = done_fraction(p);
  if (mode_ == ProgressMode::kLog) {
    last_ = p;
    const auto now = std::chrono::steady_clock::now();
    if (logged_ && now < next_log_) return;
    log_line(p, frac);
    logged_ = true;
    next_log_ = now + std::chrono::seconds(10);
    return;
  }
  constexpr int kWidth = 24;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(filled, '#');
  bar.append(kWidth - filled, '-');
  const double rate = p.wall_seconds > 0 ? double(p.step) / p.wall_seconds : 0.0;
  // \r + clear-to-end-of-line: redraw in place without leaving a tail of a longer line.
  std::fprintf(stderr, "\r\033[K[%s] %5.1f %%  t %.4g/%.4g s  %.3g steps/s  ETA %s", bar.c_str(),
               100 * frac, p.time * units::kSPerTime, p.duration * units::kSPerTime, rate,
               format_duration(p.eta_seconds).c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (mode_ == ProgressMode::kLog && logged_) {
    log_line(last_, done_fraction(last_));  // where it ended
    logged_ = false;
  }
  if (drawn_) std::fputc('\n', stderr);
  drawn_ = false;
}

}  // namespace metachron::cli

#include "clients/cli/remote/job_view.h"

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "clients/cli/progress.h"

namespace metachron::cli {

namespace {

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string state_name(const v1::Job& j) { return v1::JobState_Name(j.state()); }

std::string when(const google::protobuf::Timestamp& t) {
  if (t.seconds() == 0 && t.nanos() == 0) return "-";
  std::string s = google::protobuf::util::TimeUtil::ToString(t);  // RFC 3339, UTC
  if (const auto dot = s.find('.'); dot != std::string::npos) s = s.substr(0, dot) + "Z";
  return s;
}

bool compiling(const v1::Job& j) {
  return j.state() == v1::RUNNING && j.progress().phase() == v1::JobProgress::COMPILING;
}

std::string percent(const v1::Job& j) {
  if (compiling(j)) return "compile";
  return fmt("%5.1f %%", 100 * std::clamp(j.progress().fraction(), 0.0, 1.0));
}

}  // namespace

std::string job_block(const v1::Job& j) {
  const auto& p = j.progress();
  std::string o = j.name() + "  " + state_name(j);
  if (!j.display_name().empty()) o += "  (" + j.display_name() + ")";
  o += "\n";
  o += "  progress   " + percent(j) + "  t " + fmt("%.6g", p.simulated_time_s()) + "/" + fmt("%.6g", p.duration_s()) +
       " s  frames " + std::to_string(p.frames()) + "/" + std::to_string(p.total_frames());
  if (p.total_steps() > 0) o += "  steps " + std::to_string(p.steps()) + "/" + std::to_string(p.total_steps());
  o += "\n";
  if (compiling(j))
    o += "  phase      compiling the model (mesh, lattice springs, contact lists, stable time step)\n";
  else if (p.compile_time_s() > 0)
    o += "  phase      " + std::string(j.state() == v1::RUNNING ? "simulating; " : "") + "model compiled in " +
         fmt("%.3g", p.compile_time_s()) + " s\n";
  if (j.state() == v1::RUNNING)
    o += "  wall       " + format_duration(p.wall_time_s()) + ", ETA " + format_duration(p.eta_s()) + "\n";
  o += "  runs       " + std::to_string(j.attempts()) + " attempt" + (j.attempts() == 1 ? "" : "s") + ", " +
       std::to_string(j.threads()) + " thread" + (j.threads() == 1 ? "" : "s") +
       (j.daemon().empty() ? "" : ", on daemon " + j.daemon()) + "\n";
  o += "  created    " + when(j.create_time()) + "  started " + when(j.start_time()) + "  ended " + when(j.end_time()) +
       "\n";
  if (!j.request_id().empty()) o += "  request    " + j.request_id() + "\n";
  if (j.has_error())
    o += "  " + std::string(j.state() == v1::FAILED ? "error      " : "note       ") +
         v1::JobError::Reason_Name(j.error().reason()) + ": " + j.error().message() + "\n";
  if (!j.data_loss().empty()) o += "  DATA LOSS  " + j.data_loss() + "\n";
  if (j.has_summary()) {
    const auto& s = j.summary();
    o += "  summary    " + std::to_string(s.frames()) + " frames, " + fmt("%.4g", s.field_cycles()) +
         " field cycles, centroid dx " + fmt("%+.5g", s.displacement_x_m() * 1e3) + " mm";
    if (std::isfinite(s.displacement_per_cycle_mm()))
      o += ", " + fmt("%+.5g", s.displacement_per_cycle_mm()) + " mm per cycle";
    o += "\n";
    for (const auto& w : s.warnings()) o += "  WARNING    " + w + "\n";
  }
  return o;
}

std::string list_header() {
  char b[128];
  std::snprintf(b, sizeof b, "%-18s %-10s %8s %13s  %-12s %s\n", "NAME", "STATE", "PROGRESS", "FRAMES", "DAEMON",
                "DISPLAY NAME");
  return b;
}

std::string list_row(const v1::Job& j) {
  const std::string frames = std::to_string(j.progress().frames()) + "/" + std::to_string(j.progress().total_frames());
  char b[512];
  // DAEMON: which daemon of a pool runs (or ran) the job; "-" for a single daemon's jobs.
  const std::string daemon = j.daemon().empty() ? "-" : j.daemon().substr(0, 64);
  std::snprintf(b, sizeof b, "%-18s %-10s %8s %13s  %-12s %s\n", j.name().c_str(), state_name(j).c_str(),
                percent(j).c_str(), frames.c_str(), daemon.c_str(), j.display_name().substr(0, 200).c_str());
  return b;
}

std::string progress_line(const v1::Job& j) {
  constexpr int kWidth = 24;
  const double frac = std::clamp(j.progress().fraction(), 0.0, 1.0);
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(filled, '#');
  bar.append(kWidth - filled, '-');
  const auto& p = j.progress();
  std::string o = j.name() + " " + state_name(j) + " [" + bar + "] " + percent(j) + "  t " +
                  fmt("%.4g", p.simulated_time_s()) + "/" + fmt("%.4g", p.duration_s()) + " s  frames " +
                  std::to_string(p.frames()) + "/" + std::to_string(p.total_frames());
  if (compiling(j))
    o += "  compiling the model";
  else if (j.state() == v1::RUNNING)
    o += "  ETA " + format_duration(p.eta_s());
  return o;
}

std::string to_json(const google::protobuf::Message& m) {
  google::protobuf::util::JsonPrintOptions o;
  o.add_whitespace = true;
  o.preserve_proto_field_names = true;
  std::string out;
  if (!google::protobuf::util::MessageToJsonString(m, &out, o).ok()) return "{}\n";
  return out;
}

}  // namespace metachron::cli

#pragma once
// paper_checks crawl --resume: a seed study (hours per run) outgrows one sitting, so a run that
// already finished in --out is read back instead of run again. A run directory counts as done
// for a spec only when it holds summary.json (paper_checks writes it last) and its spec.json is
// that very spec: same preset, seed, overrides, reference deck. The same run over a shorter (or
// longer) duration is extended from its last checkpoint (--cycles 4 after --cycles 1). Anything
// else is not reused, and not overwritten either (the caller refuses it): a finished run of
// another spec is somebody's result. An unfinished run goes on from its checkpoint only when the
// checkpoint is this spec's (or the same run over a shorter duration); any other checkpoint is
// refused with the reason, never deleted: it may be hours of somebody's run. Used by
// bench/paper_checks.cpp, tested in tests/physics/test_run_store.cpp.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>

#include "core/checkpoint.h"
#include "core/util/units.h"
#include "spec/spec_io.h"

namespace metachron::paper {

// What paper_checks reads back from a finished run's summary.json.
struct StoredSummary {
  double displacement_per_cycle = NAN;  // mm per field cycle; NaN where the summary has null
  double mean_contact_nodes = NAN;      // NaN without floor contact
  double wall_seconds = NAN;
  bool rolled = false;
  double body_rotation_deg = NAN, max_abs_body_rotation_deg = NAN;
  bool complete = true;  // false: the run was stopped (its checkpoint resumes it)
};

struct StoredRun {
  enum State {
    kAbsent,       // no summary.json: not finished (or never started) - run it
    kSameSpec,     // finished, same spec: reuse `summary`
    kOtherSpec,    // finished, spec.json differs
    kShorterRun,   // finished, the same run over another solver.duration_s: extend it (--resume)
    kUnknownSpec,  // finished, but no spec.json to tell which spec it ran
  } state = kAbsent;
  StoredSummary summary;
};

namespace detail {
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
inline double number_or_nan(const google::protobuf::Struct& s, const std::string& key) {
  const auto it = s.fields().find(key);
  return it != s.fields().end() && it->second.has_number_value() ? it->second.number_value() : NAN;
}
}  // namespace detail

// Reads a summary.json written by ResultWriter (core/observe/output.h); throws, naming the
// file, when it is not JSON (a run killed while writing it) or has no crawl figure at all.
inline StoredSummary read_stored_summary(const std::filesystem::path& file) {
  namespace pb = google::protobuf;
  pb::Struct json;
  const auto status = pb::util::JsonStringToMessage(detail::read_text(file), &json);
  if (!status.ok()) throw std::runtime_error(file.string() + ": not a summary (" + std::string(status.message()) + ")");
  if (!json.fields().count("displacement_per_cycle_mm"))
    throw std::runtime_error(file.string() + ": not a summary (no displacement_per_cycle_mm)");
  StoredSummary s;
  if (auto c = json.fields().find("complete"); c != json.fields().end() && c->second.has_bool_value())
    s.complete = c->second.bool_value();
  s.displacement_per_cycle = detail::number_or_nan(json, "displacement_per_cycle_mm");
  s.wall_seconds = detail::number_or_nan(json, "wall_seconds");
  const auto& f = json.fields();
  if (auto c = f.find("contact"); c != f.end() && c->second.has_struct_value())
    s.mean_contact_nodes = detail::number_or_nan(c->second.struct_value(), "mean_contact_nodes");
  if (auto r = f.find("rolling"); r != f.end() && r->second.has_struct_value()) {
    const auto& rf = r->second.struct_value().fields();
    const auto rolled = rf.find("rolled");
    s.rolled = rolled != rf.end() && rolled->second.bool_value();
    s.body_rotation_deg = detail::number_or_nan(r->second.struct_value(), "body_rotation_deg");
    s.max_abs_body_rotation_deg = detail::number_or_nan(r->second.struct_value(), "max_abs_body_rotation_deg");
  }
  return s;
}

inline StoredRun find_stored_run(const std::filesystem::path& dir, const spec::JobSpec& spec) {
  StoredRun r;
  if (!std::filesystem::exists(dir / "summary.json")) return r;
  if (!std::filesystem::exists(dir / "spec.json")) {
    r.state = StoredRun::kUnknownSpec;
    return r;
  }
  // Compared as messages, not as text: the same spec printed by another build may differ in
  // white space or number formatting. The thread count is left out: it changes the wall time,
  // not the results (bit-identical for any thread count, docs/architecture.md).
  spec::JobSpec stored = spec::load_spec_file((dir / "spec.json").string()), wanted = spec;
  stored.mutable_solver()->clear_threads();
  wanted.mutable_solver()->clear_threads();
  if (!google::protobuf::util::MessageDifferencer::Equals(stored, wanted)) {
    stored.mutable_solver()->set_duration_s(wanted.solver().duration_s());
    r.state = google::protobuf::util::MessageDifferencer::Equals(stored, wanted) ? StoredRun::kShorterRun
                                                                                   : StoredRun::kOtherSpec;
    return r;
  }
  r.summary = read_stored_summary(dir / "summary.json");
  r.state = r.summary.complete ? StoredRun::kSameSpec : StoredRun::kAbsent;  // stopped: resume it
  return r;
}

// The checkpoint an unfinished run of `spec` goes on from. Absent file: nullopt (run from t = 0).
// `extend` is set when it is of the same run over a shorter duration. Throws, naming the file and
// what to do, when it cannot be read (damaged, another build's format), is of another spec or is
// already past this run's duration.
struct Resumable {
  Checkpoint checkpoint;
  bool extend = false;
};
inline std::optional<Resumable> resumable_checkpoint(const std::filesystem::path& file, const spec::JobSpec& spec) {
  if (!std::filesystem::exists(file)) return std::nullopt;
  Resumable r;
  try {
    r.checkpoint = read_checkpoint(file.string());
  } catch (const CheckpointError& e) {
    throw std::runtime_error(file.string() + ": " + e.what() + "; --resume cannot go on from it: build the revision "
                             "that wrote it, or move it away (or drop --resume) to start the run again");
  }
  const spec::Continuation how = spec::continuation(spec, r.checkpoint.fingerprint);
  if (how == spec::Continuation::kNone)
    throw std::runtime_error(file.string() + " is of another spec (its run's spec.json differs from this one, e.g. in "
                             "--reference-dir or a --set): --resume goes on only from the same spec; use another "
                             "--out, or move it away to start the run again");
  const double at_s = r.checkpoint.state.time * units::kSPerTime;
  if (at_s >= spec.solver().duration_s()) {
    std::ostringstream why;
    why << file.string() << " is of a longer run of this spec (at " << at_s << " s, this run lasts "
        << spec.solver().duration_s() << " s): ask for at least its --cycles, or use another --out";
    throw std::runtime_error(why.str());
  }
  r.extend = how == spec::Continuation::kOtherDuration;
  return r;
}

}  // namespace metachron::paper

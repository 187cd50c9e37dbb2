// `metachron run`: spec -> scene -> model -> run, frames streamed to the result files.
#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <iostream>
#include <optional>

#include <spdlog/spdlog.h>

#include "clients/cli/job.h"
#include "clients/cli/progress.h"
#include "clients/cli/report.h"
#include "core/observe/output.h"
#include "core/observe/vtk.h"
#include "core/simulation.h"
#include "core/util/units.h"
#include "spec/validate.h"

namespace metachron::cli {

namespace {

std::atomic<bool> g_interrupted{false};

// First Ctrl-C: stop cooperatively (the run ends at its next poll, results are kept).
// A second one: the default action, for a user who does not want to wait.
extern "C" void on_sigint(int) {
  g_interrupted.store(true);
  std::signal(SIGINT, SIG_DFL);
}

std::string job_name(const Job& job) {
  if (!job.spec.name().empty()) return job.spec.name();
  return std::filesystem::path(job.spec_path).stem().string();
}

double checkpoint_interval(const Args& args, const Model& model) {
  if (args.checkpoint_every) return *args.checkpoint_every * units::kTimePerS;
  return default_checkpoint_interval(model);
}

ProgressMode progress_mode(const Args& args) {
  return args.quiet ? ProgressMode::kNone : parse_progress_mode(args.progress);
}

// The model, with a line before and after its preparation where progress is shown.
Model prepare_with_notice(const Args& args, const Job& job) {
  CompileNotice notice(progress_mode(args));
  Model model = prepare_job(job).model;
  notice.done(model.node_count, model.mesh.element_count(), model.time_step);
  return model;
}

// Runs `model` into out_dir (fresh, or from `resume`), checkpointing as it goes; the exit code.
int execute(const Args& args, const Job& job, const Model& model, const std::string& out_dir,
            const Checkpoint* resume) {
  const std::string checkpoint_path = out_dir + "/checkpoint.bin";
  std::optional<ResultWriter> writer;
  if (resume)
    writer.emplace(out_dir, resume->files);
  else
    writer.emplace(out_dir);
  std::optional<VtkWriter> vtk;  // full-state frames for ParaView: OUT/vtk/
  if (model.output.full_state_every > 0) {
    vtk.emplace(out_dir + "/vtk", model);
    if (resume) vtk->resume_after(resume->frame_index);
  }
  if (!resume) spec::save_spec_file(job.spec, out_dir + "/spec.json");  // what ran, overrides included

  ProgressBar bar(progress_mode(args));
  RunHooks hooks;
  hooks.on_frame = [&](const Frame& f) {
    writer->write_frame(f);
    if (vtk) vtk->write_frame(f);
  };
  hooks.on_progress = [&](const Progress& p) { bar.update(p); };
  hooks.cancelled = [] { return g_interrupted.load(); };
  hooks.checkpoint_interval = checkpoint_interval(args, model);
  const std::string print = spec::fingerprint(job.spec);
  hooks.on_checkpoint = [&](Checkpoint& c) {
    c.fingerprint = print;
    c.base_dir = job.options.base_dir;
    c.files = writer->sizes();  // flushed: the files hold every frame the checkpoint claims
    write_checkpoint(checkpoint_path, c);
  };
  g_interrupted.store(false);
  std::signal(SIGINT, on_sigint);

  const RunResult result = run(model, hooks, resume);
  std::signal(SIGINT, SIG_DFL);
  bar.finish();
  writer->flush();
  const bool cancelled = result.status == RunStatus::kCancelled;
  writer->write_summary(result.summary);  // last; "complete": false for a stopped run

  if (!args.quiet) print_summary(std::cout, job_name(job), result.summary, out_dir, cancelled);
  if (cancelled && !args.quiet)
    std::cout << "  interrupted: `metachron run --resume " << out_dir
              << "` goes on from the last checkpoint (taken every "
              << hooks.checkpoint_interval * units::kSPerTime << " s of simulated time)\n";
  if (cancelled) return kExitInterrupted;
  if (args.plot) {
    if (!args.quiet) std::cout << "  plots       (metachron plot " << out_dir << ")\n";
    std::cout.flush();
    return draw_plots(out_dir, std::nullopt);
  }
  if (!args.quiet) std::cout << "  figures     metachron plot " << out_dir << "\n";
  return kExitOk;
}

bool summary_complete(const std::string& path) {
  std::ifstream f(path);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return f && text.find("\"complete\": true") != std::string::npos;
}

// `--resume DIR --set solver.duration_s=S`: DIR's spec with that one field changed, validated.
spec::JobSpec longer_spec(const Args& args, spec::JobSpec spec) {
  constexpr const char* kPath = "solver.duration_s";
  for (const auto& s : args.sets) {
    if (s.rfind(std::string(kPath) + "=", 0) != 0)
      throw UsageError("run --resume DIR: --set may change only " + std::string(kPath) + " (to extend the run), not '" + s + "'");
    spec::apply_override(spec, s);
  }
  if (auto errors = spec::validate(spec); !errors.empty()) throw spec::SpecError(std::move(errors));
  return spec;
}

int resume_run(const Args& args) {
  const std::string dir = *args.resume;
  if (args.preset || !args.positional.empty() || args.out || args.checkpoint_every)
    throw UsageError("run --resume DIR takes only --set solver.duration_s=S, --threads and --quiet: the spec and "
                     "the output are DIR's");
  namespace fs = std::filesystem;
  if (!fs::exists(dir + "/spec.json")) throw BadInput(dir + ": not a run directory (no spec.json)");
  Job job;
  job.spec_path = dir + "/spec.json";
  const spec::JobSpec stored = spec::load_spec_file(job.spec_path);
  job.spec = longer_spec(args, stored);
  const bool extend = job.spec.solver().duration_s() != stored.solver().duration_s();
  if (!extend && summary_complete(dir + "/summary.json")) {
    std::cout << dir << ": the run has finished already (summary.json); nothing to resume\n";
    return kExitOk;
  }
  Checkpoint c;
  try {
    c = read_checkpoint(dir + "/checkpoint.bin");
  } catch (const CheckpointError& e) {
    throw BadInput(std::string(e.what()) + " (a run stopped before its first checkpoint must be started again)");
  }
  job.options.base_dir = c.base_dir;
  // kOtherDuration without --set: an extension stopped after it rewrote spec.json.
  if (spec::continuation(job.spec, c.fingerprint) == spec::Continuation::kNone)
    throw BadInput(dir + "/checkpoint.bin: taken for another spec than " + dir + "/spec.json; cannot resume");
  const double checkpoint_s = c.state.time * units::kSPerTime;
  if (!(job.spec.solver().duration_s() > checkpoint_s * (1 + 1e-12)))
    throw BadInput("solver.duration_s: " + std::to_string(job.spec.solver().duration_s()) + " s must be after the " +
                   dir + "/checkpoint.bin's t = " + std::to_string(checkpoint_s) + " s, where the run goes on from");
  if (args.threads) job.spec.mutable_solver()->set_threads(static_cast<unsigned>(*args.threads));
  const Model model = prepare_with_notice(args, job);  // before DIR changes: a model that fails leaves it as it was
  if (extend) {
    // The shorter run's end marker first: a stop in between leaves a run to resume, not a
    // finished run with the longer spec.
    fs::remove(dir + "/summary.json");
    spec::save_spec_file(job.spec, job.spec_path);
  }
  if (!args.quiet) {
    std::cout << "resuming " << dir << " at t = " << checkpoint_s << " s (frame " << c.frame_index << ")";
    if (extend) std::cout << ", extended from " << stored.solver().duration_s() << " to " << job.spec.solver().duration_s() << " s";
    std::cout << "\n";
  }
  return execute(args, job, model, dir, &c);
}

}  // namespace

int cmd_run(const Args& args) {
  if (args.resume) return resume_run(args);
  const std::string out_dir = require_out(args, "run");
  const Job job = load_job(args, "run");
  const Model model = prepare_with_notice(args, job);
  if (model.stable_time_step > 0 && model.time_step > model.stable_time_step)
    spdlog::warn("warning: solver.time_step_s: {:g} s is above the estimated stability limit {:g} s; "
                 "the run may diverge (0 = automatic)",
                 model.time_step * units::kSPerTime, model.stable_time_step * units::kSPerTime);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  // A fresh run: an earlier run's end marker and checkpoint in this folder no longer apply.
  std::filesystem::remove(out_dir + "/summary.json", ec);
  std::filesystem::remove(out_dir + "/checkpoint.bin", ec);
  return execute(args, job, model, out_dir, nullptr);
}

}  // namespace metachron::cli

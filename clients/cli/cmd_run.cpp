// `metachron run`: spec -> scene -> model -> run, frames streamed to the result files.
#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <optional>

#include <spdlog/spdlog.h>

#include "clients/cli/job.h"
#include "clients/cli/progress.h"
#include "clients/cli/report.h"
#include "core/observe/output.h"
#include "core/observe/vtk.h"
#include "core/simulation.h"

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

}  // namespace

int cmd_run(const Args& args) {
  const std::string out_dir = require_out(args, "run");
  const Job job = load_job(args, "run");
  const Scene scene = build_scene(job);
  const Model model = compile_model(scene);
  if (model.stable_time_step > 0 && model.time_step > model.stable_time_step)
    spdlog::warn("warning: solver.time_step_s: {:g} s is above the estimated stability limit {:g} s; "
                 "the run may diverge (0 = automatic)",
                 model.time_step * 1e-3, model.stable_time_step * 1e-3);

  ResultWriter writer(out_dir);
  std::optional<VtkWriter> vtk;  // full-state frames for ParaView: OUT/vtk/
  if (model.output.full_state_every > 0) vtk.emplace(out_dir + "/vtk", model);
  spec::save_spec_file(job.spec, out_dir + "/spec.json");  // what ran, overrides included

  ProgressBar bar(!args.quiet);
  RunHooks hooks;
  hooks.on_frame = [&](const Frame& f) {
    writer.write_frame(f);
    if (vtk) vtk->write_frame(f);
  };
  hooks.on_progress = [&](const Progress& p) { bar.update(p); };
  hooks.cancelled = [] { return g_interrupted.load(); };
  g_interrupted.store(false);
  std::signal(SIGINT, on_sigint);

  RunResult result;
  try {
    result = run(model, hooks);
  } catch (const std::invalid_argument& e) {  // e.g. a solver method the core lacks
    throw BadInput(e.what());
  }
  std::signal(SIGINT, SIG_DFL);
  bar.finish();
  writer.write_summary(result.summary);
  writer.flush();

  const bool cancelled = result.status == RunStatus::kCancelled;
  if (!args.quiet) print_summary(std::cout, job_name(job), result.summary, out_dir, cancelled);
  return cancelled ? kExitInterrupted : kExitOk;
}

}  // namespace metachron::cli

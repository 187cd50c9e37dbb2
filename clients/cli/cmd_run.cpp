// `metachron run`: spec -> scene -> model -> run, frames streamed to the result files.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <iostream>
#include <mutex>
#include <optional>

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <spdlog/spdlog.h>

#include "clients/cli/job.h"
#include "clients/cli/progress.h"
#include "clients/cli/report.h"
#include "core/observe/output.h"
#include "core/observe/scatter.h"
#include "core/observe/vtk.h"
#include "core/replicas.h"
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
// `own_signals`: this run installs the Ctrl-C handler (replicas share one, installed around
// all of them).
int execute(const Args& args, const Job& job, const Model& model, const std::string& out_dir,
            const Checkpoint* resume, bool own_signals = true) {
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
  if (own_signals) {
    g_interrupted.store(false);
    std::signal(SIGINT, on_sigint);
  }

  const RunResult result = run(model, hooks, resume);
  if (own_signals) std::signal(SIGINT, SIG_DFL);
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

// Goes on with the run in `dir` (one seed) from its checkpoint, or extends it (--set
// solver.duration_s); a finished run is left as it is.
int resume_dir(const Args& args, const std::string& dir, bool own_signals) {
  namespace fs = std::filesystem;
  if (!fs::exists(dir + "/spec.json")) throw BadInput(dir + ": not a run directory (no spec.json)");
  Job job;
  job.spec_path = dir + "/spec.json";
  const spec::JobSpec stored = spec::load_spec_file(job.spec_path);
  job.spec = longer_spec(args, stored);
  const bool extend = job.spec.solver().duration_s() != stored.solver().duration_s();
  if (!extend && summary_complete(dir + "/summary.json")) {
    if (own_signals) std::cout << dir << ": the run has finished already (summary.json); nothing to resume\n";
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
  if (args.threads && own_signals) job.spec.mutable_solver()->set_threads(static_cast<unsigned>(*args.threads));
  const Model model = own_signals ? prepare_with_notice(args, job) : prepare_job(job).model;  // before DIR changes: a model that fails leaves it as it was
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
  return execute(args, job, model, dir, &c, own_signals);
}

// ---- Replicas (solver.replicas > 1; core/replicas.h): OUT/seed-S/ each, OUT/replicas.json ----

std::string replica_folder(std::uint64_t seed) { return "seed-" + std::to_string(seed); }

// The spec of one replica: its seed, one thread, one run.
spec::JobSpec replica_spec(const spec::JobSpec& spec, std::uint64_t seed) {
  spec::JobSpec r = spec;
  r.mutable_solver()->set_seed(seed);
  r.mutable_solver()->set_replicas(0);
  r.mutable_solver()->set_threads(1);
  return r;
}

// One replica's figures as its run folder holds them (a run that has not finished, or whose
// summary cannot be read, is incomplete).
ReplicaFigures stored_figures(const std::string& dir) {
  ReplicaFigures f;
  f.complete = false;
  std::ifstream in(dir + "/summary.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  google::protobuf::Struct s;
  if (!in || !google::protobuf::util::JsonStringToMessage(text, &s).ok()) return f;
  auto number = [](const google::protobuf::Struct& st, const char* key) {
    const auto it = st.fields().find(key);
    return it != st.fields().end() && it->second.has_number_value() ? it->second.number_value() : NAN;
  };
  auto object = [&](const char* key) -> const google::protobuf::Struct* {
    const auto it = s.fields().find(key);
    return it != s.fields().end() && it->second.has_struct_value() ? &it->second.struct_value() : nullptr;
  };
  const auto done = s.fields().find("complete");
  f.complete = done != s.fields().end() && done->second.bool_value();
  f.displacement_per_cycle = number(s, "displacement_per_cycle_mm");
  f.wall_seconds = number(s, "wall_seconds");
  if (const auto* r = object("rolling")) {
    f.body_rotation_deg = number(*r, "body_rotation_deg");
    const auto it = r->fields().find("rolled");
    f.rolled = it != r->fields().end() && it->second.bool_value() ? 1.0 : 0.0;
  }
  if (const auto* c = object("contact")) {
    f.mean_contact_nodes = number(*c, "mean_contact_nodes");
    f.liftoffs = number(*c, "liftoffs");
  }
  return f;
}

std::string signed_mm(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%+.3f", v);
  return b;
}

// Runs (or, with `resume`, goes on with) every replica of `job` in OUT, up to solver.threads at
// once, then writes OUT/replicas.json. A replica that fails is reported and left incomplete;
// the others still run.
int run_replicas(const Args& args, const Job& job, const Model& model, const std::string& out_dir, bool resume) {
  const std::vector<std::uint64_t> seeds = replica_seeds(model.solver);
  const int n = static_cast<int>(seeds.size()), parallel = std::max(1, model.solver.threads);
  if (!resume) spec::save_spec_file(job.spec, out_dir + "/spec.json");
  Args quiet = args;
  quiet.quiet = true;
  quiet.plot = false;
  if (!args.quiet)
    std::cout << "replicas: " << n << " runs with seeds " << seeds.front() << ".." << seeds.back() << ", " << std::min(n, parallel)
              << " at a time (one thread each), in " << out_dir << "/seed-S/\n";
  std::vector<std::string> folders(n);
  std::vector<int> codes(n, kExitOk);
  std::mutex print;
  g_interrupted.store(false);
  std::signal(SIGINT, on_sigint);
  for (int r = 0; r < n; ++r) folders[r] = replica_folder(seeds[r]);
  for_each_replica(n, parallel, [&](int r) {
    if (g_interrupted.load()) return;  // stopped: the replicas not begun are left for --resume
    const std::string dir = out_dir + "/" + folders[r];
    try {
      namespace fs = std::filesystem;
      // A replica stopped before its first checkpoint has nothing to go on from: run it again.
      if (resume && fs::exists(dir + "/spec.json") &&
          (fs::exists(dir + "/checkpoint.bin") || summary_complete(dir + "/summary.json"))) {
        codes[r] = resume_dir(quiet, dir, false);
      } else {
        Job one = job;
        one.spec = replica_spec(job.spec, seeds[r]);
        fs::create_directories(dir);
        fs::remove(dir + "/summary.json");
        fs::remove(dir + "/checkpoint.bin");
        codes[r] = execute(quiet, one, replica_model(model, seeds[r]), dir, nullptr, false);
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(print);
      std::cerr << "metachron: replica seed " << seeds[r] << ": " << e.what() << "\n";
      codes[r] = kExitFailure;
      return;
    }
    const ReplicaFigures f = stored_figures(dir);
    if (!args.quiet) {
      std::lock_guard<std::mutex> lock(print);
      std::cout << "  seed " << seeds[r] << ": " << (f.complete ? "" : "incomplete, ")
                << (std::isfinite(f.displacement_per_cycle) ? signed_mm(f.displacement_per_cycle) + " mm per cycle"
                                                            : std::string("no whole field cycle"))
                << ", " << std::lround(f.wall_seconds) << " s\n";
    }
  });
  std::signal(SIGINT, SIG_DFL);
  std::vector<ReplicaFigures> figures;
  for (int r = 0; r < n; ++r) figures.push_back(stored_figures(out_dir + "/" + folders[r]));
  spec::write_file_atomically(out_dir + "/replicas.json", replicas_json(seeds, folders, figures));
  std::vector<double> crawl;
  int unfinished = 0;
  for (const auto& f : figures) {
    if (!f.complete) ++unfinished;
    else if (std::isfinite(f.displacement_per_cycle)) crawl.push_back(f.displacement_per_cycle);
  }
  if (!args.quiet && !crawl.empty()) {
    const Scatter sc = scatter(crawl);
    std::cout << "  crawl       " << signed_mm(sc.mean) << " mm per field cycle over " << sc.n << " finished replica"
              << (sc.n == 1 ? "" : "s");
    if (unfinished) std::cout << " (" << unfinished << " of " << n << " not finished)";
    if (sc.n >= 2) {
      char b[96];
      std::snprintf(b, sizeof b, " (sd %.3f, standard error %.3f)", sc.sd, sc.se());
      std::cout << b;
    }
    std::cout << "\n  replicas    " << out_dir << "/replicas.json\n";
  }
  if (g_interrupted.load()) {
    if (!args.quiet)
      std::cout << "  interrupted: `metachron run --resume " << out_dir << "` goes on with every unfinished replica\n";
    return kExitInterrupted;
  }
  for (int c : codes)
    if (c != kExitOk) return c;
  return kExitOk;
}

int resume_run(const Args& args) {
  const std::string dir = *args.resume;
  if (args.preset || !args.positional.empty() || args.out || args.checkpoint_every)
    throw UsageError("run --resume DIR takes only --set solver.duration_s=S, --threads and --quiet: the spec and "
                     "the output are DIR's");
  if (!std::filesystem::exists(dir + "/spec.json")) throw BadInput(dir + ": not a run directory (no spec.json)");
  Job job;
  job.spec_path = dir + "/spec.json";
  job.spec = longer_spec(args, spec::load_spec_file(job.spec_path));
  if (job.spec.solver().replicas() <= 1) return resume_dir(args, dir, true);
  // The replicas' folder: each replica goes on (or is extended) in DIR/seed-S/.
  if (args.threads) job.spec.mutable_solver()->set_threads(static_cast<unsigned>(*args.threads));
  const Model model = prepare_with_notice(args, job);
  spec::save_spec_file(job.spec, job.spec_path);
  return run_replicas(args, job, model, dir, true);
}

}  // namespace

int cmd_run(const Args& args) {
  if (args.resume) return resume_run(args);
  const std::string out_dir = require_out(args, "run");
  const Job job = load_job(args, "run");
  const Model model = prepare_with_notice(args, job);
  if (model.solver.method == SolverMethod::kExplicit && model.stable_time_step > 0 &&
      model.time_step > model.stable_time_step)
    spdlog::warn("warning: solver.time_step_s: {:g} s is above the estimated stability limit {:g} s; "
                 "the run may diverge (0 = automatic)",
                 model.time_step * units::kSPerTime, model.stable_time_step * units::kSPerTime);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  // A fresh run: an earlier run's end marker and checkpoint in this folder no longer apply.
  std::filesystem::remove(out_dir + "/summary.json", ec);
  std::filesystem::remove(out_dir + "/checkpoint.bin", ec);
  if (model.solver.replicas > 1) {
    std::filesystem::remove(out_dir + "/replicas.json", ec);
    return run_replicas(args, job, model, out_dir, false);
  }
  return execute(args, job, model, out_dir, nullptr);
}

}  // namespace metachron::cli

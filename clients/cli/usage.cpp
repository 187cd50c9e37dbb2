#include "clients/cli/cli.h"
#include "clients/cli/remote/remote.h"

namespace metachron::cli {

namespace {

constexpr const char* kRun =
    "metachron run SPEC.json|--preset NAME [--reference-dir DIR|--decks] --out DIR [--set path=value ...]\n"
    "              [--cycles N]\n"
    "              [--threads N] [--quiet] [--checkpoint-every S] [--plot] [--progress MODE]\n"
    "metachron run --resume DIR [--set solver.duration_s=S] [--threads N] [--quiet]\n"
    "  Runs the job in this process and writes DIR/tips.csv, friction.csv, centroid.csv,\n"
    "  summary.json and spec.json (the spec as run, overrides applied). A progress bar is\n"
    "  shown on a terminal; a short summary is printed at the end. Ctrl-C stops the run\n"
    "  early and keeps what it wrote (exit 130). With output.full_state_every > 0 it also\n"
    "  writes DIR/vtk/frame_NNNNNN.vtu and DIR/vtk/frames.pvd (ParaView). --preset NAME runs a\n"
    "  preset (see `metachron presets`) instead of a spec file.\n"
    "  Every 1/20 of the simulated duration (--checkpoint-every S simulated seconds; 0 = none)\n"
    "  it writes DIR/checkpoint.bin; after a stop or a crash, --resume DIR goes on from the\n"
    "  last one and ends with the same files as a run never stopped. With\n"
    "  --set solver.duration_s=S it extends the run in DIR, finished or not, to S simulated\n"
    "  seconds: it goes on from the last checkpoint and ends with the files of a run of S\n"
    "  seconds (DIR's spec.json and summary.json become the longer run's).\n"
    "  --plot draws the figures into DIR/plots at the end (metachron plot DIR).\n"
    "  --progress auto|bar|log|none: the bar (auto: on a terminal only) or, for logs, a line at\n"
    "  the start, every 10 s and at the end.\n";
constexpr const char* kValidate =
    "metachron validate SPEC.json [--set path=value ...]\n"
    "  Checks the spec, including what needs the mesh (list lengths, node selections, the\n"
    "  data file). Prints OK, or every problem as `field.path: reason` (exit 2).\n";
constexpr const char* kExport =
    "metachron export-lammps SPEC.json --out DIR [--set path=value ...]\n"
    "  Writes the compiled model as a LAMMPS data file, per-node magnetic and gravity force\n"
    "  files and a deck snippet (the reference's layout) and prints the files written.\n";
constexpr const char* kPresets =
    "metachron presets\n"
    "  Lists the paper's scenarios as presets, one per line: name, then what it sets.\n"
    "metachron preset NAME [--reference-dir DIR | --decks]\n"
    "  Prints the preset's full spec (protobuf JSON), ready for --set or editing. Without\n"
    "  --reference-dir: native meshes with the paper's parameters; with it: the reference\n"
    "  deck's own data file under DIR (the layout of shared/reference), path made absolute.\n"
    "  --decks finds DIR itself: $METACHRON_REFERENCE_DIR, then the cache that\n"
    "  scripts/fetch-reference.sh fills (~/.cache/metachron/reference), then ../shared/reference\n"
    "  beside the checkout, and says on stderr which it used.\n";
constexpr const char* kPlot =
    "metachron plot RUN_DIR [--out DIR]\n"
    "  Draws the paper's figures from a run folder (metachron run --out, metachron results):\n"
    "  tip paths over the last field cycle, tip and centroid x against time, the friction and\n"
    "  contact map per cilium, as PNG and SVG in DIR (default RUN_DIR/plots), with plots.json\n"
    "  holding the plotted data. Given a study folder of run folders instead (a sweep,\n"
    "  paper_checks crawl --out), it draws the crawl per field cycle against the wave vector,\n"
    "  one point per group of runs that differ only in their seed (every other spec\n"
    "  parameter that differs between runs names a group in the legend), the seeds' sd as\n"
    "  error bars (study_crawl).\n"
    "  Runs /usr/bin/python3 -m metachron.plot (python3-matplotlib; METACHRON_PYTHON picks\n"
    "  another interpreter).\n";
constexpr const char* kOptimize =
    "metachron optimize STUDY.json [--out DIR] [--local N | --server A,B,... [--pool]] [--resume]\n"
    "                   [--storage postgresql://...] [--wall-s S]\n"
    "  A design study (docs/design.md): the parameters of STUDY.json varied by Optuna (TPE,\n"
    "  CMA-ES or random), each trial run locally with this CLI (--local N at once) or as jobs\n"
    "  on daemons, its objective read from the runs' summary.json; the study's state in\n"
    "  DIR/study.db (default: STUDY's folder / its name) or the --storage database (a pool's\n"
    "  PostgreSQL), so --resume goes on after Ctrl-C or a crash. Writes DIR/trials.csv,\n"
    "  DIR/best_spec.json, history, slices and importance plots. --wall-s S starts no trial\n"
    "  after S seconds (a study that must stop between trials; --resume goes on).\n";
constexpr const char* kCommon =
    "Options:\n"
    "  --set path=value  override a spec field by its protobuf path, e.g.\n"
    "                    --set field.magnitude_t=0.04  --set solver.method=EXPLICIT\n"
    "                    --set magnetization.per_cilium_deg=90,60,30\n"
    "                    --set constraints.clamped[0].max_m.z=0.001\n"
    "  --threads N       worker threads (1..64), overrides solver.threads\n"
    "  --cycles N        run N whole field cycles after the field starts (sets solver.duration_s\n"
    "                    to field.start_time_s + N periods; the rolling preset: 0.3 s + N x 12.0005 s)\n"
    "  --out DIR         output directory (created if needed)\n"
    "  --quiet           no progress bar and no summary on stdout\n"
    "  --help            this text\n"
    "Spec files are protobuf JSON of metachron.v1.JobSpec (proto/metachron/v1/jobspec.proto);\n"
    "relative paths inside a spec are resolved against the spec file's directory.\n"
    "Exit codes: 0 ok, 2 bad usage or spec, 1 other failure.\n";

}  // namespace

std::string usage(const std::string& command) {
  if (command == "run") return std::string(kRun) + "\n" + kCommon;
  if (command == "validate") return std::string(kValidate) + "\n" + kCommon;
  if (command == "export-lammps") return std::string(kExport) + "\n" + kCommon;
  if (command == "presets" || command == "preset") return std::string(kPresets);
  if (command == "plot") return std::string(kPlot);
  if (command == "optimize") return std::string(kOptimize);
  if (is_remote_command(command)) return remote_usage(command);
  return std::string(
             "metachron: a fast simulator of magnetic cilia carpets.\n\n"
             "Commands:\n") +
         kRun + kValidate + kExport + kPresets + kPlot + kOptimize + remote_usage("") + "\n" + kCommon;
}

}  // namespace metachron::cli

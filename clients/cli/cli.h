#pragma once
// The `metachron` command line: parsed arguments, exit codes and the subcommands.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "clients/cli/remote/remote_args.h"

namespace metachron::cli {

// Exit codes (docs/service.md): 0 ok, 2 bad usage or spec, 1 any other failure.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInterrupted = 130;  // SIGINT: the run stopped early, results kept

// Bad command line: exit 2 with the message and a pointer to --help.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A spec that validates but cannot be built or run (compile()'s ModelError): exit 2.
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Args {
  std::string command;                   // "run", "validate", "export-lammps", "help"
  std::vector<std::string> positional;   // SPEC.json
  std::optional<std::string> out;        // --out DIR
  std::vector<std::string> sets;         // --set path=value, in order
  std::optional<int> threads;            // --threads N
  bool quiet = false;                    // --quiet: no progress bar, no summary on stdout
  bool help = false;                     // --help / -h
  std::optional<std::string> preset;         // run --preset NAME (instead of SPEC.json)
  std::optional<std::string> reference_dir;  // --reference-dir DIR: presets on the decks' meshes
  bool decks = false;                        // --decks: the same, DIR found as spec/reference_dir.h says
  std::optional<std::string> resume;         // run --resume DIR: go on from DIR/checkpoint.bin
  std::optional<double> checkpoint_every;    // run --checkpoint-every S (simulated s; 0 = none)
  std::optional<int> cycles;                 // run --cycles N: duration = field start + N periods
  bool plot = false;                         // run --plot: draw the figures at the end
  std::string progress = "auto";             // run --progress auto|bar|log|none
  RemoteArgs remote;                     // --server, --watch, --json, ... (daemon commands)
};

// argv[1..] -> Args; throws UsageError naming the bad option.
Args parse_args(int argc, const char* const* argv);

// Usage text: all commands (command empty) or one command's.
std::string usage(const std::string& command = "");

int cmd_run(const Args& args);
int cmd_validate(const Args& args);
int cmd_export_lammps(const Args& args);
int cmd_presets(const Args& args);  // list the presets
int cmd_preset(const Args& args);   // print one preset's spec JSON
int cmd_plot(const Args& args);     // figures from a run folder (the Python package)
// `metachron optimize ...`: its arguments handed to the Python package as they are.
int cmd_optimize(int argc, const char* const* argv);
// /usr/bin/python3 -m metachron.MODULE ARGS with PACKAGE_DIR first on PYTHONPATH; its exit status
// as the CLI's (2 bad input).
int run_python(const std::string& module, const std::string& package_dir, const std::vector<std::string>& args);
// The figures of run_dir into out (default run_dir/plots); the exit code of the plotter.
int draw_plots(const std::string& run_dir, const std::optional<std::string>& out);

// Runs the command, catching everything: no input makes the process crash.
int dispatch(int argc, const char* const* argv);

}  // namespace metachron::cli

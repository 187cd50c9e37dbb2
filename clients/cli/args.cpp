// Command-line parsing: `metachron COMMAND [SPEC] [options]`; options may come in any order,
// as `--opt VALUE` or `--opt=VALUE`.
#include <cerrno>
#include <cstdlib>

#include "clients/cli/cli.h"

namespace metachron::cli {

namespace {

int parse_threads(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < 1 || v > 64)
    throw UsageError("--threads: '" + text + "' must be an integer in 1..64");
  return static_cast<int>(v);
}

}  // namespace

Args parse_args(int argc, const char* const* argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    std::optional<std::string> inline_value;
    if (arg.starts_with("--"))
      if (const std::size_t eq = arg.find('='); eq != std::string::npos) {
        inline_value = arg.substr(eq + 1);
        arg.resize(eq);
      }
    // The value of an option: "--opt=VALUE" or the next argument.
    auto value = [&]() -> std::string {
      if (inline_value) return *inline_value;
      if (i + 1 >= argc) throw UsageError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      a.help = true;
    } else if (arg == "--out" || arg == "-o") {
      a.out = value();
      if (a.out->empty()) throw UsageError("--out needs a directory");
    } else if (arg == "--set") {
      a.sets.push_back(value());
    } else if (arg == "--threads") {
      a.threads = parse_threads(value());
    } else if (arg == "--preset") {
      a.preset = value();
      if (a.preset->empty()) throw UsageError("--preset needs a name (see metachron presets)");
    } else if (arg == "--decks") {
      a.decks = true;
    } else if (arg == "--reference-dir") {
      a.reference_dir = value();
      if (a.reference_dir->empty()) throw UsageError("--reference-dir needs a directory");
    } else if (arg == "--resume") {
      a.resume = value();
      if (a.resume->empty()) throw UsageError("--resume needs a run directory");
    } else if (arg == "--cycles") {
      const std::string text = value();
      char* end = nullptr;
      const long n = std::strtol(text.c_str(), &end, 10);
      if (end == text.c_str() || *end != '\0' || n < 1 || n > 10000)
        throw UsageError("--cycles: '" + text + "' must be a whole number of field cycles in [1, 10000]");
      a.cycles = static_cast<int>(n);
    } else if (arg == "--checkpoint-every") {
      const std::string text = value();
      char* end = nullptr;
      const double s = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !(s >= 0) || s > 1e4)
        throw UsageError("--checkpoint-every: '" + text + "' must be simulated seconds in [0, 1e4] (0 = none)");
      a.checkpoint_every = s;
    } else if (arg == "--progress") {
      a.progress = value();
      if (a.progress != "auto" && a.progress != "bar" && a.progress != "log" && a.progress != "none")
        throw UsageError("--progress: '" + a.progress + "' must be auto, bar, log or none");
    } else if (arg == "--plot") {
      a.plot = true;
    } else if (arg == "--quiet" || arg == "-q") {
      a.quiet = true;
    } else if (arg == "--version") {
      a.command = "version";
    } else if (parse_remote_option(arg, value, a.remote)) {
      // a daemon option (clients/cli/remote/remote_args.cpp)
    } else if (arg.size() > 1 && arg[0] == '-') {
      throw UsageError("unknown option '" + arg + "'");
    } else if (a.command.empty()) {
      a.command = arg;
    } else {
      a.positional.push_back(arg);
    }
  }
  if (a.command.empty()) a.command = "help";
  return a;
}

}  // namespace metachron::cli

// The commands the Python package carries: `metachron plot RUN_DIR [--out DIR]` (the paper's
// figures, clients/python/metachron/plot.py, Debian's python3-matplotlib) and `metachron
// optimize STUDY.json ...` (design studies, optimize.py, python3-optuna). The CLI only finds the
// interpreter and the package and hands over; the figures and the studies are the package's.
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "clients/cli/cli.h"

namespace metachron::cli {

namespace {
// Debian's interpreter carries the python3-* packages; another python3 on PATH may not.
std::string interpreter() {
  if (const char* p = std::getenv("METACHRON_PYTHON"); p && *p) return p;
  if (std::filesystem::exists("/usr/bin/python3")) return "/usr/bin/python3";
  return "python3";
}
}  // namespace

int cmd_plot(const Args& args) {
  if (args.positional.size() != 1) throw UsageError("plot: expects one RUN_DIR (a folder written by `metachron run`, or a folder of them)");
  if (!args.sets.empty() || args.threads || args.preset || args.resume || args.plot)
    throw UsageError("plot: takes RUN_DIR and --out DIR only");
  return draw_plots(args.positional[0], args.out);
}

int draw_plots(const std::string& run_dir, const std::optional<std::string>& out) {
  if (!std::filesystem::is_directory(run_dir)) throw BadInput("plot: " + run_dir + ": no such folder");
  std::vector<std::string> args = {run_dir};
  if (out) args.insert(args.end(), {"--out", *out});
  return run_python("plot", METACHRON_PYTHON_PACKAGE_DIR, args);
}

int cmd_optimize(int argc, const char* const* argv) {
#ifdef METACHRON_PYTHON_STUBS_DIR
  // The study's local trials run with this very binary.
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec && !std::getenv("METACHRON_CLI")) setenv("METACHRON_CLI", self.c_str(), 1);
  std::vector<std::string> args(argv + 2, argv + argc);
  return run_python("optimize", METACHRON_PYTHON_STUBS_DIR, args);
#else
  (void)argc;
  (void)argv;
  throw BadInput("optimize: needs the Python client's stubs, built with the server (METACHRON_BUILD_SERVER=ON)");
#endif
}

int run_python(const std::string& module, const std::string& package_dir, const std::vector<std::string>& args) {
  std::string path = package_dir;
  if (const char* old = std::getenv("PYTHONPATH"); old && *old) path += std::string(":") + old;
  setenv("PYTHONPATH", path.c_str(), 1);
  const std::string python = interpreter();
  std::vector<std::string> argv = {python, "-m", "metachron." + module};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(module + ": cannot start " + python + ": " + std::strerror(errno));
  if (pid == 0) {
    execvp(cargv[0], cargv.data());
    std::fprintf(stderr, "metachron: %s: cannot run %s (%s); install the python3 packages (scripts/setup.sh)\n",
                 module.c_str(), cargv[0], std::strerror(errno));
    _exit(kExitFailure);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(module + ": waiting for " + python + " failed");
  if (WIFEXITED(status)) return WEXITSTATUS(status) == 0 ? kExitOk : WEXITSTATUS(status) == 2 ? kExitBadInput : kExitFailure;
  return kExitFailure;
}

}  // namespace metachron::cli

// `metachron plot RUN_DIR [--out DIR]`: the paper's figures from a run folder, drawn by the
// Python package (clients/python/metachron/plot.py, Debian's python3-matplotlib). The CLI only
// finds the interpreter and the package and hands over; the figures are the package's.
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
  std::string path = METACHRON_PYTHON_PACKAGE_DIR;
  if (const char* old = std::getenv("PYTHONPATH"); old && *old) path += std::string(":") + old;
  setenv("PYTHONPATH", path.c_str(), 1);
  const std::string python = interpreter();
  std::vector<std::string> argv = {python, "-m", "metachron.plot", run_dir};
  if (out) argv.insert(argv.end(), {"--out", *out});
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("plot: cannot start ") + python + ": " + std::strerror(errno));
  if (pid == 0) {
    execvp(cargv[0], cargv.data());
    std::fprintf(stderr, "metachron: plot: cannot run %s (%s); install python3-matplotlib (scripts/setup.sh)\n",
                 cargv[0], std::strerror(errno));
    _exit(kExitFailure);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error(std::string("plot: waiting for ") + python + " failed");
  if (WIFEXITED(status)) return WEXITSTATUS(status) == 0 ? kExitOk : WEXITSTATUS(status) == 2 ? kExitBadInput : kExitFailure;
  return kExitFailure;
}

}  // namespace metachron::cli

// Routing and usage of the daemon commands (the shared dispatch.cpp and usage.cpp call these).
#include <spdlog/spdlog.h>

#include "clients/cli/remote/remote.h"
#include "clients/cli/remote/remote_cmds.h"

namespace metachron::cli {

namespace {

constexpr const char* kSubmit =
    "metachron submit SPEC.json|--preset NAME [--set path=value ...] [--watch] [--request-id ID]\n"
    "                 [--inline-data]\n"
    "  Sends the job to the daemon and prints its name (jobs/ID) alone on stdout, so that\n"
    "  job=$(metachron submit spec.json) works. --watch then follows it with a progress line\n"
    "  (exit 0 when it succeeds, 1 otherwise). --inline-data sends geometry.lammps_data.path's\n"
    "  bytes as content (the daemon reads files only from its --allowed-data-dir).\n";
constexpr const char* kStatus =
    "metachron status JOB [--json] [--watch]\n"
    "  The job's state, progress, error and summary (--json: protobuf JSON of metachron.v1.Job).\n";
constexpr const char* kList =
    "metachron list [--state S[,S...]] [--limit N] [--json]\n"
    "  Jobs, newest first; S is QUEUED, RUNNING, SUCCEEDED, FAILED or CANCELLED.\n";
constexpr const char* kCancel =
    "metachron cancel JOB [--watch]\n"
    "  Stops the job within one frame interval; it ends CANCELLED and keeps its frames.\n";
constexpr const char* kDelete =
    "metachron delete JOB\n"
    "  Removes an ended job and its frames.\n";
constexpr const char* kResults =
    "metachron results JOB --out DIR [--progress auto|bar|log|none]\n"
    "  Downloads the frames (following a running job to its end) and writes the same files as\n"
    "  `run`: tips.csv, friction.csv, centroid.csv, summary.json, spec.json (and vtk/ for\n"
    "  full-state frames). Interrupted, it resumes where it stopped (DIR/.frames keeps what\n"
    "  arrived). Progress: the frame count redrawn on a terminal, or with --progress log a line\n"
    "  every 10 s and one at the end.\n";
constexpr const char* kDaemonOptions =
    "Daemon options:\n"
    "  --server ADDR     metachrond address (default $METACHRON_SERVER or 127.0.0.1:50051); for a pool\n"
    "                    of daemons, IP:PORT,IP:PORT,... or dns:///NAME:PORT (calls go round robin)\n"
    "  --token-file F    bearer token (default $METACHRON_TOKEN_FILE, or $METACHRON_TOKEN itself)\n"
    "  --tls             TLS with the system's roots; --tls-ca FILE with this CA instead\n"
    "  --tls-cert F --tls-key F   client certificate for mTLS\n"
    "Exit codes: 0 ok, 2 bad usage, spec or job name, 1 other failure (daemon unreachable, limits,\n"
    "job failed).\n";

}  // namespace

bool is_remote_command(const std::string& c) {
  return c == "submit" || c == "status" || c == "list" || c == "cancel" || c == "delete" || c == "results";
}

std::string remote_usage(const std::string& c) {
  const char* one = c == "submit"    ? kSubmit
                    : c == "status"  ? kStatus
                    : c == "list"    ? kList
                    : c == "cancel"  ? kCancel
                    : c == "delete"  ? kDelete
                    : c == "results" ? kResults
                                     : nullptr;
  if (one) return std::string(one) + "\n" + kDaemonOptions;
  return std::string(kSubmit) + kStatus + kList + kCancel + kDelete + kResults + "\n" + kDaemonOptions;
}

int cmd_remote(const Args& a) {
  try {
    if (a.command == "submit") return cmd_submit(a);
    if (a.command == "status") return cmd_status(a);
    if (a.command == "list") return cmd_list(a);
    if (a.command == "cancel") return cmd_cancel(a);
    if (a.command == "delete") return cmd_delete(a);
    return cmd_results(a);
  } catch (const RpcError& e) {  // the daemon's answer decides the exit code (2: bad request)
    spdlog::error("{}", e.what());
    return e.exit_code();
  }
}

}  // namespace metachron::cli

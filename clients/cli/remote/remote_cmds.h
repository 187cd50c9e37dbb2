#pragma once
// Internal to clients/cli/remote/: the daemon commands and their shared pieces.
#include <string>

#include "clients/cli/cli.h"
#include "clients/cli/remote/client.h"
#include "wire/frame_log.h"

namespace metachron::cli {

int cmd_submit(const Args& args);
int cmd_status(const Args& args);
int cmd_list(const Args& args);
int cmd_cancel(const Args& args);
int cmd_delete(const Args& args);
int cmd_results(const Args& args);

// Polls the job until it ends, with a live progress line on a terminal (state changes only
// otherwise). 0 when it SUCCEEDED, 1 when it FAILED or was CANCELLED (reason on stderr).
int watch_job(Remote& remote, const std::string& name, bool quiet);

// DIR/vtk/ from the full-state frames, like `run` (nothing when the spec has none).
void write_results_vtk(const v1::JobSpec& spec, const wire::FrameLog& frames, const std::string& dir);

// The one JOB argument of status, cancel, delete and results, as "jobs/ID".
std::string one_job(const Args& args, const std::string& command);

}  // namespace metachron::cli

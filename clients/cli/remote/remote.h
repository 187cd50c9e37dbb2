#pragma once
// The daemon commands of the CLI: submit, status, list, cancel, delete, results.
#include <string>

#include "clients/cli/cli.h"

namespace metachron::cli {

bool is_remote_command(const std::string& command);
// Usage of one daemon command, or of all of them (command empty).
std::string remote_usage(const std::string& command);
// Runs a daemon command (is_remote_command(args.command)); throws like the other commands.
int cmd_remote(const Args& args);

}  // namespace metachron::cli

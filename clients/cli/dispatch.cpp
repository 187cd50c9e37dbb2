// Top level: logging, command routing, and the one place every exception ends up, mapped to
// the documented exit codes with one readable "metachron: ..." line per problem on stderr.
#include <iostream>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "clients/cli/cli.h"
#include "clients/cli/remote/remote.h"
#include "spec/spec_error.h"

namespace metachron::cli {

namespace {

void setup_logging() {
  auto logger = spdlog::stderr_color_mt("metachron");
  logger->set_pattern("metachron: %v");
  spdlog::set_default_logger(logger);
}

int route(const Args& args) {
  if (args.command == "help") {
    const std::string topic = args.positional.empty() ? "" : args.positional[0];
    std::cout << usage(topic);
    return kExitOk;
  }
  if (args.command == "version") {
    std::cout << "metachron 0.1.0\n";
    return kExitOk;
  }
  if (is_remote_command(args.command)) {
    if (args.help) {
      std::cout << usage(args.command);
      return kExitOk;
    }
    return cmd_remote(args);
  }
  if (args.remote.given())
    throw UsageError(args.command + ": --server, --watch, --json, ... belong to the daemon commands");
  const bool known = args.command == "run" || args.command == "validate" ||
                     args.command == "export-lammps" || args.command == "presets" ||
                     args.command == "preset" || args.command == "plot";
  if (!known) throw UsageError("unknown command '" + args.command + "'");
  if (args.help) {
    std::cout << usage(args.command);
    return kExitOk;
  }
  if (args.command == "run") return cmd_run(args);
  if (args.command == "validate") return cmd_validate(args);
  if (args.command == "presets") return cmd_presets(args);
  if (args.command == "preset") return cmd_preset(args);
  if (args.command == "plot") return cmd_plot(args);
  return cmd_export_lammps(args);
}

}  // namespace

int dispatch(int argc, const char* const* argv) {
  try {
    setup_logging();
  } catch (...) {
    // Logging is a convenience; without it errors still reach stderr below.
  }
  try {
    // Its own options (the study's runner): passed through, not parsed here.
    if (argc >= 2 && std::string(argv[1]) == "optimize") {
      if (argc == 2 || std::string(argv[2]) == "--help") {
        std::cout << usage("optimize");
        return argc == 2 ? kExitBadInput : kExitOk;
      }
      return cmd_optimize(argc, argv);
    }
    return route(parse_args(argc, argv));
  } catch (const UsageError& e) {
    spdlog::error("{} (see metachron --help)", e.what());
    return kExitBadInput;
  } catch (const spec::SpecError& e) {
    for (const auto& fe : e.errors()) spdlog::error("{}", fe.to_string());
    return kExitBadInput;
  } catch (const BadInput& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitFailure;
  } catch (...) {
    spdlog::error("unexpected failure");
    return kExitFailure;
  }
}

}  // namespace metachron::cli

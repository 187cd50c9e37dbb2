// The daemon commands when the CLI is built without the gRPC client (METACHRON_BUILD_SERVER=OFF).
#include "clients/cli/remote/remote.h"

namespace metachron::cli {

bool is_remote_command(const std::string& c) {
  return c == "submit" || c == "status" || c == "list" || c == "cancel" || c == "delete" || c == "results";
}

std::string remote_usage(const std::string&) { return ""; }

int cmd_remote(const Args& a) {
  throw std::runtime_error(a.command +
                           ": this metachron was built without the daemon client "
                           "(configure with -DMETACHRON_BUILD_SERVER=ON)");
}

}  // namespace metachron::cli

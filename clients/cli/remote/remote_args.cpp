#include "clients/cli/remote/remote_args.h"

#include <cerrno>
#include <cstdlib>
#include <sstream>

#include "clients/cli/cli.h"

namespace metachron::cli {

bool parse_remote_option(const std::string& arg, const std::function<std::string()>& value, RemoteArgs& r) {
  auto nonempty = [&] {
    std::string v = value();
    if (v.empty()) throw UsageError(arg + " needs a value");
    return v;
  };
  if (arg == "--server") {
    r.server = nonempty();
  } else if (arg == "--watch" || arg == "-w") {
    r.watch = true;
  } else if (arg == "--json") {
    r.json = true;
  } else if (arg == "--state") {
    std::stringstream ss(nonempty());
    for (std::string s; std::getline(ss, s, ',');)
      if (!s.empty()) r.states.push_back(s);
  } else if (arg == "--limit") {
    const std::string v = value();
    char* end = nullptr;
    errno = 0;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end || errno == ERANGE || n < 1 || n > 1000000)
      throw UsageError("--limit: '" + v + "' must be an integer in 1..1000000");
    r.limit = static_cast<int>(n);
  } else if (arg == "--request-id") {
    r.request_id = nonempty();
  } else if (arg == "--inline-data") {
    r.inline_data = true;
  } else if (arg == "--token-file") {
    r.token_file = nonempty();
  } else if (arg == "--tls") {
    r.tls = true;
  } else if (arg == "--tls-ca") {
    r.tls_ca = nonempty();
    r.tls = true;
  } else if (arg == "--tls-cert") {
    r.tls_cert = nonempty();
  } else if (arg == "--tls-key") {
    r.tls_key = nonempty();
  } else {
    return false;
  }
  return true;
}

}  // namespace metachron::cli

#pragma once
// Options of the daemon commands (submit, status, list, cancel, delete, results), parsed by the
// shared parse_args() through parse_remote_option(). Header-only so that the CLI builds with
// and without the daemon client (METACHRON_BUILD_SERVER).
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace metachron::cli {

struct RemoteArgs {
  std::optional<std::string> server;             // --server ADDR (else METACHRON_SERVER, else 127.0.0.1:50051)
  bool watch = false;                            // --watch: follow the job with a progress line
  bool json = false;                             // --json: protobuf JSON on stdout
  std::vector<std::string> states;               // --state S[,S...] (list)
  std::optional<int> limit;                      // --limit N (list)
  std::optional<std::string> request_id;         // --request-id ID (submit)
  bool inline_data = false;                      // --inline-data (submit): send lammps_data.path's bytes
  std::optional<std::string> token_file;         // --token-file FILE (else METACHRON_TOKEN_FILE / METACHRON_TOKEN)
  bool tls = false;                              // --tls: TLS with the system's roots
  std::optional<std::string> tls_ca;             // --tls-ca FILE (implies --tls)
  std::optional<std::string> tls_cert, tls_key;  // --tls-cert/--tls-key: client certificate (mTLS)

  // Whether any of these was given (a local command refuses them rather than ignore them).
  bool given() const {
    return server || watch || json || !states.empty() || limit || request_id || inline_data || token_file || tls ||
           tls_ca || tls_cert || tls_key;
  }
};

// Takes the option `arg` if it is one of the above (calling value() for its argument);
// false if it is not a daemon option. Throws UsageError for a bad value.
bool parse_remote_option(const std::string& arg, const std::function<std::string()>& value, RemoteArgs& out);

}  // namespace metachron::cli

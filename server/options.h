#pragma once
// metachrond's command line.
#include <optional>
#include <stdexcept>
#include <string>

#include "server/job_engine.h"

namespace metachron::server {

struct DaemonOptions {
  std::string listen = "127.0.0.1:50051";  // loopback unless asked otherwise
  std::string data_dir = "metachrond-data";
  std::string port_file;                         // write the bound port here (for --listen HOST:0)
  std::string health_listen;                     // grpc.health.v1 alone, plaintext (probes); "" = none
  std::string tls_cert, tls_key, tls_client_ca;  // TLS; a client CA turns on mTLS
  std::string token_file;                        // bearer token required by every Simulator call
  std::string log_level = "info";
  std::string store = "sqlite";  // or a PostgreSQL connection string: a pool (pool_job_store.h)
  PoolOptions pool;
  bool pool_adopt_auth = false;  // --adopt-pool-auth (pool_auth.h)
  // --decks: the decks' data, found like everywhere else (spec/reference_dir.h); GetPreset
  // names its files for decks presets and admission accepts paths under it. "" = none.
  std::string decks_dir;
  std::string decks_found;  // how it was found, for the log
  ManagerOptions manager;
  int admission_threads = 2;       // threads that admit submissions (admission_pool.h)
  int max_admitting = 32;          // submissions waiting for them; more are refused
  bool help = false, version = false;
  bool pooled() const { return store != "sqlite"; }
};

class OptionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

DaemonOptions parse_options(int argc, const char* const* argv);
std::string daemon_usage();
// Whether a --store URL or conninfo carries a password (postgresql://USER:PASSWORD@..., or
// password=...): it then shows in `ps` and belongs in PGPASSWORD or a password file.
bool store_url_has_password(const std::string& store);

}  // namespace metachron::server

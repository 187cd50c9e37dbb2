#pragma once
// The pool's auth (docs/service.md, "A pool of daemons"): what every daemon of a pool requires of
// its clients — a bearer token, TLS, client certificates — recorded in the store by the first
// daemon that joins and compared by every later one at its start. Any daemon of a pool answers for
// every job of it, so one daemon started without the pool's token would open all of them; such a
// daemon refuses to start, naming the difference. The token itself is never stored: only a
// PBKDF2-HMAC-SHA256 verifier of it with the pool's random salt.
#include <string>
#include <vector>

namespace metachron::server {

class PgStore;

struct PoolAuth {
  std::string token;  // the bearer token this daemon requires; empty = none
  bool tls = false;
  bool client_certificates = false;  // mTLS
};

// The stored form: "metachron-pool-auth/1 token=0|1 tls=0|1 mtls=0|1 salt=HEX verifier=HEX".
std::string pool_auth_record(const PoolAuth& mine, const std::string& salt_hex);
// How `mine` differs from the stored record, one readable line per difference naming the daemon
// option (empty: the same); std::runtime_error for a record this build cannot read.
std::vector<std::string> pool_auth_differences(const PoolAuth& mine, const std::string& record);
// At a pool daemon's start: the pool's record written when there is none yet (or when `adopt`:
// this daemon's settings become the pool's), else compared; std::runtime_error naming every
// difference when they differ.
void join_pool_auth(PgStore& store, const PoolAuth& mine, bool adopt);

}  // namespace metachron::server

#include "server/pool_auth.h"

#include <openssl/evp.h>
#include <openssl/rand.h>
#include <spdlog/spdlog.h>

#include <map>
#include <sstream>
#include <stdexcept>

#include "server/pg_store.h"

namespace metachron::server {

namespace {

constexpr const char* kKey = "auth";
constexpr const char* kFormat = "metachron-pool-auth/1";
constexpr int kIterations = 100000;  // a verifier's cost: ~0.1 s once per daemon start

std::string hex(const unsigned char* p, std::size_t n) {
  static const char* d = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    out += d[p[i] >> 4];
    out += d[p[i] & 15];
  }
  return out;
}

std::string random_salt() {
  unsigned char salt[16];
  if (RAND_bytes(salt, sizeof salt) != 1) throw std::runtime_error("pool auth: no random bytes for a salt");
  return hex(salt, sizeof salt);
}

std::string verifier(const std::string& token, const std::string& salt_hex) {
  if (token.empty()) return "";
  unsigned char out[32];
  if (PKCS5_PBKDF2_HMAC(token.data(), static_cast<int>(token.size()),
                        reinterpret_cast<const unsigned char*>(salt_hex.data()), static_cast<int>(salt_hex.size()),
                        kIterations, EVP_sha256(), sizeof out, out) != 1)
    throw std::runtime_error("pool auth: PBKDF2 failed");
  return hex(out, sizeof out);
}

std::map<std::string, std::string> parse(const std::string& record) {
  std::istringstream in(record);
  std::string word;
  if (!(in >> word) || word != kFormat)
    throw std::runtime_error("the pool's auth record is not one this daemon can read ('" + record.substr(0, 40) +
                             "'): upgrade the daemon");
  std::map<std::string, std::string> fields;
  while (in >> word) {
    const auto eq = word.find('=');
    if (eq != std::string::npos) fields[word.substr(0, eq)] = word.substr(eq + 1);
  }
  for (const char* k : {"token", "tls", "mtls", "salt"})
    if (!fields.count(k)) throw std::runtime_error(std::string("the pool's auth record has no ") + k);
  return fields;
}

}  // namespace

std::string pool_auth_record(const PoolAuth& mine, const std::string& salt_hex) {
  return std::string(kFormat) + " token=" + (mine.token.empty() ? "0" : "1") + " tls=" + (mine.tls ? "1" : "0") +
         " mtls=" + (mine.client_certificates ? "1" : "0") + " salt=" + salt_hex +
         " verifier=" + verifier(mine.token, salt_hex);
}

std::vector<std::string> pool_auth_differences(const PoolAuth& mine, const std::string& record) {
  const auto pool = parse(record);
  std::vector<std::string> out;
  const bool pool_token = pool.at("token") == "1";
  if (pool_token && mine.token.empty())
    out.push_back("--token-file: the pool's daemons require a bearer token; this one has none");
  else if (!pool_token && !mine.token.empty())
    out.push_back("--token-file: the pool's daemons require no token; this one does");
  else if (pool_token) {
    const auto stored = pool.find("verifier");
    if (stored == pool.end() || verifier(mine.token, pool.at("salt")) != stored->second)
      out.push_back("--token-file: this daemon's token is not the pool's");
  }
  const bool pool_tls = pool.at("tls") == "1", pool_mtls = pool.at("mtls") == "1";
  if (pool_tls != mine.tls)
    out.push_back(std::string("--tls-cert: the pool's daemons serve ") + (pool_tls ? "TLS" : "without TLS") +
                  "; this one " + (mine.tls ? "TLS" : "without"));
  if (pool_mtls != mine.client_certificates)
    out.push_back(std::string("--tls-client-ca: the pool's daemons ") + (pool_mtls ? "require" : "do not require") +
                  " client certificates; this one " + (mine.client_certificates ? "does" : "does not"));
  return out;
}

void join_pool_auth(PgStore& store, const PoolAuth& mine, bool adopt) {
  if (adopt) {
    store.put_setting(kKey, pool_auth_record(mine, random_salt()));
    spdlog::warn("--adopt-pool-auth: this daemon's auth settings are now the pool's; daemons of the pool started "
                 "with others refuse to start until they have these");
    return;
  }
  std::optional<std::string> record = store.setting(kKey);
  if (!record) {
    if (store.insert_setting(kKey, pool_auth_record(mine, random_salt()))) {
      spdlog::info("the pool's auth settings recorded by this daemon (the first of the pool)");
      return;
    }
    record = store.setting(kKey);  // another daemon recorded them first
    if (!record) throw std::runtime_error("the pool's auth record vanished while this daemon joined");
  }
  const auto diff = pool_auth_differences(mine, *record);
  if (diff.empty()) return;
  std::string why = "this daemon's auth settings differ from the pool's: ";
  for (std::size_t i = 0; i < diff.size(); ++i) why += (i ? "; " : "") + diff[i];
  why += ". Start it with the pool's settings, or make its settings the pool's with --adopt-pool-auth (then restart "
         "every other daemon of the pool with them)";
  throw std::runtime_error(why);
}

}  // namespace metachron::server

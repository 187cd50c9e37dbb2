#pragma once
// A throwaway PostgreSQL server for the tests (issue 20: a real server, no mock): initdb and
// pg_ctl from Debian's postgresql package on a temporary directory, a free loopback port, trust
// authentication, stopped and deleted at the end. PostgreSQL refuses to run as root, so as root
// the cluster belongs to the `postgres` user (created by the package) and the tools run through
// runuser. Without the package the tests that need it skip with one line saying so, unless
// METACHRON_REQUIRE_POSTGRES is set (CI), where they fail.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/common/free_port.h"

namespace metachron::testing {

class PgServer {
 public:
  PgServer() {
    bin_ = find_bin();
    if (bin_.empty()) return;
    char tmpl[] = "/tmp/metachron-pg-XXXXXX";
    if (!mkdtemp(tmpl)) return;
    dir_ = tmpl;
    port_ = free_loopback_port();
    if (geteuid() == 0) {
      as_ = "runuser -u postgres -- ";
      if (std::system(("chown postgres " + dir_).c_str()) != 0) return;
    }
    const std::string data = dir_ + "/data";
    if (!sh(as_ + bin_ + "/initdb -D " + data + " -A trust -U postgres --no-sync -E UTF8 >" + dir_ + "/initdb.log 2>&1"))
      return;
    started_ = start();
  }
  ~PgServer() {
    if (started_) stop(true);
    if (!dir_.empty()) {
      std::error_code ec;
      std::filesystem::remove_all(dir_, ec);
    }
  }
  PgServer(const PgServer&) = delete;
  PgServer& operator=(const PgServer&) = delete;

  // Why the server is not there ("" when it is): for GTEST_SKIP or a failure.
  std::string missing() const {
    if (bin_.empty()) return "PostgreSQL's initdb/pg_ctl not found (Debian package postgresql-15; scripts/setup.sh)";
    if (!started_) return "the throwaway PostgreSQL did not start (see " + dir_ + "/*.log)";
    return "";
  }
  std::string conninfo() const {
    return "host=127.0.0.1 port=" + std::to_string(port_) + " user=postgres dbname=postgres connect_timeout=5";
  }
  // Stops the server (immediate: like a crash) and starts it again on the same port.
  bool restart() {
    stop(true);
    started_ = start();
    return started_;
  }
  // Stops every process of the server (SIGSTOP) without closing a connection: a database that
  // hangs (a stalled disk, a frozen VM) rather than one that went away; thaw() continues them.
  bool freeze() { return signal_all("STOP"); }
  bool thaw() { return signal_all("CONT"); }
  bool stop(bool immediate) {
    const bool ok = sh(as_ + bin_ + "/pg_ctl -D " + dir_ + "/data -w -m " + (immediate ? "immediate" : "fast") +
                       " stop >>" + dir_ + "/pg_ctl.log 2>&1");
    started_ = false;
    return ok;
  }

 private:
  bool start() {
    return sh(as_ + bin_ + "/pg_ctl -D " + dir_ + "/data -w -t 60 -l " + dir_ + "/server.log -o \"-p " +
              std::to_string(port_) + " -k " + dir_ + " -c listen_addresses=127.0.0.1 -c fsync=off\" start >>" + dir_ +
              "/pg_ctl.log 2>&1");
  }
  // The postmaster (first line of its pid file) and its children.
  bool signal_all(const char* sig) const {
    const std::string pid = "$(head -n1 " + dir_ + "/data/postmaster.pid)";
    return sh("pkill -" + std::string(sig) + " -P " + pid + "; kill -" + sig + " " + pid);
  }
  static bool sh(const std::string& cmd) { return std::system(cmd.c_str()) == 0; }
  static std::string find_bin() {
    for (const char* v : {"17", "16", "15", "14", "13"}) {
      const std::string b = std::string("/usr/lib/postgresql/") + v + "/bin";
      if (std::filesystem::exists(b + "/initdb") && std::filesystem::exists(b + "/pg_ctl")) return b;
    }
    return "";
  }
  std::string bin_, dir_, as_;
  int port_ = 0;
  bool started_ = false;
};

// The server of a test binary, started once (initdb takes a few seconds).
inline PgServer& pg_server() {
  static PgServer server;
  return server;
}

// Skips (or, with METACHRON_REQUIRE_POSTGRES set, fails) the test when there is no server.
#define METACHRON_NEED_POSTGRES()                                                     \
  do {                                                                                \
    const std::string why = ::metachron::testing::pg_server().missing();              \
    if (!why.empty()) {                                                               \
      if (std::getenv("METACHRON_REQUIRE_POSTGRES")) FAIL() << why;                   \
      GTEST_SKIP() << why;                                                            \
    }                                                                                 \
  } while (0)

}  // namespace metachron::testing

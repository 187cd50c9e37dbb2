#include "server/options.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <thread>

#include <unistd.h>

#include <filesystem>

#include "spec/reference_dir.h"

namespace metachron::server {

namespace {

// --decks: the decks' directory, canonical; it becomes the directory specs may name files
// under, or must lie under the one --allowed-data-dir gave.
void find_decks(DaemonOptions& o) {
  namespace fs = std::filesystem;
  const spec::ReferenceLocation where = spec::find_reference_dir(METACHRON_REFERENCE_DIR_BESIDE_CHECKOUT);
  if (where.dir.empty()) throw OptionError("--decks: " + spec::describe(where));
  std::error_code ec;
  o.decks_dir = fs::weakly_canonical(fs::absolute(where.dir), ec).string();
  if (ec) throw OptionError("--decks: cannot resolve '" + where.dir + "': " + ec.message());
  o.decks_found = spec::describe(where);
  std::string& allowed = o.manager.admission.allowed_data_dir;
  if (allowed.empty()) {
    allowed = o.decks_dir;
    return;
  }
  const fs::path a = fs::weakly_canonical(fs::absolute(allowed), ec);
  const fs::path rel = fs::path(o.decks_dir).lexically_relative(a);
  if (ec || rel.empty() || *rel.begin() == "..")
    throw OptionError("--decks: the decks' data (" + o.decks_dir + ") is not under --allowed-data-dir " + allowed +
                      "; drop --allowed-data-dir or give one that holds it");
}

long long parse_int(const std::string& opt, const std::string& text, long long lo, long long hi) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
    throw OptionError(opt + ": '" + text + "' must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}

double parse_double(const std::string& opt, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v) || v < lo || v > hi)
    throw OptionError(opt + ": '" + text + "' must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                      "]");
  return v;
}

// HOST:PORT (HOST may be a [bracketed] IPv6 address or a unix: path): the port is checked here,
// since gRPC takes an out-of-range one modulo 2^16 and serves on some other port.
std::string parse_listen(const std::string& text) {
  if (text.starts_with("unix:")) return text;
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || (text[0] == '[' && text[colon - 1] != ']'))
    throw OptionError("--listen: '" + text + "' must be HOST:PORT (e.g. 127.0.0.1:50051, [::1]:0)");
  parse_int("--listen", text.substr(colon + 1), 0, 65535);
  return text;
}

// "sqlite", or a PostgreSQL connection string: a URI or libpq's key=value form.
std::string parse_store(const std::string& text) {
  if (text == "sqlite" || text.starts_with("postgresql://") || text.starts_with("postgres://") ||
      text.find('=') != std::string::npos)
    return text;
  // The value is not echoed: a mistyped URL may well carry a password.
  throw OptionError("--store: must be sqlite or a PostgreSQL URI (postgresql://USER@HOST:PORT/DB) or key=value "
                    "conninfo (the value given is not shown: it may hold a password)");
}

}  // namespace

bool store_url_has_password(const std::string& store) {
  if (store.find("password=") != std::string::npos) return true;  // key=value conninfo, or a URI's ?password=
  const auto scheme = store.find("://");
  if (scheme == std::string::npos) return false;
  const auto at = store.find('@', scheme + 3), slash = store.find('/', scheme + 3);
  if (at == std::string::npos || (slash != std::string::npos && slash < at)) return false;
  return store.find(':', scheme + 3) < at;  // postgresql://USER:PASSWORD@HOST
}

std::string daemon_usage() {
  return R"(metachrond: the metachron job daemon (gRPC service metachron.v1.Simulator).

Usage: metachrond [options]
  --listen ADDR              address to serve on (default 127.0.0.1:50051; port 0 = pick a free one)
  --port-file FILE           write the port actually bound to FILE once serving
  --health-listen ADDR       also serve grpc.health.v1 alone on ADDR, in plaintext and without
                             the token (for probes that speak neither TLS nor tokens, such as
                             Kubernetes' gRPC probes); it reports the main port's status
  --data-dir DIR             jobs and frames (default ./metachrond-data); survives restarts
  --store STORE              where jobs live: "sqlite" (default: an index and frame files in
                             --data-dir, this daemon's alone) or a PostgreSQL URI
                             (postgresql://USER@HOST:PORT/DB, or libpq's key=value form) that a
                             pool of daemons shares: any daemon takes submissions, reads and
                             cancels for any job, and runs queued jobs it claims
  --daemon-name NAME         this daemon's name in a pool (Job.daemon; default: the host name)
  --lease-s S                a pool's claim on a running job lasts S s unless renewed
                             (default 10, 1..3600): a daemon killed outright loses its jobs to
                             the others after at most S s
  --adopt-pool-auth          make this daemon's --token-file, --tls-cert and --tls-client-ca
                             settings the pool's (a pool's daemons must all have the pool's:
                             one that differs refuses to start, naming the difference)
  --workers N                jobs run in parallel (default 1)
  --threads-per-job N        threads of a job whose spec leaves solver.threads at 0 (default 1)
  --max-threads-per-job N    cap on solver.threads (default: the number of cores)
  --max-nodes N              largest mesh accepted (default 200000)
  --max-duration-s S         longest solver.duration_s accepted (default 3600)
  --max-frames N             most frames per job (default 100000)
  --max-queued N             most jobs waiting for a worker (default 64)
  --admission-threads N      threads that admit submissions (validation, the mesh; default 2)
  --max-admitting N          submissions waiting for them (default 32); more are refused
                             with RESOURCE_EXHAUSTED
  --max-content-bytes N      largest geometry.lammps_data.content (default 16 MiB)
  --max-frame-bytes N        largest frame message, full-state frames included (default 4 MiB)
  --max-job-bytes N          most bytes of stored frames per job, estimated at submission
                             (default 20 GiB; also refused: a job larger than the data
                             directory's free space); 0 = no limit
  --max-steps N              most explicit steps per job (default 200000000: the decks' own
                             0.3-us step over 60 s); checked at submission for a fixed step,
                             once compiled for the automatic one; 0 = no limit
  --max-job-wall-s S         wall time of one attempt (default 86400); past it the job FAILS
                             with LIMIT_EXCEEDED and keeps its frames; 0 = no limit
  --allowed-data-dir DIR     geometry.lammps_data.path may name files under DIR (default: none,
                             only inline content is accepted)
  --decks                    find the published decks' data (METACHRON_REFERENCE_DIR, then
                             scripts/fetch-reference.sh's cache, then ../shared/reference beside
                             the build's checkout): GetPreset(decks) names their files, and
                             specs may name files under it (the --allowed-data-dir when none)
  --sync-interval-s S        fdatasync a running job's frames at most every S s (default 1); in a
                             pool, write them to the store every S s (default 0.5): the delay
                             before streams on any daemon see them
  --tls-cert FILE --tls-key FILE   serve TLS with this PEM certificate chain and key
  --tls-client-ca FILE       also require client certificates signed by this CA (mTLS)
  --token-file FILE          require "authorization: Bearer TOKEN" (the file's first line)
  --log-level LEVEL          trace, debug, info (default), warn, error
  --help, --version
Signals: SIGTERM or SIGINT drains: health goes NOT_SERVING, running jobs stop with their frames
synced and resume at the next start on the same --data-dir, the process exits 0.
)";
}

DaemonOptions parse_options(int argc, const char* const* argv) {
  DaemonOptions o;
  bool sync_given = false, decks = false;
  Limits& lim = o.manager.admission.limits;
  lim.max_threads_per_job = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    std::optional<std::string> inline_value;
    if (const auto eq = arg.find('='); arg.starts_with("--") && eq != std::string::npos) {
      inline_value = arg.substr(eq + 1);
      arg.resize(eq);
    }
    auto value = [&]() -> std::string {
      if (inline_value) return *inline_value;
      if (i + 1 >= argc) throw OptionError(arg + " needs a value");
      return argv[++i];
    };
    auto path = [&]() {
      std::string v = value();
      if (v.empty()) throw OptionError(arg + " needs a non-empty path");
      return v;
    };
    if (arg == "--help" || arg == "-h") {
      o.help = true;
    } else if (arg == "--version") {
      o.version = true;
    } else if (arg == "--listen") {
      o.listen = parse_listen(value());
    } else if (arg == "--port-file") {
      o.port_file = path();
    } else if (arg == "--data-dir") {
      o.data_dir = path();
    } else if (arg == "--store") {
      o.store = parse_store(value());
    } else if (arg == "--daemon-name") {
      o.pool.daemon_name = value();
      if (o.pool.daemon_name.empty() || o.pool.daemon_name.size() > 64 ||
          o.pool.daemon_name.find_first_of(" /\t\n") != std::string::npos)
        throw OptionError("--daemon-name: '" + o.pool.daemon_name.substr(0, 80) +
                          "' must be 1..64 characters without spaces or '/'");
    } else if (arg == "--health-listen") {
      o.health_listen = parse_listen(value());
    } else if (arg == "--adopt-pool-auth") {
      o.pool_adopt_auth = true;
    } else if (arg == "--lease-s") {
      o.pool.lease = std::chrono::milliseconds(std::llround(parse_double(arg, value(), 1, 3600) * 1000));
    } else if (arg == "--workers") {
      o.manager.workers = int(parse_int(arg, value(), 1, 256));
    } else if (arg == "--threads-per-job") {
      o.manager.admission.default_threads = int(parse_int(arg, value(), 1, 64));
    } else if (arg == "--max-threads-per-job") {
      lim.max_threads_per_job = int(parse_int(arg, value(), 1, 64));
    } else if (arg == "--max-nodes") {
      lim.max_nodes = parse_int(arg, value(), 1, 200000);
    } else if (arg == "--max-duration-s") {
      lim.max_duration_s = parse_double(arg, value(), 1e-9, 1e4);
    } else if (arg == "--max-frames") {
      lim.max_frames = parse_int(arg, value(), 2, 10000000);
    } else if (arg == "--admission-threads") {
      o.admission_threads = int(parse_int(arg, value(), 1, 64));
    } else if (arg == "--max-admitting") {
      o.max_admitting = int(parse_int(arg, value(), 1, 100000));
    } else if (arg == "--max-queued") {
      lim.max_queued = int(parse_int(arg, value(), 0, 1000000));
    } else if (arg == "--max-content-bytes") {
      lim.max_content_bytes = std::size_t(parse_int(arg, value(), 0, 64ll << 20));
    } else if (arg == "--max-frame-bytes") {
      lim.max_frame_bytes = std::size_t(parse_int(arg, value(), 1 << 16, 64ll << 20));
    } else if (arg == "--max-job-bytes") {
      lim.max_job_bytes = parse_int(arg, value(), 0, 1ll << 50);
    } else if (arg == "--max-steps") {
      lim.max_steps = parse_int(arg, value(), 0, 1ll << 50);
    } else if (arg == "--max-job-wall-s") {
      lim.max_job_wall_s = parse_double(arg, value(), 0, 1e8);
    } else if (arg == "--allowed-data-dir") {
      o.manager.admission.allowed_data_dir = path();
    } else if (arg == "--decks") {
      decks = true;
    } else if (arg == "--sync-interval-s") {
      o.manager.sync_interval_s = parse_double(arg, value(), 0, 3600);
      sync_given = true;
    } else if (arg == "--tls-cert") {
      o.tls_cert = path();
    } else if (arg == "--tls-key") {
      o.tls_key = path();
    } else if (arg == "--tls-client-ca") {
      o.tls_client_ca = path();
    } else if (arg == "--token-file") {
      o.token_file = path();
    } else if (arg == "--log-level") {
      o.log_level = value();
    } else {
      throw OptionError("unknown option '" + arg + "'");
    }
  }
  if (decks) find_decks(o);
  // A job must fit in the free space of the directory that keeps its frames (a pool's are in
  // the database, whose server's disk this daemon cannot see).
  if (!o.pooled()) o.manager.admission.data_dir = o.data_dir;
  // A pool's streams see a frame once it is in the store: a shorter default keeps that under a
  // second.
  if (o.pooled() && !sync_given) o.manager.sync_interval_s = 0.5;
  if (o.pool.daemon_name.empty()) {
    char host[256] = {};
    o.pool.daemon_name = ::gethostname(host, sizeof host - 1) == 0 && host[0] ? host : "metachrond";
  }
  if (o.pool_adopt_auth && !o.pooled()) throw OptionError("--adopt-pool-auth is for a pool's daemons (--store URL)");
  if (o.tls_cert.empty() != o.tls_key.empty()) throw OptionError("--tls-cert and --tls-key go together");
  if (!o.tls_client_ca.empty() && o.tls_cert.empty())
    throw OptionError("--tls-client-ca needs --tls-cert and --tls-key");
  if (o.manager.admission.default_threads > lim.max_threads_per_job)
    throw OptionError("--threads-per-job " + std::to_string(o.manager.admission.default_threads) +
                      " is above --max-threads-per-job " + std::to_string(lim.max_threads_per_job));
  return o;
}

}  // namespace metachron::server

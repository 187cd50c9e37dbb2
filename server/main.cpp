// metachrond: options, logging, the data directory, the gRPC server (Simulator, health,
// reflection), signals. Everything else lives in the job manager and the store.
#include <fcntl.h>
#include <grpc/support/log.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

#include "server/local_job_store.h"
#include "server/options.h"
#include "server/pool_auth.h"
#include "server/pool_job_store.h"
#include "server/service.h"

namespace ms = metachron::server;

namespace {

std::string read_file(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(std::string(what) + ": cannot read '" + path + "'");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::shared_ptr<grpc::ServerCredentials> credentials(const ms::DaemonOptions& o) {
  if (o.tls_cert.empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions ssl(o.tls_client_ca.empty()
                                            ? GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE
                                            : GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  if (!o.tls_client_ca.empty()) ssl.pem_root_certs = read_file(o.tls_client_ca, "--tls-client-ca");
  ssl.pem_key_cert_pairs.push_back({read_file(o.tls_key, "--tls-key"), read_file(o.tls_cert, "--tls-cert")});
  return grpc::SslServerCredentials(ssl);
}

// One daemon per data directory: a second one would interleave writes to the same files.
// flock() is released by the kernel when the process dies, kill -9 included.
int lock_data_dir(const std::string& dir) {
  const std::string path = dir + "/metachrond.lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot open");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
    throw std::runtime_error("--data-dir " + dir + " is in use by another metachrond");
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 || ::write(fd, pid.data(), pid.size()) < 0) { /* informational only */
  }
  return fd;
}

void write_port_file(const std::string& path, int port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << port << "\n";
    if (!out) throw std::runtime_error("--port-file: cannot write '" + tmp + "'");
  }
  std::filesystem::rename(tmp, path);  // readers never see a half-written number
}

bool is_loopback(const std::string& addr) {
  return addr.starts_with("127.") || addr.starts_with("localhost:") || addr.starts_with("[::1]") ||
         addr.starts_with("unix:");
}

// gRPC's own log lines (multi-line error trees) go to spdlog at debug level: what they mean for
// the user is reported by the daemon in one line of its own.
void grpc_log(gpr_log_func_args* args) { spdlog::debug("grpc: {}", args->message); }

void setup_logging(const std::string& level) {
  auto logger = spdlog::stderr_logger_mt("metachrond");
  logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ %v");
  spdlog::set_default_logger(logger);
  const auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") throw ms::OptionError("--log-level: unknown level '" + level + "'");
  spdlog::set_level(lvl);
  gpr_set_log_function(grpc_log);
  gpr_set_log_verbosity(lvl <= spdlog::level::debug ? GPR_LOG_SEVERITY_DEBUG : GPR_LOG_SEVERITY_ERROR);
}

// SIGTERM and SIGINT, taken from the start by one thread with sigwait() (they are blocked in
// every other thread). Until the daemon serves, a signal ends the process at once: a start may
// wait on the store (a pool's database that hangs, up to its connect timeout), and nothing is
// running yet that needs draining — a single daemon's store is crash-safe and the pool's jobs
// are resumed by their leases. Once serving, a signal is handed to the drain.
class Signals {
 public:
  explicit Signals(const sigset_t& set) : set_(set) {
    std::thread([this] { watch(); }).detach();
  }
  // From now on a signal is the drain's (wait()).
  void serving() {
    std::lock_guard lock(mu_);
    serving_ = true;
  }
  int wait() {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [&] { return received_ != 0; });
    return received_;
  }

 private:
  void watch() {
    int sig = 0;
    sigwait(&set_, &sig);
    std::lock_guard lock(mu_);
    if (!serving_) {
      spdlog::info("{} before the daemon was serving: stopped", sig == SIGTERM ? "SIGTERM" : "SIGINT");
      spdlog::default_logger()->flush();
      std::_Exit(0);
    }
    received_ = sig;
    cv_.notify_all();
  }
  sigset_t set_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool serving_ = false;
  int received_ = 0;
};

int serve(const ms::DaemonOptions& o, Signals& signals) {
  // A single daemon owns its data directory; a pool's daemons share the PostgreSQL store and
  // keep nothing of their own.
  int lock_fd = -1;
  std::unique_ptr<ms::Store> local_store;
  std::unique_ptr<ms::PgStore> pool_store;
  std::unique_ptr<ms::JobStore> job_store;
  std::unique_ptr<ms::Jobs> jobs_owner;
  if (o.pooled()) {
    if (ms::store_url_has_password(o.store))
      spdlog::warn("--store: the URL carries a password, which every user of this host can read in `ps`; give it "
                   "in PGPASSWORD or a password file (~/.pgpass, PGPASSFILE) instead");
    pool_store = std::make_unique<ms::PgStore>(o.store);
    ms::join_pool_auth(*pool_store,
                       {o.token_file.empty() ? "" : ms::TokenAuth::read_token_file(o.token_file), !o.tls_cert.empty(),
                        !o.tls_client_ca.empty()},
                       o.pool_adopt_auth);
    job_store = std::make_unique<ms::PoolJobStore>(*pool_store);
    jobs_owner = std::make_unique<ms::JobEngine>(*job_store, o.manager, o.pool);
  } else {
    std::filesystem::create_directories(o.data_dir);
    lock_fd = lock_data_dir(o.data_dir);
    local_store = std::make_unique<ms::Store>(o.data_dir);
    job_store = std::make_unique<ms::LocalJobStore>(*local_store);
    ms::PoolOptions alone = o.pool;
    alone.poll = std::chrono::seconds(5);  // every submission is this daemon's and wakes a worker
    jobs_owner = std::make_unique<ms::JobEngine>(*job_store, o.manager, alone);
  }
  ms::Jobs& jobs = *jobs_owner;
  jobs.start();

  const auto& lim = o.manager.admission.limits;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int busiest = o.manager.workers * std::max(o.manager.admission.default_threads, 1);
  if (busiest > int(cores))
    spdlog::warn(
        "--workers {} x --threads-per-job {} = {} threads on {} cores: jobs will slow each other down "
        "(OpenMP threads spin while they wait)",
        o.manager.workers, o.manager.admission.default_threads, busiest, cores);
  ms::TokenAuth auth;
  if (!o.token_file.empty()) auth = ms::TokenAuth(ms::TokenAuth::read_token_file(o.token_file));

  ms::SimulatorService service(jobs, auth, o.admission_threads, std::size_t(o.max_admitting));
  if (!o.decks_dir.empty()) {
    spdlog::info("the decks' data: {}", o.decks_found);
    service.set_decks_dir(o.decks_dir);
  }
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  // gRPC sets SO_REUSEPORT by default: a second daemon on a taken port would start and share
  // it. One daemon per address, so a taken port is an error.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddListeningPort(o.listen, credentials(o), &port);
  builder.RegisterService(&service);
  // Explicit message limits: a request may carry the largest accepted spec (its content limit
  // is enforced by admission with a field path, so the transport limit sits above it); a
  // response is at most one frame or one job with its spec.
  builder.SetMaxReceiveMessageSize(int(lim.max_content_bytes + (std::size_t{4} << 20)));
  builder.SetMaxSendMessageSize(int(std::max(lim.max_frame_bytes, lim.max_content_bytes) + (std::size_t{1} << 20)));
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || port == 0) throw std::runtime_error("cannot listen on " + o.listen + " (address in use or invalid)");
  // --health-listen: grpc.health.v1 alone, in plaintext and without the token, for probes that
  // speak neither (Kubernetes' gRPC probes); it reports what the main port's health service does.
  std::unique_ptr<grpc::Server> health_server;
  if (!o.health_listen.empty()) {
    grpc::ServerBuilder hb;
    int health_port = 0;
    hb.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
    hb.AddListeningPort(o.health_listen, grpc::InsecureServerCredentials(), &health_port);
    health_server = hb.BuildAndStart();
    if (!health_server || health_port == 0)
      throw std::runtime_error("--health-listen: cannot listen on " + o.health_listen + " (address in use or invalid)");
    spdlog::info("serving grpc.health.v1 alone on {} (port {}, plaintext)", o.health_listen, health_port);
  }
  std::vector<grpc::HealthCheckServiceInterface*> healths = {server->GetHealthCheckService()};
  if (health_server) healths.push_back(health_server->GetHealthCheckService());
  struct Health {
    std::vector<grpc::HealthCheckServiceInterface*> services;
    void SetServingStatus(bool serving) const {  // every service, "" included
      for (auto* h : services) h->SetServingStatus(serving);
    }
  } health_all{healths};
  auto* health = &health_all;
  for (auto* h : healths) {
    h->SetServingStatus(true);  // "" (the whole server)
    h->SetServingStatus(metachron::v1::Simulator::service_full_name(), true);
  }
  if (!o.port_file.empty()) write_port_file(o.port_file, port);
  if (!is_loopback(o.listen) && (o.tls_cert.empty() || !auth.enabled()))
    spdlog::warn("serving on {} {}: anyone who can reach it can submit and delete jobs", o.listen,
                 o.tls_cert.empty() ? "without TLS" : "without a token");
  spdlog::info("serving metachron.v1.Simulator on {} (port {}{}{}), {}, {} worker{}", o.listen, port,
               o.tls_cert.empty() ? "" : (o.tls_client_ca.empty() ? ", TLS" : ", mTLS"),
               auth.enabled() ? ", token required" : "",
               o.pooled() ? "pool store PostgreSQL as daemon " + o.pool.daemon_name : "data in " + o.data_dir,
               o.manager.workers, o.manager.workers == 1 ? "" : "s");

  // Readiness follows the jobs' store (Jobs::ready): NOT_SERVING while a pool's store is
  // unreachable, so that a load balancer or a readiness probe sends requests elsewhere.
  std::atomic<bool> draining{false};
  std::mutex readiness_mu;
  std::condition_variable readiness_cv;
  std::thread readiness([&] {
    bool serving = true;
    std::unique_lock lock(readiness_mu);
    while (!readiness_cv.wait_for(lock, std::chrono::milliseconds(250), [&] { return draining.load(); })) {
      const bool ready = jobs.ready();
      if (ready == serving) continue;
      serving = ready;
      health->SetServingStatus(ready);
      spdlog::info("health {}", ready ? "SERVING: the job store is back" : "NOT_SERVING: the job store is unreachable");
    }
  });

  signals.serving();
  std::thread signal_thread([&] {
    const int sig = signals.wait();
    {
      std::lock_guard lock(readiness_mu);
      draining = true;
    }
    readiness_cv.notify_all();
    readiness.join();  // before the draining status below, which it must not overwrite
    spdlog::info("{}: draining (health NOT_SERVING, running jobs checkpoint and resume {})",
                 sig == SIGTERM ? "SIGTERM" : "SIGINT", o.pooled() ? "on a daemon of the pool" : "at the next start");
    health->SetServingStatus(false);  // every service, "" included
    jobs.begin_shutdown();            // wakes the streams so that Shutdown() does not wait on them
    // In-flight calls get a second to finish. (gRPC also waits this long for idle client
    // connections to go, so a longer grace would only delay the exit.)
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
    if (health_server) health_server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(1));
  });
  server->Wait();
  signal_thread.join();
  jobs.join();
  spdlog::info("stopped");
  if (lock_fd >= 0) ::close(lock_fd);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Signals are taken by one thread with sigwait(), so they are blocked in every thread,
  // including the ones gRPC and the workers start later.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  ms::DaemonOptions options;
  try {
    options = ms::parse_options(argc, argv);
    if (options.help) {
      std::cout << ms::daemon_usage();
      return 0;
    }
    if (options.version) {
      std::cout << "metachrond 0.1.0\n";
      return 0;
    }
    setup_logging(options.log_level);
  } catch (const std::exception& e) {
    std::cerr << "metachrond: " << e.what() << " (see metachrond --help)\n";
    return 2;
  }
  try {
    // Never freed: its thread waits in sigwait() until the process ends.
    auto* watcher = new Signals(signals);
    return serve(options, *watcher);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}

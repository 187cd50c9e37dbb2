#include "clients/cli/remote/client.h"

#include <cctype>
#include <cstdlib>
#include <fstream>

#include "clients/cli/cli.h"

namespace metachron::cli {

namespace {

std::string read_file(const std::string& path, const char* opt) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError(std::string(opt) + ": cannot read '" + path + "'");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::string token_from(const RemoteArgs& a) {
  std::string file = a.token_file.value_or(env("METACHRON_TOKEN_FILE"));
  if (!file.empty()) {
    std::string t = read_file(file, "--token-file");
    t = trim(t.substr(0, t.find('\n')));
    if (t.empty()) throw UsageError("--token-file: '" + file + "' is empty");
    return t;
  }
  return trim(env("METACHRON_TOKEN"));
}

}  // namespace

int RpcError::exit_code() const {
  switch (code_) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::NOT_FOUND:
    case grpc::StatusCode::OUT_OF_RANGE:
    case grpc::StatusCode::ALREADY_EXISTS:
      return kExitBadInput;
    default:
      return kExitFailure;
  }
}

namespace {

// --server: one HOST:PORT, any gRPC target (dns:///NAME:PORT, which resolves to every daemon of
// a pool behind one name), or a comma-separated list of IP:PORT addresses (the daemons of a pool).
std::string channel_target(const std::string& server) {
  if (server.find(',') == std::string::npos || server.find(':') == std::string::npos) return server;
  if (server.starts_with("ipv4:") || server.starts_with("ipv6:")) return server;
  const bool v6 = server.front() == '[';
  std::size_t start = 0;
  while (start <= server.size()) {
    const std::size_t end = std::min(server.find(',', start), server.size());
    const std::string one = server.substr(start, end - start);
    const bool ip = !one.empty() && (v6 ? one.front() == '[' : std::isdigit(static_cast<unsigned char>(one.front())));
    if (!ip)
      throw UsageError("--server: '" + one.substr(0, 80) +
                       "' in a list must be an IP:PORT address (all IPv4 or all [IPv6]); for host names use one "
                       "name that resolves to every daemon, dns:///NAME:PORT");
    start = end + 1;
  }
  return (v6 ? "ipv6:" : "ipv4:") + server;
}

}  // namespace

Remote::Remote(const RemoteArgs& a) {
  address_ = a.server.value_or(env("METACHRON_SERVER"));
  if (address_.empty()) address_ = "127.0.0.1:50051";
  const std::string target = channel_target(address_);
  token_ = token_from(a);
  std::shared_ptr<grpc::ChannelCredentials> creds;
  tls_ = a.tls || a.tls_cert;
  if (tls_) {
    grpc::SslCredentialsOptions ssl;
    if (a.tls_ca) ssl.pem_root_certs = read_file(*a.tls_ca, "--tls-ca");
    if (a.tls_cert.has_value() != a.tls_key.has_value()) throw UsageError("--tls-cert and --tls-key go together");
    if (a.tls_cert) {
      ssl.pem_cert_chain = read_file(*a.tls_cert, "--tls-cert");
      ssl.pem_private_key = read_file(*a.tls_key, "--tls-key");
    }
    creds = grpc::SslCredentials(ssl);
  } else {
    creds = grpc::InsecureChannelCredentials();
  }
  grpc::ChannelArguments args;
  // Frames are small but a FULL job view carries the spec (inline mesh content included).
  args.SetMaxReceiveMessageSize(128 << 20);
  args.SetMaxSendMessageSize(128 << 20);
  // Calls spread over every address the target resolves to (a pool's daemons); one address is
  // one daemon as before.
  args.SetLoadBalancingPolicyName("round_robin");
  channel_ = grpc::CreateCustomChannel(target, creds, args);
  stub_ = v1::Simulator::NewStub(channel_);
}

void Remote::prepare(grpc::ClientContext& ctx, std::chrono::milliseconds timeout) const {
  if (timeout.count() > 0) ctx.set_deadline(std::chrono::system_clock::now() + timeout);
  if (!token_.empty()) ctx.AddMetadata("authorization", "Bearer " + token_);
}

void Remote::check(const grpc::Status& s, const std::string& what) const {
  if (s.ok()) return;
  std::string msg = s.error_message();
  for (char& c : msg)
    if (c == '\n') c = ' ';  // one line, whatever the daemon sent
  switch (s.error_code()) {
    case grpc::StatusCode::UNAVAILABLE:
      // A plaintext client at a TLS daemon sees the connection close right away, as does a TLS
      // client at a plaintext one (a handshake failure): say so beside "is it running?".
      throw RpcError(what + ": cannot reach metachrond at " + address_ + " (" + msg +
                         "); is it running? (--server ADDR or METACHRON_SERVER)" +
                         (tls_ ? "; does it serve TLS? (without --tls for a plaintext daemon)"
                               : "; if it serves TLS, add --tls (and --tls-ca FILE for its certificate)"),
                     s.error_code());
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      throw RpcError(what + ": metachrond at " + address_ + " did not answer in time", s.error_code());
    case grpc::StatusCode::UNAUTHENTICATED:
      throw RpcError(what + ": " + msg + " (--token-file FILE or METACHRON_TOKEN)", s.error_code());
    default:
      throw RpcError(what + ": " + msg, s.error_code());
  }
}

std::string job_arg(const std::string& text) {
  const std::string id = text.starts_with("jobs/") ? text.substr(5) : text;
  bool ok = !id.empty() && id.size() <= 64;
  for (char c : id) ok = ok && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-');
  if (!ok) throw UsageError("'" + text + "' is not a job name (jobs/ID, as printed by submit and list)");
  return "jobs/" + id;
}

}  // namespace metachron::cli

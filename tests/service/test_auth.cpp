// Access: a bearer token (UNAUTHENTICATED without it), TLS and mTLS; health checking and
// server reflection registered (grpcurl works).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "tests/common/free_port.h"
#include "tests/service/harness.h"
#include "tests/service/proto/health_min.grpc.pb.h"
#include "tests/service/proto/reflection_min.grpc.pb.h"

namespace metachron::test {
namespace {

using namespace std::chrono_literals;

grpc::Status get_with_token(v1::Simulator::Stub& stub, const std::string& token) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 10s);
  if (!token.empty()) ctx.AddMetadata("authorization", token);
  v1::GetJobRequest req;
  req.set_name("jobs/000000000000");
  v1::Job job;
  return stub.GetJob(&ctx, req, &job);
}

TEST(ServiceAuth, BearerTokenIsRequired) {
  TempDir tmp;
  std::ofstream(tmp / "token") << "s3cret-token\n";
  Daemon daemon(tmp / "data", {"--token-file", tmp / "token"});
  auto stub = daemon.stub();
  grpc::Status s = get_with_token(*stub, "");
  EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(s.error_message().find("token"), std::string::npos);
  EXPECT_EQ(get_with_token(*stub, "Bearer wrong").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(get_with_token(*stub, "s3cret-token").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(get_with_token(*stub, "Bearer s3cret-token").error_code(), grpc::StatusCode::NOT_FOUND);  // let in
  // The scheme is case-insensitive (RFC 7235), the token is not.
  EXPECT_EQ(get_with_token(*stub, "bearer s3cret-token").error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(get_with_token(*stub, "BEARER s3cret-token").error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(get_with_token(*stub, "Bearer S3CRET-TOKEN").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(get_with_token(*stub, "Bearer").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // Submitting and streaming too.
  grpc::ClientContext ctx;
  v1::SubmitJobRequest req;
  *req.mutable_spec() = tiny_spec(0.01, 0.001);
  v1::Job job;
  EXPECT_EQ(stub->SubmitJob(&ctx, req, &job).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  grpc::Status st;
  stream_all(*stub, "jobs/000000000000", 0, &st);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

TEST(ServiceAuth, HealthAndReflectionAreRegistered) {
  TempDir tmp;
  Daemon daemon(tmp / "data");
  auto channel = daemon.channel();
  auto health = grpc::health::v1::Health::NewStub(channel);
  for (const std::string service : {"", "metachron.v1.Simulator"}) {
    grpc::ClientContext ctx;
    grpc::health::v1::HealthCheckRequest req;
    req.set_service(service);
    grpc::health::v1::HealthCheckResponse resp;
    ASSERT_TRUE(health->Check(&ctx, req, &resp).ok()) << service;
    EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING) << service;
  }
  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(channel);
  grpc::ClientContext ctx;
  auto rw = reflection->ServerReflectionInfo(&ctx);
  grpc::reflection::v1alpha::ServerReflectionRequest req;
  req.set_list_services("");
  ASSERT_TRUE(rw->Write(req));
  rw->WritesDone();
  grpc::reflection::v1alpha::ServerReflectionResponse resp;
  ASSERT_TRUE(rw->Read(&resp));
  std::vector<std::string> names;
  for (const auto& s : resp.list_services_response().service()) names.push_back(s.name());
  EXPECT_NE(std::find(names.begin(), names.end(), "metachron.v1.Simulator"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "grpc.health.v1.Health"), names.end());
  while (rw->Read(&resp)) {
  }
  EXPECT_TRUE(rw->Finish().ok());
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A throwaway CA with a server certificate for 127.0.0.1 and a client certificate.
bool make_certs(const TempDir& d) {
  std::ofstream(d / "certs.sh")
      << "set -e\n"
         "cd \"$(dirname \"$0\")\"\n"
         "openssl req -x509 -newkey rsa:2048 -nodes -keyout ca.key -out ca.pem -days 2 -subj /CN=metachron-test-ca\n"
         "printf 'subjectAltName=IP:127.0.0.1,DNS:localhost\\n' > san.ext\n"
         "for who in server client; do\n"
         "  openssl req -newkey rsa:2048 -nodes -keyout $who.key -out $who.csr -subj /CN=$who\n"
         "  openssl x509 -req -in $who.csr -CA ca.pem -CAkey ca.key -CAcreateserial -out $who.pem -days 2 -extfile "
         "san.ext\n"
         "done\n";
  const std::string cmd =
      "command -v openssl >/dev/null && bash '" + (d / "certs.sh") + "' >'" + (d / "certs.log") + "' 2>&1";
  return std::system(cmd.c_str()) == 0;
}

TEST(ServiceAuth, TlsAndMutualTls) {
  TempDir tmp;
  if (!make_certs(tmp)) GTEST_SKIP() << "openssl is not available to make test certificates";
  Daemon daemon(tmp / "data",
                {"--tls-cert", tmp / "server.pem", "--tls-key", tmp / "server.key", "--tls-client-ca", tmp / "ca.pem"});
  auto try_get = [&](std::shared_ptr<grpc::ChannelCredentials> creds) {
    auto stub = v1::Simulator::NewStub(grpc::CreateChannel(daemon.address(), creds));
    return get_with_token(*stub, "");
  };
  grpc::SslCredentialsOptions with_cert;
  with_cert.pem_root_certs = slurp(tmp / "ca.pem");
  with_cert.pem_cert_chain = slurp(tmp / "client.pem");
  with_cert.pem_private_key = slurp(tmp / "client.key");
  EXPECT_EQ(try_get(grpc::SslCredentials(with_cert)).error_code(), grpc::StatusCode::NOT_FOUND);  // served
  grpc::SslCredentialsOptions no_cert;
  no_cert.pem_root_certs = with_cert.pem_root_certs;
  EXPECT_EQ(try_get(grpc::SslCredentials(no_cert)).error_code(), grpc::StatusCode::UNAVAILABLE);  // mTLS refuses
  EXPECT_EQ(try_get(grpc::InsecureChannelCredentials()).error_code(), grpc::StatusCode::UNAVAILABLE);
  // The CLI without --tls at this daemon: the error says that it may serve TLS.
  const std::string err = tmp / "cli.err";
  const std::string cmd = std::string(METACHRON_CLI_PATH) + " list --server " + daemon.address() + " 2>'" + err +
                          "' >/dev/null";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  EXPECT_NE(slurp(err).find("add --tls"), std::string::npos) << slurp(err);
}

// --health-listen: with TLS and a token on the main port, a plaintext port that answers
// grpc.health.v1 without the token (for Kubernetes' gRPC probes) and nothing else.
TEST(ServiceAuth, AHealthPortServesHealthAloneInPlaintext) {
  TempDir tmp;
  if (!make_certs(tmp)) GTEST_SKIP() << "openssl is not available to make test certificates";
  std::ofstream(tmp / "token") << "s3cret-token\n";
  const std::string health_addr = "127.0.0.1:" + std::to_string(testing::free_loopback_port());
  Daemon daemon(tmp / "data", {"--tls-cert", tmp / "server.pem", "--tls-key", tmp / "server.key", "--token-file",
                               tmp / "token", "--health-listen", health_addr});
  auto channel = grpc::CreateChannel(health_addr, grpc::InsecureChannelCredentials());
  auto health = grpc::health::v1::Health::NewStub(channel);
  for (const std::string service : {"", "metachron.v1.Simulator"}) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + 10s);
    grpc::health::v1::HealthCheckRequest req;
    req.set_service(service);
    grpc::health::v1::HealthCheckResponse resp;
    ASSERT_TRUE(health->Check(&ctx, req, &resp).ok()) << service;
    EXPECT_EQ(resp.status(), grpc::health::v1::HealthCheckResponse::SERVING) << service;
  }
  auto stub = v1::Simulator::NewStub(channel);
  EXPECT_EQ(get_with_token(*stub, "Bearer s3cret-token").error_code(), grpc::StatusCode::UNIMPLEMENTED);
  EXPECT_NE(daemon.log().find("grpc.health.v1 alone on " + health_addr), std::string::npos) << daemon.log();
}

}  // namespace
}  // namespace metachron::test

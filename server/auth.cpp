#include "server/auth.h"

#include <cctype>

#include <fstream>
#include <stdexcept>
#include <string_view>

namespace metachron::server {

namespace {

// Compares without an early exit, so the time taken says nothing about where a guess goes
// wrong (the length is not the secret).
bool same(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace

grpc::Status TokenAuth::check(const grpc::ServerContextBase& context) const {
  if (token_.empty()) return grpc::Status::OK;
  const auto& md = context.client_metadata();
  const auto it = md.find("authorization");
  if (it == md.end())
    return {grpc::StatusCode::UNAUTHENTICATED,
            "this daemon needs a bearer token (metadata authorization: Bearer TOKEN)"};
  const std::string value(it->second.data(), it->second.size());
  // The scheme name is case-insensitive (RFC 7235 §2.1, RFC 6750 §2.1): "bearer", "BEARER".
  constexpr std::string_view kBearer = "bearer ";
  bool scheme = value.size() > kBearer.size();
  for (std::size_t i = 0; scheme && i < kBearer.size(); ++i)
    scheme = std::tolower(static_cast<unsigned char>(value[i])) == kBearer[i];
  if (!scheme || !same(std::string_view(value).substr(kBearer.size()), token_))
    return {grpc::StatusCode::UNAUTHENTICATED, "the bearer token is not accepted"};
  return grpc::Status::OK;
}

std::string TokenAuth::read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("--token-file: cannot read '" + path + "'");
  std::string line;
  std::getline(in, line);
  const auto b = line.find_first_not_of(" \t\r\n"), e = line.find_last_not_of(" \t\r\n");
  if (b == std::string::npos) throw std::runtime_error("--token-file: '" + path + "' is empty");
  return line.substr(b, e - b + 1);
}

}  // namespace metachron::server

#include "server/auth.h"

#include <openssl/crypto.h>

#include <fstream>
#include <set>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "grpc/grpc.h"
#include "grpc/grpc_security_constants.h"
#include "server/content_hash.h"

namespace shellsmooth::server {
namespace {

std::string RawDigest(std::string_view token) {
  const std::string hex = Sha256Hex(token);
  std::string raw(hex.size() / 2, '\0');
  for (size_t i = 0; i < raw.size(); ++i) {
    raw[i] = static_cast<char>(std::stoi(hex.substr(2 * i, 2), nullptr, 16));
  }
  return raw;
}

}  // namespace

Authenticator::Authenticator(const std::vector<TenantToken>& tokens, bool mtls_tenants)
    : mtls_tenants_(mtls_tenants) {
  for (const TenantToken& t : tokens) digests_.push_back(Entry{t.tenant, RawDigest(t.token)});
}

absl::StatusOr<std::string> Authenticator::Authenticate(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
    const grpc::AuthContext* auth_context) const {
  if (!digests_.empty()) {
    auto it = metadata.find("authorization");
    if (it == metadata.end()) {
      return absl::UnauthenticatedError(
          "missing bearer token (metadata 'authorization: Bearer <token>')");
    }
    const std::string_view given(it->second.data(), it->second.size());
    constexpr std::string_view kBearer = "Bearer ";
    if (given.substr(0, kBearer.size()) != kBearer) {
      return absl::UnauthenticatedError("invalid bearer token");
    }
    // Every entry is compared, in constant time, whatever matches: neither the position of a
    // match nor the token's length shows in the time taken.
    const std::string digest = RawDigest(given.substr(kBearer.size()));
    const Entry* match = nullptr;
    for (const Entry& e : digests_) {
      const bool equal = CRYPTO_memcmp(digest.data(), e.digest.data(), digest.size()) == 0;
      if (equal) match = &e;
    }
    if (match == nullptr) return absl::UnauthenticatedError("invalid bearer token");
    return match->tenant;
  }
  if (mtls_tenants_) {
    if (auth_context != nullptr) {
      for (const grpc::string_ref& cn :
           auth_context->FindPropertyValues(GRPC_X509_CN_PROPERTY_NAME)) {
        if (cn.size() > 0) return std::string(cn.data(), cn.size());
      }
    }
    return absl::UnauthenticatedError(
        "the client certificate has no subject common name (CN) to name its tenant");
  }
  return std::string();
}

absl::StatusOr<std::string> ReadTokenFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot read the token file"));
  std::ostringstream content;
  content << in.rdbuf();
  std::string token(absl::StripAsciiWhitespace(content.str()));
  if (token.empty()) return absl::InvalidArgumentError(absl::StrCat(path, ": empty token file"));
  return token;
}

absl::StatusOr<std::vector<TenantToken>> ReadTokensFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot read the tokens file"));
  std::vector<TenantToken> out;
  std::set<std::string> tenants, tokens;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const absl::string_view text = absl::StripAsciiWhitespace(line);
    if (text.empty() || text[0] == '#') continue;
    std::vector<std::string> words = absl::StrSplit(text, absl::ByAnyChar(" \t"), absl::SkipEmpty());
    if (words.size() != 2) {
      return absl::InvalidArgumentError(absl::StrCat(
          path, ":", number, ": expected 'TENANT TOKEN' (two words), found ", words.size()));
    }
    if (!tenants.insert(words[0]).second) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ":", number, ": tenant '", words[0], "' appears twice"));
    }
    if (!tokens.insert(words[1]).second) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ":", number, ": this token is already given to another tenant"));
    }
    out.push_back(TenantToken{words[0], words[1]});
  }
  if (out.empty()) return absl::InvalidArgumentError(absl::StrCat(path, ": no tenant in the file"));
  return out;
}

namespace {

class ReflectionAuthInterceptor : public grpc::experimental::Interceptor {
 public:
  ReflectionAuthInterceptor(grpc::experimental::ServerRpcInfo* info, const Authenticator* auth)
      : info_(info), auth_(auth) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      const std::multimap<grpc::string_ref, grpc::string_ref>* metadata =
          methods->GetRecvInitialMetadata();
      absl::StatusOr<std::string> tenant =
          metadata == nullptr ? absl::UnauthenticatedError("no metadata")
                              : auth_->Authenticate(*metadata, nullptr);
      if (!tenant.ok()) {
        const std::string message(tenant.status().message());
        grpc_call_cancel_with_status(info_->server_context()->c_call(),
                                     GRPC_STATUS_UNAUTHENTICATED, message.c_str(), nullptr);
      }
    }
    methods->Proceed();
  }

 private:
  grpc::experimental::ServerRpcInfo* info_;
  const Authenticator* auth_;
};

}  // namespace

grpc::experimental::Interceptor* ReflectionAuthInterceptorFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  if (!auth_->tokens_required() || !absl::StartsWith(info->method(), "/grpc.reflection.")) {
    return nullptr;
  }
  return new ReflectionAuthInterceptor(info, auth_.get());
}

}  // namespace shellsmooth::server

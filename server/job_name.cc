#include "server/job_name.h"

#include <openssl/rand.h>

#include <stdexcept>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace shellsmooth::server {
namespace {

constexpr std::string_view kPrefix = "jobs/";
constexpr size_t kIdDigits = 32;

std::string RandomHex(size_t bytes) {
  std::string raw(bytes, '\0');
  if (RAND_bytes(reinterpret_cast<unsigned char*>(raw.data()), static_cast<int>(bytes)) != 1) {
    throw std::runtime_error("OpenSSL RAND_bytes failed");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  for (char c : raw) {
    hex.push_back(kHex[static_cast<unsigned char>(c) >> 4]);
    hex.push_back(kHex[static_cast<unsigned char>(c) & 15]);
  }
  return hex;
}

}  // namespace

std::string RandomInstanceId() { return RandomHex(6); }

absl::Status ValidateInstanceId(std::string_view id) {
  if (id.empty() || id.size() > 63) {
    return absl::InvalidArgumentError("--instance-id must have 1 to 63 characters");
  }
  for (char c : id) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.' && c != '_') {
      return absl::InvalidArgumentError(absl::StrCat(
          "--instance-id '", std::string(id), "': only letters, digits, '-', '.' and '_'"));
    }
  }
  return absl::OkStatus();
}

std::string NewJobName(std::string_view instance) {
  return absl::StrCat(std::string(kPrefix), std::string(instance), "-", RandomHex(kIdDigits / 2));
}

std::string JobNameInstance(std::string_view name) {
  if (name.substr(0, kPrefix.size()) != kPrefix) return "";
  name.remove_prefix(kPrefix.size());
  if (name.size() < kIdDigits + 2 || name[name.size() - kIdDigits - 1] != '-') return "";
  for (char c : name.substr(name.size() - kIdDigits)) {
    if (!absl::ascii_isxdigit(static_cast<unsigned char>(c))) return "";
  }
  return std::string(name.substr(0, name.size() - kIdDigits - 1));
}

}  // namespace shellsmooth::server

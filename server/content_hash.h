// SHA-256 of a byte stream fed incrementally, through OpenSSL's EVP interface: the content hash
// of uploads (the geometry cache key, UploadGeometryResponse.geometry_hash), computed while the
// chunks stream in.
#pragma once

#include <memory>
#include <string>
#include <string_view>

namespace shellsmooth::server {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(Sha256&&) noexcept;
  Sha256& operator=(Sha256&&) noexcept;

  // Appends bytes to the message.
  void Update(std::string_view data);
  // Finishes the message and returns the digest as 64 lower-case hex digits; the object then
  // starts a new, empty message.
  std::string HexDigest();

 private:
  struct Context;
  std::unique_ptr<Context> context_;
};

// Hex SHA-256 of `data` in one call.
std::string Sha256Hex(std::string_view data);

}  // namespace shellsmooth::server

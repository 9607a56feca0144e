// SHA-256 (FIPS 180-4) of a byte stream, fed incrementally. Used as the content hash of
// uploaded geometries (UploadGeometry, the geometry cache key).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace shellsmooth::server {

class Sha256 {
 public:
  Sha256();
  // Appends bytes to the message.
  void Update(std::string_view data);
  // Finishes the message and returns the digest as 64 lower-case hex digits. The object must
  // not be updated afterwards.
  std::string HexDigest();

 private:
  void Block(const unsigned char* block);

  std::array<uint32_t, 8> state_;
  std::array<unsigned char, 64> buffer_{};
  size_t buffered_ = 0;
  uint64_t length_bytes_ = 0;
};

// Hex SHA-256 of `data` in one call.
std::string Sha256Hex(std::string_view data);

}  // namespace shellsmooth::server

// Reading test files: the one helper every test uses, so case files stored gzip-compressed read
// the same as plain ones.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "core/common/input_file.h"

namespace shellsmooth::testing {

// The whole content of `path`, inflated when it is gzip (as the product's readers see it).
// A file that cannot be read fails the current test and gives "".
inline std::string ReadFileContent(const std::filesystem::path& path) {
  absl::StatusOr<std::string> content = ReadInputFile(path, "test file");
  if (!content.ok()) {
    ADD_FAILURE() << content.status();
    return {};
  }
  return *std::move(content);
}

// The bytes of `path` as stored (gzip stays compressed); "" (and a test failure) when it cannot
// be read.
inline std::string ReadFileBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ADD_FAILURE() << path << ": cannot open";
    return {};
  }
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace shellsmooth::testing

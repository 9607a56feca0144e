#include "core/common/input_file.h"

#include <algorithm>
#include <cctype>
#include <fstream>

#include "absl/strings/str_cat.h"
#include "core/common/gzip.h"

namespace shellsmooth {

absl::StatusOr<std::string> ReadInputFile(const std::filesystem::path& path, std::string_view what,
                                          int64_t max_inflated_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open ", std::string(what), " ", path.string()));
  std::string content;
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size < (uintmax_t{1} << 40)) content.reserve(static_cast<size_t>(size));
  char chunk[1 << 16];
  while (in.read(chunk, sizeof(chunk)) || in.gcount() > 0) {
    content.append(chunk, static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) return absl::DataLossError(absl::StrCat("error reading ", std::string(what), " ", path.string()));
  if (absl::Status s = InflateIfGzip(content, max_inflated_bytes, path.string()); !s.ok()) {
    return s;
  }
  return content;
}

bool HasGzipSuffix(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".gz";
}

std::filesystem::path WithoutGzipSuffix(const std::filesystem::path& path) {
  if (!HasGzipSuffix(path)) return path;
  std::filesystem::path stripped = path;
  stripped.replace_extension();
  return stripped;
}

}  // namespace shellsmooth

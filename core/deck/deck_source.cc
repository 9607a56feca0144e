#include "core/deck/deck_source.h"

#include <filesystem>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"
#include "core/deck/deck_text.h"

namespace shellsmooth::deck {
namespace {

std::string Normalised(std::string_view name) {
  std::string out(name);
  for (char& c : out) {
    if (c == '\\') c = '/';
  }
  while (out.size() > 2 && out[0] == '.' && out[1] == '/') out.erase(0, 2);
  return out;
}

}  // namespace

FileResolver LocalFileResolver() {
  return [](std::string_view include_name,
            std::string_view including_name) -> absl::StatusOr<ResolvedFile> {
    std::filesystem::path path(std::string{include_name});
    if (path.is_relative()) {
      path = std::filesystem::path(std::string{including_name}).parent_path() / path;
    }
    ResolvedFile file;
    file.name = path.lexically_normal().string();
    ASSIGN_OR_RETURN(file.content, ReadInputFile(path, "included file"));
    return file;
  };
}

FileResolver MapFileResolver(absl::flat_hash_map<std::string, std::string> files) {
  auto shared =
      std::make_shared<const absl::flat_hash_map<std::string, std::string>>(std::move(files));
  return [shared](std::string_view include_name,
                  std::string_view including_name) -> absl::StatusOr<ResolvedFile> {
    // Relative to the including file's folder first (the names of the supplied files are
    // relative to the main file), then as written.
    std::vector<std::string> candidates;
    const std::string folder =
        std::filesystem::path(Normalised(including_name)).parent_path().string();
    if (!folder.empty() && !std::filesystem::path(std::string(include_name)).is_absolute()) {
      candidates.push_back(
          (std::filesystem::path(folder) / Normalised(include_name)).lexically_normal().string());
    }
    candidates.push_back(Normalised(include_name));
    auto it = shared->end();
    for (const std::string& candidate : candidates) {
      for (auto jt = shared->begin(); jt != shared->end() && it == shared->end(); ++jt) {
        if (Normalised(jt->first) == candidate) it = jt;
      }
      if (it != shared->end()) break;
    }
    if (it == shared->end()) {
      return absl::NotFoundError(
          Cat("included file '", include_name, "' was not supplied with the deck"));
    }
    return ResolvedFile{it->first, it->second};
  };
}

}  // namespace shellsmooth::deck

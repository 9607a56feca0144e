// Files of ids (`smooth --fix-nodes FILE`, `--select elements=FILE`): integers separated by
// blanks, commas or newlines; `#` or `$` starts a comment to the end of the line.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"

namespace shellsmooth {

// One id of an id file and the line it is on (1-based).
struct ListedNodeId {
  int64_t id = 0;
  int64_t line = 0;
};

// The ids of `path` in file order. `what` names the file in read errors ("--select elements
// file"), `noun` the id in parse errors ("element"). InvalidArgumentError naming file and line
// for a token that is no positive integer; NotFoundError when the file cannot be read.
absl::StatusOr<std::vector<ListedNodeId>> ReadIdFile(const std::filesystem::path& path,
                                                     std::string_view what, std::string_view noun);

}  // namespace shellsmooth

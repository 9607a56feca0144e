#include "core/selection/id_file.h"

#include <cctype>
#include <string>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "core/common/input_file.h"
#include "core/common/status_macros.h"

namespace shellsmooth {

absl::StatusOr<std::vector<ListedNodeId>> ReadIdFile(const std::filesystem::path& path,
                                                     std::string_view what,
                                                     std::string_view noun) {
  ASSIGN_OR_RETURN(const std::string content, ReadInputFile(path, what));
  std::vector<ListedNodeId> ids;
  int64_t line = 1;
  size_t i = 0;
  while (i < content.size()) {
    const char c = content[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (c == '#' || c == '$') {
      while (i < content.size() && content[i] != '\n') ++i;
    } else if (std::isspace(static_cast<unsigned char>(c)) || c == ',') {
      ++i;
    } else {
      size_t end = i;
      while (end < content.size() && !std::isspace(static_cast<unsigned char>(content[end])) &&
             content[end] != ',' && content[end] != '#' && content[end] != '$') {
        ++end;
      }
      const std::string token(content.data() + i, end - i);
      int64_t id = 0;
      if (!absl::SimpleAtoi(token, &id) || id <= 0) {
        return absl::InvalidArgumentError(
            absl::StrCat(path.string(), ":", line, ": '", token.substr(0, 40),
                         "' is not ", noun == "element" ? "an " : "a ", std::string(noun),
                         " id (a positive integer)"));
      }
      ids.push_back({id, line});
      i = end;
    }
  }
  return ids;
}

}  // namespace shellsmooth

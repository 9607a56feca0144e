// Where the files named by include statements come from (Nastran `INCLUDE`, LS-DYNA
// `*INCLUDE`, Abaqus `*INCLUDE, INPUT=` and `INPUT=` data files).
//
// A deck read from disk resolves them relative to the including file (LocalFileResolver); a
// deck received in memory (a server upload) has no file system to look in: it resolves them only
// from the files supplied with it (MapFileResolver), and without a resolver every include is an
// error that names it.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"

namespace shellsmooth::deck {

struct ResolvedFile {
  std::string name;     // resolved name (a path, or the supplied name)
  std::string content;  // bytes (gzip already inflated)
};

// `include_name` as written in the statement; `including_name` the resolved name of the file
// that holds it. Errors name what could not be found.
using FileResolver = std::function<absl::StatusOr<ResolvedFile>(std::string_view include_name,
                                                                std::string_view including_name)>;

// Local files: a relative name is taken relative to the folder of the including file, an
// absolute one as it is; gzip content is inflated. NotFoundError when the file cannot be read.
FileResolver LocalFileResolver();

// Files supplied in memory, by name as written in the include statement (exact match first,
// then the same name with `\` read as `/` and leading `./` removed). NotFoundError naming the
// include otherwise.
FileResolver MapFileResolver(absl::flat_hash_map<std::string, std::string> files);

}  // namespace shellsmooth::deck

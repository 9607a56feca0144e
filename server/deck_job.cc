#include "server/deck_job.h"

#include <algorithm>
#include <cctype>
#include <initializer_list>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/deck/deck_reader.h"
#include "core/deck/deck_source.h"
#include "core/deck/deck_writer.h"
#include "proto/convert/smoothing_convert.h"

namespace shellsmooth::server {
namespace {

std::string_view FormatLabel(v1::FileFormat format) {
  switch (format) {
    case v1::FILE_FORMAT_MSH: return "a Gmsh MSH file";
    case v1::FILE_FORMAT_NASTRAN: return "Nastran bulk data";
    case v1::FILE_FORMAT_LSDYNA: return "an LS-DYNA keyword deck";
    case v1::FILE_FORMAT_ABAQUS: return "an Abaqus input deck";
    default: return "an unknown format";
  }
}

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && s.substr(0, prefix.size()) == prefix;
}

bool OneOf(std::string_view word, std::initializer_list<std::string_view> words) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

// The format one line tells (upper-cased, leading blanks removed), UNSPECIFIED when it does not.
// Keyword lines tell only by words of the format's own vocabulary, so a Nastran large-field
// continuation (`*` in column 1) never reads as a keyword.
v1::FileFormat LineFormat(const std::string& up) {
  if (StartsWith(up, "$MESHFORMAT")) return v1::FILE_FORMAT_MSH;
  if (up.empty() || up[0] == '$' || StartsWith(up, "**")) return v1::FILE_FORMAT_UNSPECIFIED;
  if (up[0] == '*') {
    // LS-DYNA keywords join words with '_' and take no parameters on the line; Abaqus keywords
    // join words with blanks and take ", NAME=value" parameters.
    size_t end = 1;
    while (end < up.size() && (std::isalnum(static_cast<unsigned char>(up[end])) || up[end] == '_')) {
      ++end;
    }
    const std::string_view word = std::string_view(up).substr(1, end - 1);
    const std::string_view family = word.substr(0, word.find('_'));
    if (word == "KEYWORD" ||
        (word.find('_') != std::string_view::npos &&
         OneOf(family, {"ELEMENT", "SET", "SECTION", "MAT", "CONSTRAINED", "BOUNDARY", "LOAD",
                        "DEFINE", "CONTROL", "DATABASE", "PART", "NODE", "INITIAL", "CONTACT",
                        "INCLUDE", "HOURGLASS", "EOS"}))) {
      return v1::FILE_FORMAT_LSDYNA;
    }
    const bool parameters = end < up.size() && (up[end] == ',' || up[end] == ' ');
    if (word == "HEADING" ||
        (parameters && OneOf(word, {"NODE", "ELEMENT", "NSET", "ELSET", "MATERIAL", "STEP",
                                    "PART", "INSTANCE", "ASSEMBLY", "SHELL", "SOLID", "ELASTIC",
                                    "DENSITY", "STATIC", "CLOAD", "COUPLING", "SURFACE",
                                    "END", "RIGID", "KINEMATIC", "EQUATION", "MPC", "ORIENTATION",
                                    "SYSTEM", "PREPRINT", "BOUNDARY"}))) {
      return v1::FILE_FORMAT_ABAQUS;
    }
    return v1::FILE_FORMAT_UNSPECIFIED;  // *NODE, *PART, *END, ... (both, or a continuation)
  }
  for (std::string_view card : {"GRID", "CQUAD", "CTRIA", "BEGIN BULK", "CEND", "SOL ", "PSHELL",
                                "ENDDATA"}) {
    if (StartsWith(up, card)) return v1::FILE_FORMAT_NASTRAN;
  }
  return v1::FILE_FORMAT_UNSPECIFIED;
}

// The include refusal of an upload (the deck reader prefixes "<name>:<line>: INCLUDE '<name>': ").
deck::FileResolver RefuseIncludes() {
  return [](std::string_view, std::string_view) -> absl::StatusOr<deck::ResolvedFile> {
    return absl::InvalidArgumentError(
        "an upload carries one file, so included files cannot be read (the server never reads "
        "its own files): inline the included file into the deck, or smooth in-process");
  };
}

}  // namespace

std::optional<deck::DeckFormat> DeckFormatOf(v1::FileFormat format) {
  switch (format) {
    case v1::FILE_FORMAT_NASTRAN: return deck::DeckFormat::kNastran;
    case v1::FILE_FORMAT_LSDYNA: return deck::DeckFormat::kLsDyna;
    case v1::FILE_FORMAT_ABAQUS: return deck::DeckFormat::kAbaqus;
    default: return std::nullopt;
  }
}

v1::FileFormat FileFormatOf(deck::DeckFormat format) {
  switch (format) {
    case deck::DeckFormat::kNastran: return v1::FILE_FORMAT_NASTRAN;
    case deck::DeckFormat::kLsDyna: return v1::FILE_FORMAT_LSDYNA;
    case deck::DeckFormat::kAbaqus: return v1::FILE_FORMAT_ABAQUS;
  }
  return v1::FILE_FORMAT_UNSPECIFIED;
}

v1::FileFormat SniffFormat(std::string_view content, int64_t* line) {
  // The first telling line is near the top of any real file; a bounded look keeps this cheap.
  constexpr size_t kLookBytes = size_t{1} << 20;
  const std::string_view head = content.substr(0, std::min(content.size(), kLookBytes));
  int64_t number = 0;
  size_t at = 0;
  while (at < head.size()) {
    size_t end = head.find('\n', at);
    if (end == std::string_view::npos) end = head.size();
    ++number;
    size_t begin = at;
    while (begin < end && (head[begin] == ' ' || head[begin] == '\t')) ++begin;
    std::string up(head.substr(begin, std::min<size_t>(end - begin, 80)));
    for (char& c : up) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const v1::FileFormat format = LineFormat(up);
    if (format != v1::FILE_FORMAT_UNSPECIFIED) {
      if (line != nullptr) *line = number;
      return format;
    }
    at = end + 1;
  }
  return v1::FILE_FORMAT_UNSPECIFIED;
}

absl::StatusOr<deck::Deck> ReadUploadedDeck(std::string content, std::string name,
                                            v1::FileFormat format) {
  const std::optional<deck::DeckFormat> deck_format = DeckFormatOf(format);
  if (!deck_format.has_value()) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": format ", static_cast<int>(format),
                                                   " is not a deck format"));
  }
  int64_t line = 0;
  const v1::FileFormat looks = SniffFormat(content, &line);
  if (looks != v1::FILE_FORMAT_UNSPECIFIED && looks != format) {
    return absl::InvalidArgumentError(absl::StrCat(
        name, ": declared ", v1::FileFormat_Name(format), " (", std::string(FormatLabel(format)),
        ") but the content is ", std::string(FormatLabel(looks)), " (line ", line,
        "); send it with its own format"));
  }
  const deck::FileResolver refuse = RefuseIncludes();
  return deck::ReadDeck(std::move(content), std::move(name), *deck_format, &refuse);
}

absl::StatusOr<DeckJob> MakeDeckJob(deck::Deck deck, bool move_connected,
                                    const HeldNodeOptions& held, ShellMesh* mesh) {
  const std::vector<int64_t>& tags = held.tags;
  DeckJob job;
  job.move_connected = move_connected;
  job.deck = std::move(deck);
  ASSIGN_OR_RETURN(job.mesh, deck::BuildDeckMesh(job.deck));
  if (job.mesh.mesh.NumElements() == 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(job.deck.files[0].name, ": the deck has no shell elements to smooth"));
  }
  job.fixed = deck::ConnectionFixedNodes(job.deck, job.mesh, move_connected);
  if (!tags.empty()) {
    std::vector<int32_t> listed;
    listed.reserve(tags.size());
    for (size_t i = 0; i < tags.size(); ++i) {
      const int32_t d = job.deck.NodeIndex(tags[i]);
      if (d < 0) {
        return absl::InvalidArgumentError(
            absl::StrCat("spec.options.fixed_node_tags[", i, "]: node tag ", tags[i],
                         " is not a node of the deck",
                         job.deck.format == deck::DeckFormat::kAbaqus
                             ? " (Abaqus: ids of nodes outside any *PART)"
                             : ""));
      }
      listed.push_back(d);
    }
    deck::AddListedDeckNodes(job.mesh, std::move(listed), kFixedNodeTagsReason, job.fixed);
  }
  RETURN_IF_ERROR(AddHeldDeckNodes(job.deck, job.mesh, held, job.fixed));
  *mesh = std::move(job.mesh.mesh);
  job.mesh.mesh = ShellMesh();
  return job;
}

absl::StatusOr<std::string> EncodeDeckResult(DeckJob& job, const ShellMesh& smoothed,
                                             const PreparedGeometry& geometry) {
  // A midside node goes onto the face its shell was classified on (element s of the mesh is
  // shell s of the deck), as the CLI's in-process run places it.
  const deck::ProjectPoint project = [&](const Vec3& p, int32_t shell) {
    if (shell < 0 || shell >= smoothed.NumElements()) return p;
    const int face = geometry.brep.FaceIndex(smoothed.element_face[shell]);
    const FaceLocator* locator = face >= 0 ? geometry.index.face(face) : nullptr;
    return locator != nullptr ? locator->Closest(p).point : p;
  };
  RETURN_IF_ERROR(deck::ApplySmoothedPositions(job.mesh, smoothed.xyz, project,
                                               job.move_connected, job.fixed.listed_deck_nodes,
                                               job.deck)
                      .status());
  return deck::RenderDeckFile(job.deck, 0);
}

void SetDeckFixedNodes(const deck::DeckFixedNodes& fixed, v1::SmoothingReport* report) {
  SetFixedNodes(static_cast<int64_t>(fixed.nodes.size()), fixed.reasons, report);
}

}  // namespace shellsmooth::server

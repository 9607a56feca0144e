#include "client/convert_command.h"

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "client/cli_common.h"
#include "core/deck/deck_mesh.h"
#include "core/deck/deck_reader.h"
#include "core/io/mesh_files.h"

namespace shellsmooth::cli {
namespace {

struct ConvertOptions {
  std::string input, output, geometry;
  bool vtu_ascii = false;
  bool free_field = false;
};

// What a deck holds beyond its shell mesh, which another format cannot carry: one line for
// stderr, empty when nothing is left behind.
std::string LeftBehind(const deck::Deck& deck, const deck::DeckMesh& mesh) {
  std::vector<std::string> parts;
  const int64_t other_nodes =
      static_cast<int64_t>(deck.nodes.size()) - static_cast<int64_t>(mesh.mesh.NumNodes());
  int64_t second_order = 0;
  for (const deck::DeckShell& shell : deck.shells) second_order += deck::IsSecondOrder(shell.kind);
  if (other_nodes > 0) parts.push_back(absl::StrCat(other_nodes, " nodes of no shell"));
  if (second_order > 0) {
    parts.push_back(absl::StrCat(second_order, " second-order shells (written by their corners)"));
  }
  // Node and shell cards are converted; every other card or keyword is not.
  static const absl::flat_hash_set<std::string> kConverted = {
      "GRID",  "CTRIA3",    "CQUAD4",         "CTRIAR",   "CQUADR", "CTRIA6", "CQUAD8",
      "*NODE", "*KEYWORD",  "*ELEMENT_SHELL", "*END",     "*ELEMENT", "*HEADING"};
  std::vector<std::pair<std::string, int64_t>> cards;
  int64_t card_total = 0;
  for (const auto& [name, count] : deck.card_counts) {
    if (kConverted.contains(name)) continue;
    cards.emplace_back(name, count);
    card_total += count;
  }
  std::sort(cards.begin(), cards.end(),
            [](const auto& a, const auto& b) { return a.second != b.second ? a.second > b.second
                                                                           : a.first < b.first; });
  const bool more = cards.size() > 6;
  if (more) cards.resize(6);
  if (card_total > 0) {
    parts.push_back(absl::StrCat(
        card_total, " other cards / keywords (",
        absl::StrJoin(cards, ", ",
                      [](std::string* out, const auto& c) {
                        absl::StrAppend(out, c.first, " ", c.second);
                      }),
        more ? ", ..." : "", ")"));
  }
  if (parts.empty()) return "";
  return absl::StrCat("note: only the mesh part is converted; not carried over: ",
                      absl::StrJoin(parts, "; "));
}

// The input's shell mesh. A deck (Nastran, LS-DYNA, Abaqus) is read whole — coordinate systems,
// every shell card, includes — and `note` says what the output cannot carry.
absl::StatusOr<ShellMesh> ReadConvertInput(const std::string& path, std::string& note) {
  if (!deck::DeckFormatFromPath(path)) return ReadMeshFile(path);
  absl::StatusOr<deck::Deck> deck = deck::ReadDeckFile(path);
  if (!deck.ok()) return deck.status();
  absl::StatusOr<deck::DeckMesh> mesh = deck::BuildDeckMesh(*deck);
  if (!mesh.ok()) return mesh.status();
  note = LeftBehind(*deck, *mesh);
  return std::move(mesh->mesh);
}

int RunConvert(const ConvertOptions& options) {
  std::string note;
  auto mesh = ReadConvertInput(options.input, note);
  if (!mesh.ok()) return ReportError(mesh.status());
  std::optional<Brep> geometry;
  if (!options.geometry.empty()) {
    auto brep = ReadGeometryFile(options.geometry);
    if (!brep.ok()) return ReportError(brep.status());
    geometry = std::move(*brep);
  }
  WriteMeshOptions write;
  write.geometry = geometry ? &*geometry : nullptr;
  write.vtu_ascii = options.vtu_ascii;
  write.nastran_free_field = options.free_field;
  if (absl::Status s = WriteMeshFile(*mesh, options.output, write); !s.ok()) {
    return ReportError(s);
  }
  std::cerr << "wrote " << options.output << " (" << mesh->NumNodes() << " nodes, "
            << mesh->NumElements() << " elements)\n";
  if (!note.empty()) std::cerr << note << "\n";
  return kExitOk;
}

}  // namespace

void AddConvertCommand(CLI::App& app, int* exit_code) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Convert a shell mesh between .msh, Nastran, LS-DYNA, Abaqus and .vtu (by extension)");
  cmd->add_option("IN", options->input,
                  "Input mesh or deck (.msh, .bdf/.nas/.dat, .k/.key/.dyn, .inp; [.gz])")
      ->required();
  cmd->add_option("OUT", options->output,
                  "Output mesh (.msh, .bdf/.nas/.dat, .k/.key/.dyn, .inp, .vtu; [.gz])")
      ->required();
  cmd->add_option("--geometry", options->geometry,
                  "Faceted B-rep (.msh) for the VTU quality cell data (reference normals)");
  cmd->add_flag("--vtu-ascii", options->vtu_ascii, "VTU: ASCII data instead of binary");
  cmd->add_flag("--free-field", options->free_field,
                "Nastran: free-field (comma) cards instead of large field");
  cmd->callback([options, exit_code] { *exit_code = RunConvert(*options); });
}

}  // namespace shellsmooth::cli

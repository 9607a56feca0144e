// An analysis deck as read (docs/formats.md "Analysis decks"): the original text of every file
// (the main one and each included one), plus what the smoother needs from it — the nodes with
// where their coordinates are written, the shell elements, and the nodes that something other
// than the smoothed shells references (connection nodes).
//
// The text is kept byte for byte; writing the deck back (deck_writer.h) copies it and rewrites
// only the coordinate fields of the nodes that moved. The format parsers (nastran_deck.h,
// lsdyna_deck.h, abaqus_deck.h) fill a Deck; deck_mesh.h turns it into the ShellMesh the smoother
// takes and carries moved positions back.
//
// Indices are 0-based positions in the arrays of this struct; ids are those of the file.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "core/common/types.h"
#include "core/deck/coordinate_system.h"
#include "core/deck/number_format.h"

namespace shellsmooth::deck {

enum class DeckFormat : uint8_t { kNastran, kLsDyna, kAbaqus };

// "Nastran bulk data", "LS-DYNA keyword", "Abaqus input".
std::string_view DeckFormatName(DeckFormat format);

// One file of the deck. files[0] is the main file; the others were named by an include
// statement (INCLUDE, *INCLUDE, INPUT=) in `parent`.
struct DeckFile {
  std::string name;          // resolved name (a path, or the name of an upload)
  std::string include_name;  // as written in the include statement; empty for the main file
  int32_t parent = -1;       // index of the including file, -1 for the main file
  int64_t include_line = 0;  // line of the include statement in `parent`
  std::string content;       // the bytes as read (after gzip inflation)
};

// Where one coordinate value of a node is written.
struct CoordinateField {
  int64_t line_begin = -1;       // byte offset of its line in the file; -1: the line is absent
                                 // (a large-field GRID without its continuation: X3 is blank)
  int32_t column = 0;            // fixed format: first column (0-based, after tab expansion);
                                 // free format: index of the comma-separated token on the line
  int16_t width = 0;             // fixed format: field width; 0 for free format
  bool free = false;             // comma-separated token
  bool right_justified = false;  // fixed format: the value as read ended at the field's end
};

struct DeckNode {
  int64_t id = 0;
  int32_t scope = 0;  // Abaqus part (index into Deck::scopes); 0 elsewhere
  int32_t file = 0;
  int64_t line = 0;             // 1-based line of its card / data line
  int64_t card_end = 0;         // byte offset just past the last line of its card (Nastran: where
                                // a missing large-field continuation line goes)
  int32_t system_id = 0;        // coordinate system the values are written in (Nastran CP, Abaqus
                                // SYSTEM); 0 = basic
  bool resolved = true;         // false: that system could not be resolved; the node stays fixed
  Vec3 written = Vec3::Zero();  // the three values as written (in system_id)
  Vec3 xyz = Vec3::Zero();      // basic (global) coordinates, model units
  std::array<CoordinateField, 3> fields;
  RealStyle style = RealStyle::kNastran;
  // Set by SetNodePosition when the node moves; the writer rewrites its fields.
  bool moved = false;
  Vec3 new_xyz = Vec3::Zero();
};

enum class ShellKind : uint8_t { kTria3, kQuad4, kTria6, kQuad8 };

inline int CornerCount(ShellKind kind) {
  return kind == ShellKind::kTria3 || kind == ShellKind::kTria6 ? 3 : 4;
}
inline bool IsSecondOrder(ShellKind kind) {
  return kind == ShellKind::kTria6 || kind == ShellKind::kQuad8;
}

struct DeckShell {
  int64_t id = 0;
  int32_t part = 0;  // Nastran PID, LS-DYNA PID, Abaqus: 1-based index of its ELSET name
  ShellKind kind = ShellKind::kQuad4;
  int32_t file = 0;
  int64_t line = 0;
  int16_t name = 0;  // index into Deck::names (card / keyword / element type)
  // Corner nodes (indices into Deck::nodes), then midside nodes in edge order (edge k joins
  // corner k and corner k+1 mod corners); -1 where absent (a second-order element may omit
  // midside nodes).
  std::array<int32_t, 8> nodes{-1, -1, -1, -1, -1, -1, -1, -1};
};

// One reason a node is a connection node: the card or keyword (Deck::names) that references it.
struct NodeReference {
  int32_t node = -1;
  int16_t name = 0;
  friend bool operator==(const NodeReference&, const NodeReference&) = default;
};

struct Deck {
  DeckFormat format = DeckFormat::kNastran;
  std::vector<DeckFile> files;
  std::vector<DeckNode> nodes;  // in file order (depth first through includes)
  std::vector<DeckShell> shells;
  // Names of cards / keywords / element types referenced by shells and references.
  std::vector<std::string> names;
  // Nodes referenced by anything but the smoothed shells, sorted by node then name, unique.
  std::vector<NodeReference> references;
  // Coordinate systems of the deck by id (resolved ones only).
  absl::flat_hash_map<int64_t, CoordinateSystem> systems;
  // Abaqus part names (scopes[0] = "" for nodes outside any part).
  std::vector<std::string> scopes{""};
  // Named sets as the deck defines them (docs/formats.md "Named sets"), by name: Nastran SET1 by
  // its SID ("12"); LS-DYNA *SET_NODE / *SET_SHELL by SID; Abaqus *NSET / *ELSET by upper-case
  // name, "PART.NAME" (upper case) for a set defined inside a *PART or with INSTANCE= (the
  // instance's part). Node sets hold indices into `nodes`, element sets indices into `shells`
  // (other elements of a set are not kept); ascending and distinct. Labels no node / shell has
  // are dropped.
  std::map<std::string, std::vector<int32_t>> node_sets;
  std::map<std::string, std::vector<int32_t>> element_sets;
  // Abaqus: the element sets a *SHELL SECTION assigns (keys of element_sets), what `--select
  // pid=NAME` names.
  std::vector<std::string> section_sets;
  // Non-fatal findings: unresolved systems, references to undefined nodes, unknown lines.
  std::vector<std::string> warnings;
  int64_t warnings_dropped = 0;  // beyond kMaxWarnings
  // Cards / keywords seen, by upper-case name (kept byte-identical whatever they are).
  absl::flat_hash_map<std::string, int64_t> card_counts;

  // (scope, id) -> node index.
  absl::flat_hash_map<std::pair<int32_t, int64_t>, int32_t> node_index;

  static constexpr size_t kMaxWarnings = 100;

  int32_t NodeIndex(int64_t id, int32_t scope = 0) const {
    auto it = node_index.find({scope, id});
    return it == node_index.end() ? -1 : it->second;
  }
  // "17", or "Part-2.17" for a node inside an Abaqus part.
  std::string NodeLabel(int32_t node) const;
  // Index of `name` in names, added when new. Past kMaxNames distinct names (a hostile deck of
  // made-up keywords) every new name shares the index of "(other)".
  int16_t NameIndex(std::string_view name);
  static constexpr size_t kMaxNames = 30000;
  absl::flat_hash_map<std::string, int16_t> name_lookup;
  void Warn(std::string message);
  // Position of line `line_begin` of file `file` as "name:line" (for messages).
  std::string Where(int32_t file, int64_t line) const;

  // Moves node `node` to basic coordinates `xyz` (the writer rewrites its fields). Setting the
  // position it was read with clears the move.
  void SetNodePosition(int32_t node, const Vec3& xyz);
};

}  // namespace shellsmooth::deck

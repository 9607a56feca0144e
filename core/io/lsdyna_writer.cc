#include "core/io/lsdyna_writer.h"

#include <algorithm>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
#include "core/deck/number_format.h"
#include "core/io/mesh_write_check.h"
#include "core/io/nastran_writer.h"

namespace shellsmooth {
namespace {

constexpr int64_t kMaxStandardId = 99999999;  // 8 columns
constexpr int kRealWidth = 16;

void AppendRight(std::string& line, std::string_view field, int width) {
  if (static_cast<int>(field.size()) < width) line.append(width - field.size(), ' ');
  line.append(field);
}

}  // namespace

absl::Status WriteLsDyna(const ShellMesh& mesh, std::ostream& out) {
  RETURN_IF_ERROR(CheckMeshForWriting(mesh, {.writer = "LS-DYNA", .node_id = "node id",
                                             .element_id = "element id",
                                             .max_id = kMaxLsDynaId}));
  ASSIGN_OR_RETURN(std::vector<int> pids, NastranPropertyIds(mesh));
  int64_t largest = 0;
  for (int64_t t : mesh.node_tags) largest = std::max(largest, t);
  for (int64_t t : mesh.element_tags) largest = std::max(largest, t);
  const bool i10 = largest > kMaxStandardId;
  const int id_width = i10 ? 10 : 8;
  const char* suffix = i10 ? " %" : "";

  std::string text;
  absl::StrAppendFormat(&text,
                        "*KEYWORD\n"
                        "$ shellsmooth LS-DYNA mesh: %d nodes, %d shells (%s format)\n"
                        "$ NID = node tag, EID = element tag, PID = face tag\n",
                        mesh.NumNodes(), mesh.NumElements(), i10 ? "I10" : "standard");
  absl::StrAppendFormat(&text, "*NODE%s\n", suffix);
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
    AppendRight(text, std::to_string(mesh.node_tags[v]), id_width);
    for (int k = 0; k < 3; ++k) {
      AppendRight(text, deck::FormatReal(mesh.xyz[v][k], kRealWidth, deck::RealStyle::kFortran),
                  kRealWidth);
    }
    AppendRight(text, "0", id_width);
    AppendRight(text, "0", id_width);
    text.push_back('\n');
  }
  absl::StrAppendFormat(&text, "*ELEMENT_SHELL%s\n", suffix);
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    AppendRight(text, std::to_string(mesh.element_tags[e]), id_width);
    AppendRight(text, std::to_string(pids[e]), id_width);
    const std::array<int32_t, 4>& nodes = mesh.element_nodes[e];
    const int corners = mesh.NumCorners(e);
    for (int k = 0; k < 4; ++k) {
      const int32_t v = nodes[std::min(k, corners - 1)];
      AppendRight(text, std::to_string(mesh.node_tags[v]), id_width);
    }
    text.push_back('\n');
  }
  text.append("*END\n");
  out << text;
  if (!out) return absl::DataLossError("LS-DYNA writer: the output stream failed");
  return absl::OkStatus();
}

}  // namespace shellsmooth

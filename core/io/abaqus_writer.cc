#include "core/io/abaqus_writer.h"

#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/status_macros.h"
#include "core/deck/number_format.h"
#include "core/io/mesh_write_check.h"
#include "core/io/nastran_writer.h"

namespace shellsmooth {

absl::Status WriteAbaqus(const ShellMesh& mesh, std::ostream& out) {
  RETURN_IF_ERROR(CheckMeshForWriting(mesh, {.writer = "Abaqus", .node_id = "node label",
                                             .element_id = "element label",
                                             .max_id = kMaxAbaqusId}));
  ASSIGN_OR_RETURN(std::vector<int> pids, NastranPropertyIds(mesh));
  std::string text;
  absl::StrAppendFormat(&text,
                        "*HEADING\n"
                        "shellsmooth Abaqus mesh: %d nodes, %d shells\n"
                        "** node label = node tag, element label = element tag, ELSET PID<p> = "
                        "face tag p\n",
                        mesh.NumNodes(), mesh.NumElements());
  text.append("*NODE\n");
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
    absl::StrAppend(&text, mesh.node_tags[v]);
    for (int k = 0; k < 3; ++k) {
      absl::StrAppend(&text, ", ",
                      deck::FormatReal(mesh.xyz[v][k], 0, deck::RealStyle::kFortran));
    }
    text.push_back('\n');
  }
  int open_corners = 0, open_pid = 0;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    const int corners = mesh.NumCorners(e);
    if (corners != open_corners || pids[e] != open_pid) {
      absl::StrAppendFormat(&text, "*ELEMENT, TYPE=%s, ELSET=PID%d\n",
                            corners == 4 ? "S4R" : "S3R", pids[e]);
      open_corners = corners;
      open_pid = pids[e];
    }
    absl::StrAppend(&text, mesh.element_tags[e]);
    for (int k = 0; k < corners; ++k) {
      absl::StrAppend(&text, ", ", mesh.node_tags[mesh.element_nodes[e][k]]);
    }
    text.push_back('\n');
  }
  out << text;
  if (!out) return absl::DataLossError("Abaqus writer: the output stream failed");
  return absl::OkStatus();
}

}  // namespace shellsmooth

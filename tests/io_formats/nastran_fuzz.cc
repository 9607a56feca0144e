// libFuzzer target for the Nastran reader (built with -DSHELLSMOOTH_FUZZ=ON, clang).
// Any input must give a mesh or an InvalidArgumentError, never a crash; an accepted mesh must
// satisfy the reader's output contract and survive writer -> reader round trips (free field
// bit-exact, large field same topology and within the documented precision).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string_view>

#include "core/io/nastran_reader.h"
#include "core/io/nastran_writer.h"

namespace {

using shellsmooth::ShellMesh;

void Check(bool condition) {
  if (!condition) __builtin_trap();
}

void CheckContract(const ShellMesh& mesh) {
  const size_t n = mesh.xyz.size();
  Check(mesh.node_tags.size() == n && mesh.classification.size() == n);
  Check(mesh.element_tags.size() == mesh.element_nodes.size());
  Check(mesh.element_face.size() == mesh.element_nodes.size());
  Check(!mesh.element_nodes.empty());
  for (size_t i = 0; i < n; ++i) {
    Check(mesh.node_tags[i] >= 1 && mesh.xyz[i].allFinite());
    Check(mesh.NodeIndex(mesh.node_tags[i]) == static_cast<int32_t>(i));
  }
  for (size_t e = 0; e < mesh.element_nodes.size(); ++e) {
    Check(mesh.element_tags[e] >= 1 && mesh.element_face[e] >= 1);
    const auto& nodes = mesh.element_nodes[e];
    const int corners = ShellMesh::IsQuad(nodes) ? 4 : 3;
    if (corners == 3) Check(nodes[3] == -1);
    for (int c = 0; c < corners; ++c) {
      Check(nodes[c] >= 0 && static_cast<size_t>(nodes[c]) < n);
      for (int j = 0; j < c; ++j) Check(nodes[j] != nodes[c]);
    }
  }
}

void CheckRoundTrip(const ShellMesh& mesh, shellsmooth::NastranFormat format) {
  std::ostringstream out;
  // The writer may refuse ids or PIDs above 99999999, which the reader accepts.
  if (!shellsmooth::WriteNastran(mesh, out, format).ok()) return;
  absl::StatusOr<ShellMesh> back = shellsmooth::ReadNastran(out.str(), "rewritten");
  Check(back.ok());
  Check(back->node_tags == mesh.node_tags && back->element_tags == mesh.element_tags);
  Check(back->element_nodes == mesh.element_nodes && back->element_face == mesh.element_face);
  for (size_t i = 0; i < mesh.xyz.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double x = mesh.xyz[i][k], y = back->xyz[i][k];
      if (format == shellsmooth::NastranFormat::kFreeField) {
        Check(x == y && std::signbit(x) == std::signbit(y));
      } else {
        Check(std::abs(y - x) <= 1e-9 * std::abs(x));  // >= 10 digits in 16 columns
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view content(reinterpret_cast<const char*>(data), size);
  shellsmooth::NastranReadStats stats;
  absl::StatusOr<ShellMesh> mesh = shellsmooth::ReadNastran(content, "fuzz", &stats);
  if (!mesh.ok()) {
    Check(mesh.status().code() == absl::StatusCode::kInvalidArgument);
    Check(mesh.status().message().substr(0, 4) == "fuzz");
    return 0;
  }
  CheckContract(*mesh);
  Check(stats.ctria3_cards + stats.cquad4_cards == mesh->NumElements());
  CheckRoundTrip(*mesh, shellsmooth::NastranFormat::kFreeField);
  CheckRoundTrip(*mesh, shellsmooth::NastranFormat::kLargeField);
  return 0;
}

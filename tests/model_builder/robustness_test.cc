// Single-edit corruptions of valid documents: BuildBrep / BuildShellMesh must answer every one
// with a value or an InvalidArgumentError (never crash, never another code), and a builder that
// accepts an edited geometry must still produce closed loops.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "core/brep/brep_builder.h"
#include "core/mesh/mesh_builder.h"
#include "tests/model_builder/build_checks.h"
#include "tests/model_builder/msh_fixtures.h"

namespace shellsmooth {
namespace {

// Every document obtained from `doc` by one edit: a node tag of an element replaced by the
// next one in its block, or by an undefined tag; a bounding sign flipped; an element removed.
std::vector<MshDocument> Mutations(const MshDocument& doc) {
  std::vector<MshDocument> out;
  for (size_t b = 0; b < doc.element_blocks.size(); ++b) {
    const MshElementBlock& block = doc.element_blocks[b];
    for (size_t i = 0; i < block.node_tags.size(); ++i) {
      MshDocument m = doc;
      auto& tags = m.element_blocks[b].node_tags;
      tags[i] = tags[(i + 1) % tags.size()];
      out.push_back(std::move(m));
      MshDocument u = doc;
      u.element_blocks[b].node_tags[i] = 123456789;
      out.push_back(std::move(u));
    }
    for (size_t e = 0; e < block.tags.size(); ++e) {
      MshDocument m = doc;
      auto& mb = m.element_blocks[b];
      const size_t npe = static_cast<size_t>(mb.nodes_per_element);
      mb.tags.erase(mb.tags.begin() + static_cast<std::ptrdiff_t>(e));
      mb.node_tags.erase(mb.node_tags.begin() + static_cast<std::ptrdiff_t>(e * npe),
                         mb.node_tags.begin() + static_cast<std::ptrdiff_t>((e + 1) * npe));
      out.push_back(std::move(m));
    }
  }
  for (size_t s = 0; s < doc.entities.surfaces.size(); ++s) {
    for (size_t k = 0; k < doc.entities.surfaces[s].bounding_curves.size(); ++k) {
      MshDocument m = doc;
      m.entities.surfaces[s].bounding_curves[k] *= -1;
      out.push_back(std::move(m));
    }
  }
  for (size_t c = 0; c < doc.entities.curves.size(); ++c) {
    for (size_t k = 0; k < doc.entities.curves[c].bounding_points.size(); ++k) {
      MshDocument m = doc;
      m.entities.curves[c].bounding_points[k] *= -1;
      out.push_back(std::move(m));
    }
  }
  return out;
}

TEST(BuilderRobustnessTest, GeometryEditsGiveAValueOrANamedError) {
  const std::vector<MshDocument> docs = {testing::SquareBuilder(3, false).Build(),
                                         testing::Cylinder(5, 2, false),
                                         testing::TwoSquares(2, false)};
  int errors = 0, accepted = 0;
  for (const MshDocument& doc : docs) {
    for (const MshDocument& m : Mutations(doc)) {
      absl::StatusOr<Brep> brep = BuildBrep(m, "geometry.msh");
      if (brep.ok()) {
        ++accepted;
        testing::ExpectLoopsChain(*brep);
      } else {
        ++errors;
        EXPECT_EQ(brep.status().code(), absl::StatusCode::kInvalidArgument) << brep.status();
        EXPECT_EQ(brep.status().message().substr(0, 14), "geometry.msh: ");
      }
    }
  }
  // Most single edits break a chain, a loop or the conformity; a few (e.g. removing a point
  // element) are harmless.
  EXPECT_GT(errors, 10 * accepted);
}

TEST(BuilderRobustnessTest, MeshEditsGiveAValueOrANamedError) {
  const std::vector<MshDocument> docs = {testing::SquareBuilder(3, true).Build(),
                                         testing::Cylinder(5, 2, true),
                                         testing::TwoSquares(2, true)};
  int errors = 0;
  for (const MshDocument& doc : docs) {
    for (const MshDocument& m : Mutations(doc)) {
      absl::StatusOr<ShellMesh> mesh = BuildShellMesh(m, "mesh.msh");
      if (mesh.ok()) {
        // Whatever was accepted writes back to the same mesh.
        absl::StatusOr<ShellMesh> again = BuildShellMesh(ShellMeshToMsh(*mesh), "mesh.msh");
        ASSERT_TRUE(again.ok()) << again.status();
        testing::ExpectSameMesh(*mesh, *again);
      } else {
        ++errors;
        EXPECT_EQ(mesh.status().code(), absl::StatusCode::kInvalidArgument) << mesh.status();
        EXPECT_EQ(mesh.status().message().substr(0, 10), "mesh.msh: ");
      }
    }
  }
  EXPECT_GT(errors, 0);
}

}  // namespace
}  // namespace shellsmooth

// core/io LS-DYNA and Abaqus writers: what they write reads back through the deck readers
// (core/deck) as the same nodes, coordinates, elements and parts; bad meshes write nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "core/deck/abaqus_deck.h"
#include "core/deck/deck_mesh.h"
#include "core/deck/lsdyna_deck.h"
#include "core/io/abaqus_writer.h"
#include "core/io/lsdyna_writer.h"
#include "core/io/mesh_files.h"
#include "core/io/nastran_writer.h"
#include "tests/common/test_data.h"
#include "tests/io_formats/test_meshes.h"

namespace shellsmooth {
namespace {

using ::testing::HasSubstr;
using testing::ZooMesh;

enum class Format { kLsDyna, kAbaqus };

std::string Write(const ShellMesh& mesh, Format format) {
  std::ostringstream out;
  const absl::Status s = format == Format::kLsDyna ? WriteLsDyna(mesh, out) : WriteAbaqus(mesh, out);
  EXPECT_TRUE(s.ok()) << s;
  return out.str();
}

deck::DeckMesh ReadBack(const std::string& text, Format format) {
  absl::StatusOr<deck::Deck> deck =
      format == Format::kLsDyna ? deck::ReadLsDynaDeck(text, "out.k", nullptr)
                                : deck::ReadAbaqusDeck(text, "out.inp", nullptr);
  EXPECT_TRUE(deck.ok()) << deck.status() << "\n" << text.substr(0, 600);
  if (!deck.ok()) return {};
  EXPECT_TRUE(deck->warnings.empty()) << deck->warnings.front();
  absl::StatusOr<deck::DeckMesh> mesh = deck::BuildDeckMesh(*deck);
  EXPECT_TRUE(mesh.ok()) << mesh.status();
  return mesh.ok() ? *std::move(mesh) : deck::DeckMesh{};
}

// Nodes used by an element (the deck mesh holds only those), in mesh order.
std::vector<int32_t> UsedNodes(const ShellMesh& mesh) {
  std::vector<bool> used(mesh.NumNodes(), false);
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    for (int k = 0; k < mesh.NumCorners(e); ++k) used[mesh.element_nodes[e][k]] = true;
  }
  std::vector<int32_t> out;
  for (int32_t v = 0; v < mesh.NumNodes(); ++v) {
    if (used[v]) out.push_back(v);
  }
  return out;
}

// `back` has the nodes (tags, coordinates within `relative` of each value plus `absolute`; both 0:
// bit-identical), the elements (tags, corners by tag) of `mesh`, and elements share a part
// exactly when they share a face.
void ExpectSameMesh(const ShellMesh& mesh, const ShellMesh& back, double relative,
                    double absolute = 0.0) {
  const std::vector<int32_t> used = UsedNodes(mesh);
  ASSERT_EQ(back.NumNodes(), static_cast<int32_t>(used.size()));
  ASSERT_EQ(back.NumElements(), mesh.NumElements());
  for (size_t i = 0; i < used.size(); ++i) {
    const int32_t v = used[i];
    ASSERT_EQ(back.node_tags[i], mesh.node_tags[v]);
    for (int k = 0; k < 3; ++k) {
      const double a = mesh.xyz[v][k], b = back.xyz[i][k];
      if (relative == 0.0) {
        EXPECT_EQ(std::signbit(a), std::signbit(b)) << "node " << mesh.node_tags[v];
        EXPECT_EQ(a, b) << "node " << mesh.node_tags[v] << " coordinate " << k;
      } else {
        EXPECT_LE(std::abs(a - b), relative * std::abs(a) + absolute)
            << "node " << mesh.node_tags[v] << " coordinate " << k;
      }
    }
  }
  std::map<std::pair<int, int>, int> pairs;  // (face, part) seen together
  std::set<int> faces, parts;
  for (int32_t e = 0; e < mesh.NumElements(); ++e) {
    ASSERT_EQ(back.element_tags[e], mesh.element_tags[e]);
    ASSERT_EQ(back.NumCorners(e), mesh.NumCorners(e)) << "element " << mesh.element_tags[e];
    for (int k = 0; k < mesh.NumCorners(e); ++k) {
      EXPECT_EQ(back.node_tags[back.element_nodes[e][k]],
                mesh.node_tags[mesh.element_nodes[e][k]]);
    }
    ++pairs[{mesh.element_face[e], back.element_face[e]}];
    faces.insert(mesh.element_face[e]);
    parts.insert(back.element_face[e]);
  }
  EXPECT_EQ(pairs.size(), faces.size());
  EXPECT_EQ(pairs.size(), parts.size());
}

TEST(LsDynaWriterTest, ZooReadsBackWithinSixteenColumns) {
  const ShellMesh mesh = ZooMesh();
  const std::string text = Write(mesh, Format::kLsDyna);
  EXPECT_THAT(text, HasSubstr("*NODE\n"));
  EXPECT_THAT(text, HasSubstr("*ELEMENT_SHELL\n"));
  // 16 columns keep >= 9 significant digits for any double (-1.7976931e+308).
  ExpectSameMesh(mesh, ReadBack(text, Format::kLsDyna).mesh, 5e-9);
  // The PIDs are the Nastran writer's: faces 3, 0, 3, -2 -> 3, 3+1-0, 3, 3+1+2.
  const deck::DeckMesh back = ReadBack(text, Format::kLsDyna);
  EXPECT_EQ(back.mesh.element_face, (std::vector<int>{3, 4, 3, 6}));
}

TEST(LsDynaWriterTest, IdsBeyondEightDigitsUseI10) {
  ShellMesh mesh = ZooMesh();
  mesh.node_tags[1] = 1234567890;
  mesh.element_tags[0] = 2000000000;
  mesh.BuildNodeIndex();
  const std::string text = Write(mesh, Format::kLsDyna);
  EXPECT_THAT(text, HasSubstr("*NODE %\n"));
  EXPECT_THAT(text, HasSubstr("*ELEMENT_SHELL %\n"));
  ExpectSameMesh(mesh, ReadBack(text, Format::kLsDyna).mesh, 5e-9);
}

TEST(AbaqusWriterTest, ZooReadsBackExactly) {
  const ShellMesh mesh = ZooMesh();
  const std::string text = Write(mesh, Format::kAbaqus);
  EXPECT_THAT(text, HasSubstr("*ELEMENT, TYPE=S4R, ELSET=PID3\n"));
  EXPECT_THAT(text, HasSubstr("*ELEMENT, TYPE=S3R, ELSET=PID6\n"));
  ExpectSameMesh(mesh, ReadBack(text, Format::kAbaqus).mesh, 0.0);
}

TEST(DeckMeshWritersTest, EveryBundledCaseReadsBack) {
  for (const std::string& name : testing::AllCases()) {
    SCOPED_TRACE(name);
    absl::StatusOr<ShellMesh> mesh = ReadMeshFile(testing::CaseMesh(testing::CaseDir(name)));
    ASSERT_TRUE(mesh.ok()) << mesh.status();
    // Model coordinates of ordinary magnitude keep >= 14 significant digits in 16 columns;
    // values near 0 (1e-16) are kept to 1e-15 of the model's size.
    double size = 0.0;
    for (const Vec3& p : mesh->xyz) size = std::max(size, p.cwiseAbs().maxCoeff());
    ExpectSameMesh(*mesh, ReadBack(Write(*mesh, Format::kLsDyna), Format::kLsDyna).mesh, 5e-13,
                   1e-15 * size);
    ExpectSameMesh(*mesh, ReadBack(Write(*mesh, Format::kAbaqus), Format::kAbaqus).mesh, 0.0);
  }
}

TEST(DeckMeshWritersTest, BadMeshesWriteNothing) {
  struct Case {
    const char* what;
    void (*damage)(ShellMesh&);
    const char* message;
  };
  const Case cases[] = {
      {"non-finite", [](ShellMesh& m) { m.xyz[2].x() = std::nan(""); },
       "node 4 has a non-finite coordinate"},
      {"duplicate node", [](ShellMesh& m) { m.node_tags[1] = 5; }, "duplicate node tag 5"},
      {"id too large", [](ShellMesh& m) { m.node_tags[1] = 3000000000; }, "must be in [1, 2147483647]"},
      {"id zero", [](ShellMesh& m) { m.element_tags[1] = 0; }, "element 0 (index 1)"},
      {"repeated node", [](ShellMesh& m) { m.element_nodes[0][3] = 0; },
       "element 11 repeats node 5 (corners 1 and 4)"},
  };
  for (const Case& c : cases) {
    for (Format format : {Format::kLsDyna, Format::kAbaqus}) {
      SCOPED_TRACE(std::string(c.what) + (format == Format::kLsDyna ? " LS-DYNA" : " Abaqus"));
      ShellMesh mesh = ZooMesh();
      c.damage(mesh);
      std::ostringstream out;
      const absl::Status s =
          format == Format::kLsDyna ? WriteLsDyna(mesh, out) : WriteAbaqus(mesh, out);
      EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
      EXPECT_THAT(s.message(), HasSubstr(c.message));
      EXPECT_THAT(s.message(), HasSubstr(format == Format::kLsDyna ? "LS-DYNA writer" : "Abaqus writer"));
      EXPECT_TRUE(out.str().empty());
    }
  }
}

}  // namespace
}  // namespace shellsmooth

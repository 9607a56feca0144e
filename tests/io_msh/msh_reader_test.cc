// ReadMsh: the bundled cases against their case.json counts, small hand-written files, the
// bad-input corpus (message names line / byte offset and the problem) and truncations.
#include "core/io/msh_reader.h"

#include <cstring>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/io/msh_writer.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/test_data.h"
#include "tests/io_msh/msh_test_util.h"

namespace shellsmooth {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// The tiny two-quad example of gmsh.html §9.1 with $Entities, one curve and a point added.
constexpr char kSmall[] = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
1
2 5 "sheet metal"
$EndPhysicalNames
$Entities
1 1 1 0
1 0 0 0 0
1 0 0 0 2 0 0 0 2 1 -1
1 0 0 0 2 1 0 1 5 1 1
$EndEntities
$Nodes
3 6 1 6
0 1 0 1
1
0. 0. 0.
1 1 0 1
2
1. 0. 0.
2 1 0 4
3
4
5
6
1. 1. 0.
0. 1. 0.
2. 0. 0.
2. 1. 0.
$EndNodes
$Elements
3 4 1 4
0 1 15 1
4 1
1 1 1 1
3 1 2
2 1 3 2
1 1 2 3 4
2 2 5 6 3
$EndElements
$Comments
anything $Nodes here is ignored
$EndComments
)";

TEST(MshReaderTest, ReadsTheSmallExample) {
  auto doc = ReadMsh(kSmall, "small.msh");
  ASSERT_TRUE(doc.ok()) << doc.status();
  EXPECT_FALSE(doc->binary);
  ASSERT_EQ(doc->physical_names.size(), 1u);
  EXPECT_EQ(doc->physical_names[0].name, "sheet metal");
  EXPECT_EQ(doc->physical_names[0].tag, 5);
  ASSERT_EQ(doc->entities.points.size(), 1u);
  ASSERT_EQ(doc->entities.curves.size(), 1u);
  ASSERT_EQ(doc->entities.surfaces.size(), 1u);
  EXPECT_EQ(doc->entities.curves[0].bounding_points, (std::vector<int>{1, -1}));
  EXPECT_EQ(doc->entities.curves[0].box.max, Vec3(2, 0, 0));
  EXPECT_EQ(doc->entities.surfaces[0].physical_tags, (std::vector<int>{5}));
  EXPECT_EQ(doc->entities.surfaces[0].bounding_curves, (std::vector<int>{1}));
  EXPECT_EQ(doc->entities.SurfaceIndex(1), 0);
  ASSERT_EQ(doc->node_blocks.size(), 3u);
  EXPECT_EQ(doc->node_blocks[2].entity_dim, 2);
  EXPECT_EQ(doc->node_blocks[2].tags, (std::vector<int64_t>{3, 4, 5, 6}));
  EXPECT_EQ(doc->node_blocks[2].xyz[2], Vec3(2, 0, 0));
  EXPECT_TRUE(doc->node_blocks[2].uv.empty());
  ASSERT_EQ(doc->element_blocks.size(), 3u);
  EXPECT_EQ(doc->element_blocks[2].element_type, 3);
  EXPECT_EQ(doc->element_blocks[2].nodes_per_element, 4);
  EXPECT_EQ(doc->element_blocks[2].node_tags, (std::vector<int64_t>{1, 2, 3, 4, 2, 5, 6, 3}));
  EXPECT_EQ(doc->skipped_sections, (std::vector<std::string>{"Comments"}));
}

TEST(MshReaderTest, ReadsParametricNodes) {
  const std::string text = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Nodes
2 3 1 3
1 4 1 1
1
0.5 0 0 0.25
2 7 1 2
2
3
1 2 3 0.125 0.75
4 5 6 -1 2
$EndNodes
$Elements
0 0 0 0
$EndElements
)";
  auto doc = ReadMsh(text, "param.msh");
  ASSERT_TRUE(doc.ok()) << doc.status();
  ASSERT_EQ(doc->node_blocks.size(), 2u);
  EXPECT_TRUE(doc->node_blocks[0].parametric);
  EXPECT_EQ(doc->node_blocks[0].uv, (std::vector<Vec2>{Vec2(0.25, 0)}));
  EXPECT_EQ(doc->node_blocks[1].uv, (std::vector<Vec2>{Vec2(0.125, 0.75), Vec2(-1, 2)}));
  EXPECT_EQ(doc->node_blocks[1].xyz[1], Vec3(4, 5, 6));
}

TEST(MshReaderTest, ReadsSurfaceParametrizationsAndDropsCurveOnes) {
  const std::string text = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Parametrizations
1 1
3
2
0 0 0 0
1 0 0 1
7
3 1
0 0 0 0 0 1 0 0 0 1 0
1 0 0 1 0 1 0 0 0 1 0
0 1 0 0 1 1 0 0 0 1 0
0 1 2
$EndParametrizations
$Nodes
0 0 0 0
$EndNodes
$Elements
0 0 0 0
$EndElements
)";
  auto doc = ReadMsh(text, "p.msh");
  ASSERT_TRUE(doc.ok()) << doc.status();
  ASSERT_EQ(doc->surface_parametrizations.size(), 1u);
  const auto& p = doc->surface_parametrizations[0];
  EXPECT_EQ(p.surface_tag, 7);
  EXPECT_EQ(p.uv[2], Vec2(0, 1));
  EXPECT_EQ(p.xyz[1], Vec3(1, 0, 0));
  EXPECT_EQ(p.curvature_max[0], Vec3(1, 0, 0));
  EXPECT_EQ(p.curvature_min[0], Vec3(0, 1, 0));
  ASSERT_EQ(p.triangles.size(), 1u);
  EXPECT_EQ(p.triangles[0], (std::array<int32_t, 3>{0, 1, 2}));
}

TEST(MshReaderTest, SkipsUnknownSectionsAndRecordsTheirNames) {
  const std::string text = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PartitionedEntities
2
0
$EndPartitionedEntities
$Nodes
1 1 1 1
0 3 0 1
1
0 0 0
$EndNodes
$Elements
1 1 1 1
0 3 15 1
1 1
$EndElements
$Periodic
1
1 2 1
0
1
3 4
$EndPeriodic
$NodeData
1
"view with $EndNode inside"
1
0.0
3
0
1
1
1 0.5
$EndNodeData
)";
  auto doc = ReadMsh(text, "skip.msh");
  ASSERT_TRUE(doc.ok()) << doc.status();
  EXPECT_EQ(doc->skipped_sections,
            (std::vector<std::string>{"PartitionedEntities", "Periodic", "NodeData"}));
  ASSERT_EQ(doc->element_blocks.size(), 1u);
  EXPECT_EQ(doc->element_blocks[0].entity_tag, 3);
}

TEST(MshReaderTest, NodesPerElementTable) {
  EXPECT_EQ(MshNodesPerElement(1), 2);
  EXPECT_EQ(MshNodesPerElement(2), 3);
  EXPECT_EQ(MshNodesPerElement(3), 4);
  EXPECT_EQ(MshNodesPerElement(15), 1);
  EXPECT_EQ(MshNodesPerElement(16), 8);
  EXPECT_EQ(MshNodesPerElement(93), 125);
  EXPECT_EQ(MshNodesPerElement(137), 16);
  EXPECT_EQ(MshNodesPerElement(34), 0);  // polygon: variable
  EXPECT_EQ(MshNodesPerElement(0), 0);
  EXPECT_EQ(MshNodesPerElement(-3), 0);
  EXPECT_EQ(MshNodesPerElement(138), 0);
  EXPECT_EQ(MshNodesPerElement(1 << 30), 0);
}

// Every bundled case: both files parse and agree with the counts of case.json.
TEST(MshReaderTest, AllSharedCasesMatchCaseJson) {
  const std::vector<std::string> cases = testing::AllCases();
  ASSERT_FALSE(cases.empty()) << "no cases under " << testing::BundledDataDir();
  for (const std::string& name : cases) {
    SCOPED_TRACE(name);
    SHELLSMOOTH_REQUIRE_CASE(dir, name);
    const std::string json = testing::ReadFileContent(dir / "case.json");
    auto count = [&](const std::vector<std::string>& keys) {
      std::vector<std::string> path = {"counts"};
      path.insert(path.end(), keys.begin(), keys.end());
      auto v = testing::CaseJsonInt(json, path);
      EXPECT_TRUE(v.has_value()) << "case.json lacks counts." << keys.back();
      return static_cast<size_t>(v.value_or(-1));
    };
    auto geometry = ReadMshFile(testing::CaseGeometry(dir));
    ASSERT_TRUE(geometry.ok()) << geometry.status();
    auto mesh = ReadMshFile(testing::CaseMesh(dir));
    ASSERT_TRUE(mesh.ok()) << mesh.status();
    for (const MshDocument* doc : {&*geometry, &*mesh}) {
      EXPECT_EQ(doc->entities.points.size(), count({"points"}));
      EXPECT_EQ(doc->entities.curves.size(), count({"curves"}));
      EXPECT_EQ(doc->entities.surfaces.size(), count({"faces"}));
      EXPECT_TRUE(doc->entities.volumes.empty());
      EXPECT_TRUE(doc->skipped_sections.empty());
      for (const MshNodeBlock& b : doc->node_blocks) EXPECT_FALSE(b.parametric);
    }
    EXPECT_EQ(testing::NodeCount(*geometry), count({"geometry", "nodes"}));
    EXPECT_EQ(testing::ElementCount(*geometry, 2), count({"geometry", "facets"}));
    EXPECT_EQ(testing::ElementCount(*geometry, 1), count({"geometry", "curve_segments"}));
    EXPECT_EQ(testing::NodeCount(*mesh), count({"mesh", "nodes"}));
    EXPECT_EQ(testing::ElementCount(*mesh, 3), count({"mesh", "quads"}));
    EXPECT_EQ(testing::ElementCount(*mesh, 2), count({"mesh", "tris"}));
    EXPECT_EQ(testing::ElementCount(*mesh, 1), count({"mesh", "line_elements"}));
    EXPECT_EQ(testing::ElementCount(*mesh, 15), count({"mesh", "point_elements"}));
    size_t on_points = 0, on_curves = 0, on_surfaces = 0;
    for (const MshNodeBlock& b : mesh->node_blocks) {
      (b.entity_dim == 0 ? on_points : b.entity_dim == 1 ? on_curves : on_surfaces) +=
          b.tags.size();
    }
    EXPECT_EQ(on_points, count({"mesh", "nodes_on_points"}));
    EXPECT_EQ(on_curves, count({"mesh", "nodes_on_curves"}));
    EXPECT_EQ(on_surfaces, count({"mesh", "nodes_on_surfaces"}));
  }
}

TEST(MshReaderTest, BundledSmokeCaseReads) {
  auto mesh = ReadMshFile(testing::CaseMesh(testing::BundledSampleDir()));
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_EQ(testing::NodeCount(*mesh), 131u);
  EXPECT_EQ(testing::ElementCount(*mesh, 3), 95u);
  EXPECT_EQ(testing::ElementCount(*mesh, 2), 26u);
}

TEST(MshReaderTest, MissingFileIsNotFound) {
  auto doc = ReadMshFile("/nonexistent/folder/x.msh");
  EXPECT_EQ(doc.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(doc.status().message()), HasSubstr("/nonexistent/folder/x.msh"));
}

// ---- bad input ---------------------------------------------------------------------------

struct BadCase {
  const char* name;
  std::string text;
  std::vector<std::string> expected;  // substrings of the message (location first)
};

std::string Header() { return "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"; }

std::vector<BadCase> BadCorpus() {
  const std::string h = Header();
  return {
      {"empty", "", {"bad.msh:1:", "empty input"}},
      {"not msh", "solid cube\nfacet normal 0 0 1\n", {"bad.msh:1:", "expected $MeshFormat"}},
      {"version 2.2", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n",
       {"bad.msh:2:", "unsupported MSH version 2.2", "only 4.1"}},
      {"version 4.0", "$MeshFormat\n4 0 8\n$EndMeshFormat\n",
       {"bad.msh:2:", "unsupported MSH version 4"}},
      {"file type", "$MeshFormat\n4.1 2 8\n$EndMeshFormat\n", {"bad.msh:2:", "file type"}},
      {"data size", "$MeshFormat\n4.1 0 4\n$EndMeshFormat\n",
       {"bad.msh:2:", "data size must be 8"}},
      {"missing end of format", "$MeshFormat\n4.1 0 8\n", {"bad.msh:3:", "missing $EndMeshFormat"}},
      {"missing $EndNodes", h + "$Nodes\n1 1 1 1\n0 1 0 1\n1\n0 0 0\n",
       {"bad.msh:9:", "missing $EndNodes", "truncated"}},
      {"truncated nodes", h + "$Nodes\n1 2 1 2\n0 1 0 2\n1\n2\n0.00000 0.00000 0.00000\n1.0 1.0",
       {"bad.msh:", "unexpected end of file while reading node coordinate", "truncated"}},
      {"non-numeric coordinate", h + "$Nodes\n1 1 1 1\n0 1 0 1\n1\n0 abc 0\n$EndNodes\n",
       {"bad.msh:8:", "expected node coordinate", "'abc'"}},
      {"garbage after number", h + "$Nodes\n1 1 1 1\n0 1 0 1\n1\n0 1.5x 0\n$EndNodes\n",
       {"bad.msh:8:", "'1.5x'"}},
      {"nan coordinate", h + "$Nodes\n1 1 1 1\n0 1 0 1\n1\n0 nan 0\n$EndNodes\n",
       {"bad.msh:8:", "node coordinate is not finite", "'nan'"}},
      {"inf coordinate", h + "$Nodes\n1 1 1 1\n0 1 0 1\n1\n0 0\n-inf\n$EndNodes\n",
       {"bad.msh:9:", "not finite", "'-inf'"}},
      {"huge coordinate", h + "$Nodes\n1 1 1 1\n0 1 0 1\n1\n0 0 1e999\n$EndNodes\n",
       {"bad.msh:8:", "out of the range"}},
      {"absurd node count", h + "$Nodes\n1 99999999999999 1 99999999999999\n0 1 0 1\n$EndNodes\n",
       {"bad.msh:5:", "declared count of 99999999999999 nodes", "larger than the rest"}},
      {"absurd block count", h + "$Nodes\n18446744073709551615 1 1 1\n$EndNodes\n",
       {"bad.msh:5:", "node blocks", "larger than the rest"}},
      {"count overflows size_t", h + "$Nodes\n1 18446744073709551616 1 1\n$EndNodes\n",
       {"bad.msh:5:", "out of range"}},
      {"block count exceeds total", h + "$Nodes\n1 1 1 2\n0 1 0 2\n1\n2\n0 0 0\n0 0 0\n$EndNodes\n",
       {"bad.msh:6:", "more nodes than the declared total of 1"}},
      {"total exceeds blocks", h + "$Nodes\n1 2 1 2\n0 1 0 1\n1\n0 0 0\n$EndNodes\n",
       {"bad.msh:8:", "declares 2 nodes but its blocks hold 1"}},
      {"negative node count", h + "$Nodes\n1 -1 1 1\n$EndNodes\n",
       {"bad.msh:5:", "expected number of nodes", "'-1'"}},
      {"zero node tag", h + "$Nodes\n1 1 1 1\n0 1 0 1\n0\n0 0 0\n$EndNodes\n",
       {"bad.msh:7:", "node tag must be a positive integer, found 0"}},
      {"negative entity tag", h + "$Nodes\n1 1 1 1\n0 -4 0 1\n1\n0 0 0\n$EndNodes\n",
       {"bad.msh:6:", "node block entity tag must be positive, found -4"}},
      {"entity dimension", h + "$Nodes\n1 1 1 1\n4 1 0 1\n1\n0 0 0\n$EndNodes\n",
       {"bad.msh:6:", "dimension must be 0..3, found 4"}},
      {"parametric flag", h + "$Nodes\n1 1 1 1\n2 1 7 1\n1\n0 0 0\n$EndNodes\n",
       {"bad.msh:6:", "parametric flag must be 0 or 1, found 7"}},
      {"extra data in section", h + "$Nodes\n1 1 1 1\n0 1 0 1\n1\n0 0 0 5\n$EndNodes\n",
       {"bad.msh:8:", "expected $EndNodes, found '5'"}},
      {"unknown element type", h + "$Elements\n1 1 1 1\n2 1 200 1\n1 1 2 3\n$EndElements\n",
       {"bad.msh:6:", "unknown element type 200"}},
      {"gap in type table", h + "$Elements\n1 1 1 1\n2 1 67 1\n1 1 2 3\n$EndElements\n",
       {"bad.msh:6:", "unknown element type 67"}},
      {"polygon element type", h + "$Elements\n1 1 1 1\n2 1 34 1\n1 1 2 3\n$EndElements\n",
       {"bad.msh:6:", "unknown element type 34"}},
      {"zero element tag", h + "$Elements\n1 1 1 1\n2 1 2 1\n0 1 2 3\n$EndElements\n",
       {"bad.msh:7:", "element tag must be a positive integer, found 0"}},
      {"negative element node", h + "$Elements\n1 1 1 1\n2 1 2 1\n1 1 -2 3\n$EndElements\n",
       {"bad.msh:7:", "element node tag", "'-2'"}},
      {"too few element nodes", h + "$Elements\n1 1 1 1\n2 1 3 1\n1 1 2 3\n$EndElements\n",
       {"bad.msh:8:", "expected element node tag", "'$EndElements'"}},
      {"absurd element total",
       h + "$Elements\n1 123456789012 1 123456789012\n2 1 3 1\n1 1 2 3 4\n$EndElements\n",
       {"bad.msh:5:", "declared count of 123456789012 elements"}},
      {"absurd element block count", h + "$Elements\n1 5 1 5\n2 1 3 5\n1 1 2 3 4\n$EndElements\n",
       {"bad.msh:6:", "declared count of 5 elements in block"}},
      {"entity zero tag", h + "$Entities\n1 0 0 0\n0 0 0 0 0\n$EndEntities\n",
       {"bad.msh:6:", "point entity tag must be positive, found 0"}},
      {"entity zero bounding", h + "$Entities\n0 1 0 0\n1 0 0 0 1 1 1 0 2 1 0\n$EndEntities\n",
       {"bad.msh:6:", "bounding point tag must not be 0"}},
      {"entity absurd physicals",
       h + "$Entities\n1 0 0 0\n1 0 0 0 4000000000\n$EndEntities\n",
       {"bad.msh:6:", "declared count of 4000000000 physical tag"}},
      {"entity duplicate", h + "$Entities\n2 0 0 0\n1 0 0 0 0\n1 1 1 1 0\n$EndEntities\n",
       {"bad.msh:4:", "point 1 more than once"}},
      {"entity volume absurd", h + "$Entities\n0 0 0 77777777777\n$EndEntities\n",
       {"bad.msh:5:", "77777777777 volume entities"}},
      {"unterminated unknown section", h + "$NodeData\n1\n\"x\"\n",
       {"bad.msh:4:", "section $NodeData has no $EndNodeData"}},
      {"stray end", h + "$EndNodes\n", {"bad.msh:4:", "unexpected '$EndNodes'"}},
      {"junk between sections", h + "hello\n", {"bad.msh:4:", "expected a section header"}},
      {"duplicate format", h + h, {"bad.msh:4:", "$MeshFormat appears more than once"}},
      {"no nodes section", h + "$Elements\n0 0 0 0\n$EndElements\n",
       {"bad.msh:7:", "no $Nodes section"}},
      {"no elements section", h + "$Nodes\n0 0 0 0\n$EndNodes\n",
       {"bad.msh:7:", "no $Elements section"}},
      {"physical name unterminated", h + "$PhysicalNames\n1\n2 1 \"abc\n$EndPhysicalNames\n",
       {"bad.msh:6:", "unterminated quoted physical name"}},
      {"param triangle index",
       h + "$Parametrizations\n0 1\n3\n1 1\n0 0 0 0 0 0 0 0 0 0 0\n0 1 0\n$EndParametrizations\n",
       {"bad.msh:9:", "triangle node index 1 is out of range [0, 1) of surface 3"}},
      {"parametric volume nodes", h + "$Nodes\n1 1 1 1\n3 1 1 1\n1\n0 0 0 0 0 0\n$EndNodes\n",
       {"bad.msh:6:", "parametric nodes on volume 1"}},
  };
}

TEST(MshReaderTest, BadInputCorpusNamesLineAndProblem) {
  for (const BadCase& c : BadCorpus()) {
    SCOPED_TRACE(c.name);
    auto doc = ReadMsh(c.text, "bad.msh");
    ASSERT_FALSE(doc.ok()) << c.name << " was accepted";
    EXPECT_EQ(doc.status().code(), absl::StatusCode::kInvalidArgument);
    const std::string message(doc.status().message());
    EXPECT_THAT(message, StartsWith(c.expected.front())) << message;
    for (const std::string& part : c.expected) EXPECT_THAT(message, HasSubstr(part));
  }
}

// A binary file with NaN coordinates, a wrong endianness marker and truncations: messages
// give byte offsets.
TEST(MshReaderTest, BadBinaryInputNamesByteOffset) {
  auto doc = ReadMshFile(testing::CaseMesh(testing::BundledSampleDir()));
  ASSERT_TRUE(doc.ok()) << doc.status();
  auto binary = WriteMshToString(*doc, {.binary = true});
  ASSERT_TRUE(binary.ok()) << binary.status();
  {
    std::string big_endian = *binary;
    const size_t at = big_endian.find("4.1 1 8\n") + 8;
    big_endian[at] = 0;
    big_endian[at + 3] = 1;
    auto r = ReadMsh(big_endian, "b.msh");
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(std::string(r.status().message()),
                StartsWith("b.msh: byte offset " + std::to_string(at) + ": "));
    EXPECT_THAT(std::string(r.status().message()), HasSubstr("big-endian"));
  }
  {
    std::string with_nan = *binary;
    const size_t nodes = with_nan.find("$Nodes\n") + 7;
    // first block: 4 size_t header, 3 int + size_t block header, 1 size_t tag, then x.
    const size_t x = nodes + 32 + 20 + 8;
    const uint64_t nan_bits = 0x7ff8000000000000ull;
    std::memcpy(with_nan.data() + x, &nan_bits, 8);
    auto r = ReadMsh(with_nan, "b.msh");
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(std::string(r.status().message()),
                StartsWith("b.msh: byte offset " + std::to_string(x) + ": "));
    EXPECT_THAT(std::string(r.status().message()), HasSubstr("node coordinate is not finite"));
  }
  {
    std::string absurd = *binary;
    const size_t nodes = absurd.find("$Nodes\n") + 7;
    const uint64_t huge = 1ull << 60;
    std::memcpy(absurd.data() + nodes + 8, &huge, 8);
    auto r = ReadMsh(absurd, "b.msh");
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(std::string(r.status().message()),
                StartsWith("b.msh: byte offset " + std::to_string(nodes + 8) + ": "));
    EXPECT_THAT(std::string(r.status().message()), HasSubstr("larger than the rest"));
  }
}

// Every prefix (200 evenly spaced lengths) of the smoke mesh, ASCII and binary, and of the
// small example: a status, never a crash; the message names the source.
TEST(MshReaderTest, TruncationsReturnStatus) {
  auto doc = ReadMshFile(testing::CaseMesh(testing::BundledSampleDir()));
  ASSERT_TRUE(doc.ok()) << doc.status();
  auto binary = WriteMshToString(*doc, {.binary = true});
  ASSERT_TRUE(binary.ok());
  const std::string ascii = testing::ReadFileContent(testing::CaseMesh(testing::BundledSampleDir()));
  const std::string& binary_file = *binary;
  for (const std::string* file : {&ascii, &binary_file}) {
    int failures = 0;
    for (int i = 0; i < 200; ++i) {
      const size_t length = file->size() * static_cast<size_t>(i) / 200;
      auto r = ReadMsh(std::string_view(*file).substr(0, length), "cut.msh");
      ASSERT_FALSE(r.ok()) << "prefix of length " << length << " accepted";
      EXPECT_THAT(std::string(r.status().message()), StartsWith("cut.msh:"));
      ++failures;
    }
    EXPECT_EQ(failures, 200);
  }
  const std::string small = kSmall;
  for (size_t length = 0; length + 1 < small.size(); ++length) {
    auto r = ReadMsh(std::string_view(small).substr(0, length), "cut.msh");
    // Every cut is an error except those right after "$EndElements" (a complete file without
    // the trailing $Comments section).
    if (r.ok()) {
      std::string_view cut = std::string_view(small).substr(0, length);
      while (!cut.empty() && cut.back() == '\n') cut.remove_suffix(1);
      EXPECT_TRUE(cut.size() >= 12 && cut.substr(cut.size() - 12) == "$EndElements") << length;
    } else {
      EXPECT_THAT(std::string(r.status().message()), StartsWith("cut.msh:"));
    }
  }
}

}  // namespace
}  // namespace shellsmooth

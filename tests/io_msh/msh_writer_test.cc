// WriteMsh: round trips read -> write -> read (ASCII and binary) on every bundled case and on
// documents using every modelled feature, atomic file replacement, validation errors.
#include "core/io/msh_writer.h"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/io/msh_reader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/test_data.h"
#include "tests/io_msh/msh_test_util.h"

namespace shellsmooth {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// A document with every feature: physical names, a volume, physical tags, signed bounding
// entities, parametric nodes on a curve and a surface, several element types, a surface
// parametrisation, sparse unordered tags, awkward doubles.
MshDocument FeatureDocument() {
  MshDocument doc;
  doc.physical_names = {{2, 7, "outer skin"}, {3, 1, "solid"}};
  doc.entities.points = {{1, Vec3(0, 0, 0), {}}, {2, Vec3(1.0 / 3.0, -0.0, 1e-300), {4}}};
  doc.entities.curves = {{5, {Vec3(0, 0, 0), Vec3(1, 0.1, 0)}, {}, {1, -2}},
                         {6, {Vec3(0, 0, 0), Vec3(1, 0, 0)}, {3, -3}, {2, -2}}};
  doc.entities.surfaces = {{9, {Vec3(-1, -2, -3), Vec3(4, 5, 6)}, {7}, {5, -6, 6}}};
  doc.entities.volumes = {{1, {Vec3(-1, -1, -1), Vec3(1, 1, 1)}, {1}, {9, -9}}};
  doc.entities.BuildIndex();
  MshNodeBlock p0{0, 1, false, {1}, {Vec3(0, 0, 0)}, {}};
  MshNodeBlock c5{1, 5, true, {10, 4}, {Vec3(0.1, 0.2, 0.3), Vec3(0.5, 0, 0)},
                  {Vec2(0.25, 0), Vec2(1e-17, 0)}};
  MshNodeBlock s9{2, 9, true, {7, 1000000000000}, {Vec3(1.0 / 7, 2, 3), Vec3(-4, 5e10, 6)},
                  {Vec2(0.5, 0.75), Vec2(-1.0 / 3.0, 123456.789)}};
  MshNodeBlock v1{3, 1, false, {3}, {Vec3(0.3, 0.3, 0.3)}, {}};
  doc.node_blocks = {p0, c5, s9, v1};
  doc.element_blocks = {
      {0, 1, 15, 1, {3}, {1}},
      {1, 5, 1, 2, {11, 12}, {1, 10, 10, 4}},
      {2, 9, 3, 4, {20}, {1, 10, 7, 1000000000000}},
      {2, 9, 9, 6, {21}, {1, 10, 7, 4, 3, 1}},
      {3, 1, 4, 4, {99}, {1, 10, 7, 3}},
  };
  MshSurfaceParametrization param;
  param.surface_tag = 9;
  param.xyz = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  param.uv = {Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)};
  param.curvature_max = {Vec3(1, 0, 0), Vec3(1, 0, 0), Vec3(0.6, 0.8, 0)};
  param.curvature_min = {Vec3(0, 1, 0), Vec3(0, 1, 0), Vec3(-0.8, 0.6, 0)};
  param.triangles = {{0, 1, 2}};
  doc.surface_parametrizations = {param};
  return doc;
}

TEST(MshWriterTest, FeatureDocumentRoundTripsAsciiAndBinary) {
  const MshDocument doc = FeatureDocument();
  for (bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "binary" : "ascii");
    auto image = WriteMshToString(doc, {.binary = binary});
    ASSERT_TRUE(image.ok()) << image.status();
    EXPECT_THAT(*image, StartsWith(binary ? "$MeshFormat\n4.1 1 8\n" : "$MeshFormat\n4.1 0 8\n"));
    auto back = ReadMsh(*image, "feature.msh");
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_EQ(back->binary, binary);
    testing::ExpectSameDocument(doc, *back);
    // Writing what was read gives the same bytes.
    auto again = WriteMshToString(*back, {.binary = binary});
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(*again, *image);
  }
}

TEST(MshWriterTest, AsciiLayout) {
  auto image = WriteMshToString(FeatureDocument());
  ASSERT_TRUE(image.ok()) << image.status();
  // Header with recomputed counts and min / max tags, shortest round-trip numbers.
  EXPECT_THAT(*image, HasSubstr("$Nodes\n4 6 1 1000000000000\n"));
  EXPECT_THAT(*image, HasSubstr("$Elements\n5 6 3 99\n"));
  EXPECT_THAT(*image, HasSubstr("$PhysicalNames\n2\n2 7 \"outer skin\"\n3 1 \"solid\"\n"));
  EXPECT_THAT(*image, HasSubstr("\n2 0.3333333333333333 -0 1e-300 1 4\n"));
  EXPECT_THAT(*image, HasSubstr("\n9 -1 -2 -3 4 5 6 1 7 3 5 -6 6\n"));
  EXPECT_THAT(*image, HasSubstr("\n1 5 1 2\n10\n4\n0.1 0.2 0.3 0.25\n0.5 0 0 1e-17\n"));
  EXPECT_THAT(*image, HasSubstr("$Parametrizations\n0 1\n9\n3 1\n"));
  EXPECT_THAT(*image, HasSubstr("\n0 1 2\n$EndParametrizations\n"));
}

TEST(MshWriterTest, StreamWriterMatchesString) {
  const MshDocument doc = FeatureDocument();
  std::ostringstream out;
  ASSERT_TRUE(WriteMsh(doc, out).ok());
  EXPECT_EQ(out.str(), *WriteMshToString(doc));
}

TEST(MshWriterTest, AllSharedCasesRoundTrip) {
  const std::vector<std::string> cases = testing::AllCases();
  ASSERT_FALSE(cases.empty()) << "no cases under " << testing::BundledDataDir();
  for (const std::string& name : cases) {
    const std::filesystem::path dir = testing::CaseDir(name);
    for (const std::filesystem::path& file : {testing::CaseGeometry(dir), testing::CaseMesh(dir)}) {
      SCOPED_TRACE(file.string());
      auto doc = ReadMshFile(file);
      ASSERT_TRUE(doc.ok()) << doc.status();
      for (bool binary : {false, true}) {
        auto image = WriteMshToString(*doc, {.binary = binary});
        ASSERT_TRUE(image.ok()) << image.status();
        auto back = ReadMsh(*image, "rewritten");
        ASSERT_TRUE(back.ok()) << back.status();
        testing::ExpectSameDocument(*doc, *back);
      }
    }
  }
}

TEST(MshWriterTest, WriteFileReplacesAtomically) {
  const std::filesystem::path dir = testing::ScratchDir("write_file");
  const std::filesystem::path path = dir / "out.msh";
  const MshDocument doc = FeatureDocument();
  ASSERT_TRUE(WriteMshFile(doc, path).ok());
  auto back = ReadMshFile(path);
  ASSERT_TRUE(back.ok()) << back.status();
  testing::ExpectSameDocument(doc, *back);

  // Overwrite with binary: replaced, no temporary left behind.
  ASSERT_TRUE(WriteMshFile(doc, path, {.binary = true}).ok());
  back = ReadMshFile(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->binary);
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename(), "out.msh");
    ++files;
  }
  EXPECT_EQ(files, 1u);

  // An invalid document leaves the existing file untouched.
  const std::string before = testing::ReadFileContent(path);
  MshDocument bad = doc;
  bad.node_blocks[1].xyz.pop_back();
  const absl::Status status = WriteMshFile(bad, path);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(testing::ReadFileContent(path), before);

  // A folder that does not exist: an error naming the path, nothing created.
  const absl::Status missing = WriteMshFile(doc, dir / "no_such_dir" / "x.msh");
  EXPECT_EQ(missing.code(), absl::StatusCode::kPermissionDenied);
  EXPECT_THAT(std::string(missing.message()), HasSubstr("no_such_dir"));
  EXPECT_FALSE(std::filesystem::exists(dir / "no_such_dir"));
}

TEST(MshWriterTest, RejectsInconsistentDocuments) {
  struct Bad {
    const char* name;
    void (*mutate)(MshDocument&);
    const char* expected;
  };
  const std::vector<Bad> cases = {
      {"xyz size", [](MshDocument& d) { d.node_blocks[0].xyz.clear(); },
       "node block 0 (entity dim 0, tag 1): 1 tags but 0 coordinates"},
      {"uv size", [](MshDocument& d) { d.node_blocks[2].uv.pop_back(); },
       "node block 2 (entity dim 2, tag 9): 2 tags but 1 parametric coordinates"},
      {"nan", [](MshDocument& d) { d.node_blocks[3].xyz[0].y() = std::nan(""); },
       "node 3 has non-finite xyz"},
      {"node tag", [](MshDocument& d) { d.node_blocks[1].tags[0] = 0; }, "node tag 0"},
      {"npe", [](MshDocument& d) { d.element_blocks[2].nodes_per_element = 3; },
       "element block 2 (entity dim 2, tag 9, type 3): nodes_per_element 3 but the type has 4"},
      {"connectivity size", [](MshDocument& d) { d.element_blocks[1].node_tags.pop_back(); },
       "2 elements but 3 node tags"},
      {"unknown type", [](MshDocument& d) { d.element_blocks[0].element_type = 500; },
       "unknown element type"},
      {"element node 0", [](MshDocument& d) { d.element_blocks[4].node_tags[2] = -5; },
       "element node tag -5"},
      {"entity tag", [](MshDocument& d) { d.entities.curves[1].tag = 0; },
       "curve entity 0: entity tag must be positive"},
      {"bounding 0", [](MshDocument& d) { d.entities.surfaces[0].bounding_curves[1] = 0; },
       "surface entity 9: bounding entity tag 0"},
      {"quote in name", [](MshDocument& d) { d.physical_names[0].name = "a\"b"; },
       "name contains a quote"},
      {"param index", [](MshDocument& d) { d.surface_parametrizations[0].triangles[0][1] = 3; },
       "parametrization of surface 9: triangle node index 3 out of range"},
      {"param curvature",
       [](MshDocument& d) { d.surface_parametrizations[0].curvature_min.pop_back(); },
       "curvature_min and xyz sizes differ"},
  };
  for (const Bad& c : cases) {
    SCOPED_TRACE(c.name);
    MshDocument doc = FeatureDocument();
    c.mutate(doc);
    auto image = WriteMshToString(doc);
    ASSERT_FALSE(image.ok());
    EXPECT_EQ(image.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(image.status().message()), StartsWith("cannot write MSH: "));
    EXPECT_THAT(std::string(image.status().message()), HasSubstr(c.expected));
  }
}

TEST(MshWriterTest, EmptyDocumentIsAValidFile) {
  MshDocument doc;
  auto image = WriteMshToString(doc);
  ASSERT_TRUE(image.ok());
  EXPECT_EQ(*image,
            "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n0 0 0 0\n$EndNodes\n"
            "$Elements\n0 0 0 0\n$EndElements\n");
  auto back = ReadMsh(*image, "empty.msh");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->node_blocks.empty());
}

}  // namespace
}  // namespace shellsmooth

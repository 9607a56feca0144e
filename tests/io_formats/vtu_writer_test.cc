#include "core/io/vtu_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

#include <sys/wait.h>

#include "tests/common/test_data.h"
#include "tests/io_formats/test_meshes.h"

namespace shellsmooth {
namespace {

using ::testing::HasSubstr;

// Minimal reader of the files WriteVtu produces (independent of the writer's code): finds a
// DataArray by name and decodes it (ascii or raw appended, UInt64 headers, little-endian).
class VtuFile {
 public:
  explicit VtuFile(std::string text) : text_(std::move(text)) {
    const size_t appended = text_.find("<AppendedData encoding=\"raw\">");
    if (appended != std::string::npos) base_ = text_.find('_', appended) + 1;
  }

  int64_t Attribute(std::string_view element, std::string_view name) const {
    const size_t at = text_.find(std::string("<") + std::string(element));
    EXPECT_NE(at, std::string::npos) << element;
    return std::stoll(AttributeOf(text_.substr(at, text_.find('>', at) - at), name));
  }

  // Values of DataArray `name` as doubles; `type` receives its VTK type.
  std::vector<double> Array(const std::string& name, std::string* type = nullptr,
                            int* components = nullptr) const {
    const size_t at = text_.find("Name=\"" + name + "\"");
    if (at == std::string::npos) {
      ADD_FAILURE() << "no DataArray " << name;
      return {};
    }
    const size_t open = text_.rfind("<DataArray", at);
    const size_t close = text_.find('>', at);
    const std::string tag = text_.substr(open, close - open);
    const std::string array_type = AttributeOf(tag, "type");
    if (type != nullptr) *type = array_type;
    if (components != nullptr) {
      const std::string c = AttributeOf(tag, "NumberOfComponents");
      *components = c.empty() ? 1 : std::stoi(c);
    }
    std::vector<double> values;
    if (AttributeOf(tag, "format") == "ascii") {
      const size_t end = text_.find("</DataArray>", close);
      std::istringstream in(text_.substr(close + 1, end - close - 1));
      double v;
      while (in >> v) values.push_back(v);
      EXPECT_TRUE(in.eof()) << name;
      return values;
    }
    EXPECT_EQ(AttributeOf(tag, "format"), "appended") << name;
    EXPECT_NE(base_, 0u);
    size_t pos = base_ + std::stoull(AttributeOf(tag, "offset"));
    uint64_t bytes = 0;
    std::memcpy(&bytes, text_.data() + pos, 8);
    pos += 8;
    const size_t size = array_type == "Float64" || array_type == "Int64" ? 8
                        : array_type == "Int32"                          ? 4
                                                                         : 1;
    EXPECT_EQ(bytes % size, 0u);
    for (uint64_t k = 0; k < bytes / size; ++k, pos += size) {
      if (array_type == "Float64") {
        double v;
        std::memcpy(&v, text_.data() + pos, 8);
        values.push_back(v);
      } else if (array_type == "Int64") {
        int64_t v;
        std::memcpy(&v, text_.data() + pos, 8);
        values.push_back(static_cast<double>(v));
      } else if (array_type == "Int32") {
        int32_t v;
        std::memcpy(&v, text_.data() + pos, 4);
        values.push_back(v);
      } else {
        values.push_back(static_cast<unsigned char>(text_[pos]));
      }
    }
    return values;
  }

 private:
  static std::string AttributeOf(const std::string& tag, std::string_view name) {
    std::string key(" ");
    key.append(name);
    key.append("=\"");
    const size_t at = tag.find(key);
    if (at == std::string::npos) return "";
    const size_t start = at + key.size();
    return tag.substr(start, tag.find('"', start) - start);
  }

  std::string text_;
  size_t base_ = 0;
};

std::vector<VtuCellArray> QualityArrays(const ShellMesh& mesh) {
  VtuCellArray distortion{"distortion", {}};
  VtuCellArray taper{"taper <nx> & \"q\"", {}};
  for (int e = 0; e < mesh.NumElements(); ++e) {
    distortion.values.push_back(1.0 / (e + 3.0));
    taper.values.push_back(-0.1 * e + 1e-300);
  }
  return {distortion, taper};
}

// Moderate coordinates (VTK's ASCII parser reads through iostreams).
ShellMesh VtuZoo() {
  ShellMesh mesh = testing::ZooMesh();
  mesh.xyz[3] = Vec3(-1.25, 6.5, -0.0);
  mesh.xyz[4] = Vec3(4.9e-3, -17.5, 2.5);
  mesh.xyz[5].z() = 1e5;
  return mesh;
}

void ExpectContent(const ShellMesh& mesh, const std::vector<VtuCellArray>& arrays,
                   const VtuFile& file) {
  EXPECT_EQ(file.Attribute("Piece", "NumberOfPoints"), mesh.NumNodes());
  EXPECT_EQ(file.Attribute("Piece", "NumberOfCells"), mesh.NumElements());
  std::string type;
  int components = 0;
  const std::vector<double> points = file.Array("Points", &type, &components);
  EXPECT_EQ(type, "Float64");
  EXPECT_EQ(components, 3);
  ASSERT_EQ(points.size(), 3u * mesh.NumNodes());
  for (int i = 0; i < mesh.NumNodes(); ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(points[3 * i + k], mesh.xyz[i][k]);
  }
  const std::vector<double> connectivity = file.Array("connectivity");
  const std::vector<double> offsets = file.Array("offsets");
  const std::vector<double> types = file.Array("types", &type);
  EXPECT_EQ(type, "UInt8");
  ASSERT_EQ(offsets.size(), static_cast<size_t>(mesh.NumElements()));
  ASSERT_EQ(types.size(), static_cast<size_t>(mesh.NumElements()));
  size_t at = 0;
  for (int e = 0; e < mesh.NumElements(); ++e) {
    EXPECT_EQ(types[e], mesh.IsQuad(e) ? 9 : 5);
    for (int c = 0; c < mesh.NumCorners(e); ++c) {
      ASSERT_LT(at, connectivity.size());
      EXPECT_EQ(connectivity[at++], mesh.element_nodes[e][c]);
    }
    EXPECT_EQ(offsets[e], static_cast<double>(at));
  }
  EXPECT_EQ(at, connectivity.size());
  const std::vector<double> faces = file.Array("face_tag", &type);
  EXPECT_EQ(type, "Int32");
  const std::vector<double> element_tags = file.Array("element_tag", &type);
  EXPECT_EQ(type, "Int64");
  for (int e = 0; e < mesh.NumElements(); ++e) {
    EXPECT_EQ(faces[e], mesh.element_face[e]);
    EXPECT_EQ(element_tags[e], static_cast<double>(mesh.element_tags[e]));
  }
  const std::vector<double> node_tags = file.Array("node_tag");
  const std::vector<double> dims = file.Array("classification_dim");
  const std::vector<double> entity_tags = file.Array("classification_tag");
  for (int i = 0; i < mesh.NumNodes(); ++i) {
    EXPECT_EQ(node_tags[i], static_cast<double>(mesh.node_tags[i]));
    EXPECT_EQ(dims[i], static_cast<int>(mesh.classification[i].dim));
    EXPECT_EQ(entity_tags[i], mesh.classification[i].tag);
  }
  for (const VtuCellArray& array : arrays) {
    // The name is XML-escaped in the attribute.
    std::string escaped;
    for (char c : array.name) {
      escaped += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : c == '"' ? "&quot;"
                                                                                     : std::string(1, c);
    }
    EXPECT_EQ(file.Array(escaped, &type), array.values) << array.name;
    EXPECT_EQ(type, "Float64");
  }
}

class VtuEncodingTest : public ::testing::TestWithParam<VtuEncoding> {};

TEST_P(VtuEncodingTest, WritesEveryArrayExactly) {
  const ShellMesh mesh = VtuZoo();
  const std::vector<VtuCellArray> arrays = QualityArrays(mesh);
  std::ostringstream out;
  ASSERT_TRUE(WriteVtu(mesh, arrays, out, GetParam()).ok());
  const std::string text = out.str();
  EXPECT_THAT(text, HasSubstr("header_type=\"UInt64\""));
  EXPECT_THAT(text, HasSubstr("byte_order=\"LittleEndian\""));
  ExpectContent(mesh, arrays, VtuFile(text));
}

INSTANTIATE_TEST_SUITE_P(Encodings, VtuEncodingTest,
                         ::testing::Values(VtuEncoding::kAscii, VtuEncoding::kBinaryAppended));

TEST(VtuWriterTest, RejectsBadArrays) {
  const ShellMesh mesh = VtuZoo();
  struct Case {
    std::vector<VtuCellArray> arrays;
    VtuEncoding encoding;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {{{"q", {1, 2, 3}}}, VtuEncoding::kAscii, "cell array 'q' has 3 values for 4 elements"},
      {{{"q", {1, 2, 3, 4}}, {"q", {1, 2, 3, 4}}}, VtuEncoding::kBinaryAppended,
       "'q' is used twice"},
      {{{"face_tag", {1, 2, 3, 4}}}, VtuEncoding::kAscii, "reserved"},
      {{{"", {1, 2, 3, 4}}}, VtuEncoding::kAscii, "empty name"},
      {{{"a\nb", {1, 2, 3, 4}}}, VtuEncoding::kAscii, "non-printable"},
      {{{"q", {1, std::nan(""), 3, 4}}}, VtuEncoding::kAscii,
       "'q' is not finite at element 3 (index 1)"},
  };
  for (const Case& c : cases) {
    std::ostringstream out;
    absl::Status status = WriteVtu(mesh, c.arrays, out, c.encoding);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << c.needle;
    EXPECT_THAT(status.message(), HasSubstr(c.needle));
    EXPECT_TRUE(out.str().empty());
  }
  // Binary keeps non-finite values (VTK reads them there).
  std::vector<VtuCellArray> arrays = {
      {"q", {1, std::numeric_limits<double>::infinity(), std::nan(""), 4}}};
  std::ostringstream out;
  ASSERT_TRUE(WriteVtu(mesh, arrays, out, VtuEncoding::kBinaryAppended).ok());
  const std::vector<double> values = VtuFile(out.str()).Array("q");
  ASSERT_EQ(values.size(), 4u);
  EXPECT_TRUE(std::isinf(values[1]));
  EXPECT_TRUE(std::isnan(values[2]));
}

TEST(VtuWriterTest, RejectsInconsistentMesh) {
  ShellMesh mesh = VtuZoo();
  mesh.element_nodes[1][2] = 7;
  std::ostringstream out;
  absl::Status status = WriteVtu(mesh, {}, out, VtuEncoding::kAscii);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("element 3 corner 3 references node index 7"));
  mesh = VtuZoo();
  mesh.classification.pop_back();
  status = WriteVtu(mesh, {}, out, VtuEncoding::kAscii);
  EXPECT_THAT(status.message(), HasSubstr("7 nodes but 7 node tags and 6 classifications"));
  mesh = VtuZoo();
  mesh.xyz[0].x() = std::numeric_limits<double>::infinity();
  status = WriteVtu(mesh, {}, out, VtuEncoding::kBinaryAppended);
  EXPECT_THAT(status.message(), HasSubstr("node 5 (index 0) has a non-finite coordinate"));
  EXPECT_TRUE(out.str().empty());
}

std::filesystem::path TempDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(SHELLSMOOTH_BINARY_DIR) / "io_formats_test_tmp" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(VtuWriterTest, FileWriteIsAtomic) {
  const std::filesystem::path dir = TempDir("vtu_atomic");
  const ShellMesh mesh = VtuZoo();
  const std::vector<VtuCellArray> arrays = QualityArrays(mesh);
  const std::filesystem::path path = dir / "zoo.vtu";
  ASSERT_TRUE(WriteVtu(mesh, arrays, path, VtuEncoding::kBinaryAppended).ok());
  ExpectContent(mesh, arrays, VtuFile(testing::ReadFileContent(path)));
  const std::vector<VtuCellArray> bad = {{"q", {1.0}}};
  EXPECT_FALSE(WriteVtu(mesh, bad, path, VtuEncoding::kAscii).ok());
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
  EXPECT_EQ(WriteVtu(mesh, arrays, dir / "missing" / "x.vtu", VtuEncoding::kAscii).code(),
            absl::StatusCode::kPermissionDenied);
}

// Output of check_vtu.py (VTK's vtkXMLUnstructuredGridReader), or empty when VTK is missing.
std::vector<std::string> RunVtk(const std::filesystem::path& file, bool* have_vtk) {
  const std::string command = "/usr/bin/python3 " +
                              (testing::IoFormatsDir() / "check_vtu.py").string() + " " +
                              file.string() + " face_tag distortion node_tag 2>&1";
  std::vector<std::string> lines;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    *have_vtk = false;
    return lines;
  }
  std::string current;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) current.append(buffer, n);
  const int status = pclose(pipe);
  *have_vtk = WIFEXITED(status) && WEXITSTATUS(status) != 2 && WEXITSTATUS(status) != 127;
  EXPECT_TRUE(!*have_vtk || WEXITSTATUS(status) == 0) << current;
  std::istringstream in(current);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

TEST_P(VtuEncodingTest, VtkReadsTheFile) {
  const std::filesystem::path dir = TempDir(GetParam() == VtuEncoding::kAscii ? "vtk_a" : "vtk_b");
  const ShellMesh mesh = VtuZoo();
  const std::vector<VtuCellArray> arrays = QualityArrays(mesh);
  const std::filesystem::path path = dir / "zoo.vtu";
  ASSERT_TRUE(WriteVtu(mesh, arrays, path, GetParam()).ok());
  bool have_vtk = false;
  const std::vector<std::string> lines = RunVtk(path, &have_vtk);
  if (!have_vtk) GTEST_SKIP() << "python3-vtk9 not installed (apt-get install python3-vtk9)";
  std::map<std::string, std::vector<std::string>> arrays_read;
  std::vector<std::vector<double>> points;
  std::vector<std::vector<int64_t>> cells;
  int64_t num_points = -1, num_cells = -1;
  for (const std::string& line : lines) {
    std::istringstream in(line);
    std::string kind;
    in >> kind;
    if (kind == "points") in >> num_points;
    if (kind == "cells") in >> num_cells;
    if (kind == "p") {
      std::vector<double> p(3);
      in >> p[0] >> p[1] >> p[2];
      points.push_back(p);
    }
    if (kind == "c") {
      std::vector<int64_t> c;
      int64_t v;
      while (in >> v) c.push_back(v);
      cells.push_back(c);
    }
    if (kind == "cell_array" || kind == "point_array") {
      std::string name, value;
      in >> name;
      while (in >> value) arrays_read[name].push_back(value);
    }
  }
  ASSERT_EQ(num_points, mesh.NumNodes());
  ASSERT_EQ(num_cells, mesh.NumElements());
  ASSERT_EQ(points.size(), static_cast<size_t>(mesh.NumNodes()));
  for (int i = 0; i < mesh.NumNodes(); ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(points[i][k], mesh.xyz[i][k]) << i << " " << k;
  }
  ASSERT_EQ(cells.size(), static_cast<size_t>(mesh.NumElements()));
  for (int e = 0; e < mesh.NumElements(); ++e) {
    std::vector<int64_t> expected = {mesh.IsQuad(e) ? kVtkQuad : kVtkTriangle};
    for (int c = 0; c < mesh.NumCorners(e); ++c) expected.push_back(mesh.element_nodes[e][c]);
    EXPECT_EQ(cells[e], expected);
  }
  ASSERT_EQ(arrays_read["distortion"].size(), arrays[0].values.size());
  for (size_t e = 0; e < arrays[0].values.size(); ++e) {
    EXPECT_EQ(std::stod(arrays_read["distortion"][e]), arrays[0].values[e]);
    EXPECT_EQ(std::stoll(arrays_read["face_tag"][e]), mesh.element_face[e]);
  }
  ASSERT_EQ(arrays_read["node_tag"].size(), static_cast<size_t>(mesh.NumNodes()));
  for (int i = 0; i < mesh.NumNodes(); ++i) {
    EXPECT_EQ(std::stoll(arrays_read["node_tag"][i]), mesh.node_tags[i]);
  }
}

// Real case: the bundled smoke case written in both encodings, read by VTK.
TEST(VtuWriterRealCaseTest, BundledCaseReadsBackInVtk) {
  const ShellMesh mesh = testing::ShellMeshFromMsh(testing::CaseMesh(testing::BundledSampleDir()));
  std::vector<VtuCellArray> arrays = {{"distortion", std::vector<double>(mesh.NumElements())}};
  for (int e = 0; e < mesh.NumElements(); ++e) arrays[0].values[e] = 0.5 + 1e-3 * e;
  const std::filesystem::path dir = TempDir("vtk_real");
  for (VtuEncoding encoding : {VtuEncoding::kAscii, VtuEncoding::kBinaryAppended}) {
    const std::filesystem::path path = dir / "smoke.vtu";
    ASSERT_TRUE(WriteVtu(mesh, arrays, path, encoding).ok());
    ExpectContent(mesh, arrays, VtuFile(testing::ReadFileContent(path)));
    bool have_vtk = false;
    const std::vector<std::string> lines = RunVtk(path, &have_vtk);
    if (!have_vtk) GTEST_SKIP() << "python3-vtk9 not installed";
    ASSERT_GE(lines.size(), 2u);
    EXPECT_EQ(lines[0], "points " + std::to_string(mesh.NumNodes()));
    EXPECT_EQ(lines[1], "cells " + std::to_string(mesh.NumElements()));
  }
}

// The largest bundled case in both encodings: content checked, sizes and times reported.
TEST(VtuWriterRealCaseTest, LargestCase) {
  SHELLSMOOTH_REQUIRE_CASE(case_dir, "casting_ribs_large");
  const ShellMesh mesh = testing::ShellMeshFromMsh(testing::CaseMesh(case_dir));
  std::vector<VtuCellArray> arrays(3);
  for (int m = 0; m < 3; ++m) {
    arrays[m].name = "metric_" + std::to_string(m);
    for (int e = 0; e < mesh.NumElements(); ++e) arrays[m].values.push_back(std::sin(e + m));
  }
  const std::filesystem::path dir = TempDir("vtu_largest");
  for (VtuEncoding encoding : {VtuEncoding::kAscii, VtuEncoding::kBinaryAppended}) {
    const std::filesystem::path path = dir / "casting.vtu";
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(WriteVtu(mesh, arrays, path, encoding).ok());
    const auto t1 = std::chrono::steady_clock::now();
    std::printf("[ vtu ] casting_ribs_large %-6s nodes %d elems %d, 3 metrics: %.2f MB in %.1f ms\n",
                encoding == VtuEncoding::kAscii ? "ascii" : "binary", mesh.NumNodes(),
                mesh.NumElements(), static_cast<double>(std::filesystem::file_size(path)) / 1e6,
                std::chrono::duration<double, std::milli>(t1 - t0).count());
    ExpectContent(mesh, arrays, VtuFile(testing::ReadFileContent(path)));
  }
}

}  // namespace
}  // namespace shellsmooth

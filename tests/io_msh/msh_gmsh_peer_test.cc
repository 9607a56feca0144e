// gmsh (python3-gmsh, /usr/bin/python3) as the peer: gmsh reads what our writer wrote (ASCII
// and binary) and sees the same entities, nodes, elements and classification; our binary read
// of a file gmsh wrote in binary equals our ASCII read; parametric nodes and
// $Parametrizations written by gmsh parse with uv filled. Skips when python3 / gmsh is missing.
#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/io/msh_reader.h"
#include "core/io/msh_writer.h"
#include "gtest/gtest.h"
#include "tests/common/test_data.h"
#include "tests/io_msh/msh_test_util.h"

namespace shellsmooth {
namespace {

#define SHELLSMOOTH_REQUIRE_GMSH_PEER()                                                   \
  if (!testing::GmshPeerAvailable()) {                                                    \
    GTEST_SKIP() << "/usr/bin/python3 with the gmsh module (python3-gmsh) not available"; \
  }

std::string G(double x) { return absl::StrFormat("%.17g", x); }

// The canonical text of gmsh_peer.py `dump`, computed from our document.
std::string CanonicalDump(const MshDocument& doc) {
  std::ostringstream out;
  using Key = std::pair<int, int>;
  std::map<Key, std::string> entities;
  auto phys = [](const std::vector<int>& tags) {
    std::set<int> sorted(tags.begin(), tags.end());
    std::string s;
    for (int t : sorted) absl::StrAppend(&s, s.empty() ? "" : " ", t);
    return s;
  };
  // gmsh's getBoundary lists a seam (a curve bounding a face twice, with both signs) once,
  // with the sign of its first occurrence.
  auto join = [](const std::vector<int>& tags) {
    std::string s;
    for (size_t i = 0; i < tags.size(); ++i) {
      if (std::find(tags.begin(), tags.begin() + static_cast<std::ptrdiff_t>(i), -tags[i]) !=
          tags.begin() + static_cast<std::ptrdiff_t>(i)) {
        continue;
      }
      absl::StrAppend(&s, s.empty() ? "" : " ", tags[i]);
    }
    return s;
  };
  for (const auto& p : doc.entities.points) {
    entities[{0, p.tag}] = absl::StrCat("phys ", phys(p.physical_tags), " bound ");
  }
  for (const auto& c : doc.entities.curves) {
    std::set<int> ends;
    for (int t : c.bounding_points) ends.insert(std::abs(t));
    entities[{1, c.tag}] = absl::StrCat("phys ", phys(c.physical_tags), " bound ",
                                        join(std::vector<int>(ends.begin(), ends.end())));
  }
  for (const auto& s : doc.entities.surfaces) {
    entities[{2, s.tag}] =
        absl::StrCat("phys ", phys(s.physical_tags), " bound ", join(s.bounding_curves));
  }
  for (const auto& v : doc.entities.volumes) {
    entities[{3, v.tag}] =
        absl::StrCat("phys ", phys(v.physical_tags), " bound ", join(v.bounding_surfaces));
  }
  for (const auto& [key, text] : entities) {
    out << "entity " << key.first << " " << key.second << " " << text << "\n";
  }
  for (const auto& [key, unused] : entities) {
    std::vector<std::string> lines;
    for (const MshNodeBlock& b : doc.node_blocks) {
      if (b.entity_dim != key.first || b.entity_tag != key.second) continue;
      for (size_t i = 0; i < b.tags.size(); ++i) {
        std::string line = absl::StrCat("n ", b.tags[i], " ", G(b.xyz[i].x()), " ",
                                        G(b.xyz[i].y()), " ", G(b.xyz[i].z()));
        if (b.parametric) {
          for (int k = 0; k < b.entity_dim; ++k) absl::StrAppend(&line, " ", G(b.uv[i][k]));
        }
        lines.push_back(line);
      }
    }
    if (lines.empty()) continue;
    out << "nodes " << key.first << " " << key.second << " " << lines.size() << "\n";
    for (const std::string& line : lines) out << line << "\n";
  }
  for (const auto& [key, unused] : entities) {
    std::map<int, std::vector<std::string>> by_type;
    for (const MshElementBlock& b : doc.element_blocks) {
      if (b.entity_dim != key.first || b.entity_tag != key.second) continue;
      const size_t npe = static_cast<size_t>(b.nodes_per_element);
      for (size_t i = 0; i < b.tags.size(); ++i) {
        std::string line = absl::StrCat("e ", b.tags[i]);
        for (size_t k = 0; k < npe; ++k) absl::StrAppend(&line, " ", b.node_tags[i * npe + k]);
        by_type[b.element_type].push_back(line);
      }
    }
    for (const auto& [type, lines] : by_type) {
      out << "elements " << key.first << " " << key.second << " " << type << " "
          << lines.size() << "\n";
      for (const std::string& line : lines) out << line << "\n";
    }
  }
  return out.str();
}

// Compares line by line and reports the first difference (the dumps can be large).
void ExpectSameDump(const std::string& ours, const std::string& gmsh, const std::string& what) {
  std::istringstream a(ours), b(gmsh);
  std::string la, lb;
  int line = 0;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(a, la));
    const bool gb = static_cast<bool>(std::getline(b, lb));
    ++line;
    if (!ga && !gb) return;
    ASSERT_TRUE(ga && gb && la == lb)
        << what << ": first difference at dump line " << line << "\n ours: " << (ga ? la : "<end>")
        << "\n gmsh: " << (gb ? lb : "<end>");
  }
}

std::string GmshDump(const std::filesystem::path& file) {
  const std::filesystem::path out = file.string() + ".dump.txt";
  EXPECT_EQ(testing::RunGmshPeer("dump " + file.string() + " " + out.string()), 0)
      << "gmsh could not read " << file;
  return testing::ReadFileContent(out);
}

std::vector<std::filesystem::path> PeerInputs() {
  std::vector<std::filesystem::path> files = {testing::CaseMesh(testing::BundledSampleDir()),
                                              testing::CaseGeometry(testing::BundledSampleDir())};
  for (const char* name : {"pipe_seam", "plate_hole_annuli"}) {
    const std::filesystem::path dir = testing::CaseDir(name);
    if (!dir.empty()) files.push_back(testing::CaseMesh(dir));
  }
  return files;
}

// (a) our writer -> gmsh reader: same entities, nodes (xyz bit for bit), elements and
// classification, for ASCII and binary output.
TEST(MshGmshPeerTest, GmshReadsOurOutput) {
  SHELLSMOOTH_REQUIRE_GMSH_PEER();
  const std::filesystem::path dir = testing::ScratchDir("peer_write");
  int index = 0;
  for (const std::filesystem::path& input : PeerInputs()) {
    SCOPED_TRACE(input.string());
    auto doc = ReadMshFile(input);
    ASSERT_TRUE(doc.ok()) << doc.status();
    const std::string expected = CanonicalDump(*doc);
    for (bool binary : {false, true}) {
      const std::filesystem::path out =
          dir / absl::StrFormat("out%d%s.msh", index, binary ? "_bin" : "");
      ASSERT_TRUE(WriteMshFile(*doc, out, {.binary = binary}).ok());
      ExpectSameDump(expected, GmshDump(out), out.string());
    }
    ++index;
  }
}

// (b) gmsh writes ASCII and binary: our binary read equals our ASCII read (doubles to 1e-15:
// gmsh's ASCII writer prints %.16g), and equals the original file
// except for those boxes and the second side of seams, which gmsh drops from a surface's
// bounding curves when it re-writes a file.
TEST(MshGmshPeerTest, GmshBinaryEqualsAscii) {
  SHELLSMOOTH_REQUIRE_GMSH_PEER();
  const std::filesystem::path dir = testing::ScratchDir("peer_binary");
  int index = 0;
  for (const std::filesystem::path& input : PeerInputs()) {
    SCOPED_TRACE(input.string());
    const std::filesystem::path ascii = dir / absl::StrFormat("a%d.msh", index);
    const std::filesystem::path binary = dir / absl::StrFormat("b%d.msh", index);
    ++index;
    ASSERT_EQ(testing::RunGmshPeer("convert " + input.string() + " " + ascii.string() + " " +
                                   binary.string()),
              0);
    auto original = ReadMshFile(input);
    auto from_ascii = ReadMshFile(ascii);
    auto from_binary = ReadMshFile(binary);
    ASSERT_TRUE(original.ok() && from_ascii.ok()) << from_ascii.status();
    ASSERT_TRUE(from_binary.ok()) << from_binary.status();
    EXPECT_FALSE(from_ascii->binary);
    EXPECT_TRUE(from_binary->binary);
    testing::ExpectSameDocument(*from_ascii, *from_binary, testing::EntityCompare::kNear);
    testing::ExpectSameDocument(*original, *from_binary, testing::EntityCompare::kGmshRewrite);
  }
}

// (c) a gmsh OCC box saved with Mesh.SaveParametric=1: u on curves, (u, v) on surfaces,
// equal to what gmsh itself reads; ASCII == binary; and gmsh reads our rewrite the same.
TEST(MshGmshPeerTest, ParametricNodesFromGmsh) {
  SHELLSMOOTH_REQUIRE_GMSH_PEER();
  const std::filesystem::path dir = testing::ScratchDir("peer_param");
  const std::filesystem::path ascii = dir / "box.msh", binary = dir / "box_bin.msh";
  ASSERT_EQ(testing::RunGmshPeer("box " + ascii.string() + " " + binary.string()), 0);
  auto a = ReadMshFile(ascii);
  auto b = ReadMshFile(binary);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  testing::ExpectSameDocument(*a, *b, testing::EntityCompare::kNear);
  EXPECT_EQ(a->entities.volumes.size(), 1u);
  EXPECT_EQ(a->entities.surfaces.size(), 6u);
  ASSERT_EQ(a->physical_names.size(), 1u);
  EXPECT_EQ(a->physical_names[0].name, "two walls");
  int curve_blocks = 0, surface_blocks = 0;
  for (const MshNodeBlock& block : a->node_blocks) {
    if (block.entity_dim == 0 || block.tags.empty()) continue;
    EXPECT_TRUE(block.parametric) << "block on (" << block.entity_dim << ", "
                                  << block.entity_tag << ")";
    ASSERT_EQ(block.uv.size(), block.tags.size());
    // Parameters of a 1 x 2 x 3 OCC box are bounded by its size; on curves v stays 0; not
    // all parameters of a block coincide (gmsh's own reading is compared below).
    double spread = 0;
    for (const Vec2& uv : block.uv) {
      EXPECT_LE(uv.cwiseAbs().maxCoeff(), 4.0);
      if (block.entity_dim == 1) {
        EXPECT_EQ(uv.y(), 0.0);
      }
      spread = std::max(spread, (uv - block.uv.front()).norm());
    }
    if (block.tags.size() > 1) {
      EXPECT_GT(spread, 0.1);
    }
    (block.entity_dim == 1 ? curve_blocks : surface_blocks) += 1;
  }
  EXPECT_EQ(curve_blocks, 12);
  EXPECT_EQ(surface_blocks, 6);
  ExpectSameDump(CanonicalDump(*a), GmshDump(ascii), "gmsh box");
  const std::filesystem::path ours = dir / "ours.msh";
  ASSERT_TRUE(WriteMshFile(*a, ours).ok());
  ExpectSameDump(CanonicalDump(*a), GmshDump(ours), "our rewrite of the gmsh box");
}

// (d) $Parametrizations (gmsh classifySurfaces + createGeometry), ASCII and binary.
TEST(MshGmshPeerTest, SurfaceParametrizationsFromGmsh) {
  SHELLSMOOTH_REQUIRE_GMSH_PEER();
  const std::filesystem::path dir = testing::ScratchDir("peer_parametrizations");
  const std::filesystem::path ascii = dir / "p.msh", binary = dir / "p_bin.msh";
  ASSERT_EQ(testing::RunGmshPeer("classify " + testing::CaseMesh(testing::BundledSampleDir()).string() +
                                 " " + ascii.string() + " " + binary.string()),
            0);
  auto a = ReadMshFile(ascii);
  auto b = ReadMshFile(binary);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  testing::ExpectSameDocument(*a, *b, testing::EntityCompare::kNear);
  ASSERT_FALSE(a->surface_parametrizations.empty());
  for (const MshSurfaceParametrization& p : a->surface_parametrizations) {
    EXPECT_GT(p.surface_tag, 0);
    EXPECT_FALSE(p.xyz.empty());
    EXPECT_FALSE(p.triangles.empty());
    EXPECT_EQ(p.uv.size(), p.xyz.size());
  }
  // Our rewrite keeps them.
  auto image = WriteMshToString(*a);
  ASSERT_TRUE(image.ok()) << image.status();
  auto back = ReadMsh(*image, "rewrite");
  ASSERT_TRUE(back.ok()) << back.status();
  testing::ExpectSameDocument(*a, *back);
}

}  // namespace
}  // namespace shellsmooth

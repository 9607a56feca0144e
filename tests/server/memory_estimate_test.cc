// The estimates behind admission (server/memory_estimate.h) bound what they estimate: the peak
// heap of decoding each upload format, of initialising a geometry and of running a job,
// measured with the counting allocator on the bundled cases and on adversarial files, and the
// result size per format.
#include "server/memory_estimate.h"

#include <malloc.h>

#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "core/brep/brep_builder.h"
#include "core/cad/cad_geometry.h"
#include "core/common/input_file.h"
#include "core/common/gzip.h"
#include "core/io/mesh_files.h"
#include "core/io/msh_reader.h"
#include "core/io/nastran_reader.h"
#include "core/mesh/mesh_builder.h"
#include "core/pipeline/smooth_mesh.h"
#include "gtest/gtest.h"
#include "proto/convert/smoothing_convert.h"
#include "server/memory_budget.h"
#include "server/result_encoding.h"
#include "server/upload.h"
#include "tests/common/test_data.h"
#include "tests/common/test_files.h"
#include "tests/io_memory/counting_allocator.h"

namespace shellsmooth::server::testing {
namespace {

using ::shellsmooth::testing::AllCases;
using ::shellsmooth::testing::CaseDir;
using ::shellsmooth::testing::CaseGeometry;
using ::shellsmooth::testing::CaseMesh;
using ::shellsmooth::testing::HeapPeak;
using ::shellsmooth::testing::ReadFileContent;

UploadPayload FilePayload(std::string bytes, v1::FileFormat format) {
  UploadPayload p;
  p.kind = UploadPayload::Kind::kFileBytes;
  p.format = format;
  p.size = static_cast<int64_t>(bytes.size());
  p.bytes = std::move(bytes);
  return p;
}

// Decodes `payload` (as the server does) and checks that the peak heap stays within what the
// decode reservation grew to.
void ExpectDecodeWithinEstimate(UploadPayload payload, bool geometry, const std::string& what) {
  MemoryBudget budget(MemoryLimits{int64_t{1} << 40, int64_t{1} << 40, int64_t{1} << 40, 1.0});
  MemoryBudget::Reservation decode = budget.Empty(MemoryUse::kDecode, "");
  const HeapPeak peak;
  if (geometry) {
    absl::StatusOr<Brep> brep = DecodeGeometry(payload, &decode);
    ASSERT_TRUE(brep.ok()) << what << ": " << brep.status();
  } else {
    absl::StatusOr<ShellMesh> mesh = DecodeMesh(payload, &decode);
    ASSERT_TRUE(mesh.ok()) << what << ": " << mesh.status();
  }
  std::cout << what << ": estimate " << decode.bytes() << ", peak " << peak.PeakGrowth() << " ("
            << static_cast<double>(decode.bytes()) / std::max<int64_t>(1, peak.PeakGrowth())
            << "x)\n";
  EXPECT_LE(peak.PeakGrowth(), decode.bytes()) << what;
}

TEST(MemoryEstimate, DecodingTheBundledCasesStaysWithinTheEstimate) {
  for (const std::string& name : AllCases()) {
    const auto dir = CaseDir(name);
    for (const bool geometry : {false, true}) {
      const auto path = geometry ? CaseGeometry(dir) : CaseMesh(dir);
      const std::string raw = ::shellsmooth::testing::ReadFileContent(path);  // inflated
      ExpectDecodeWithinEstimate(FilePayload(raw, v1::FILE_FORMAT_MSH), geometry,
                                 absl::StrCat(name, geometry ? " geometry" : " mesh"));
      // As uploaded: gzip.
      const std::string gz = ::shellsmooth::testing::ReadFileBytes(path);
      if (IsGzip(gz)) {
        ExpectDecodeWithinEstimate(FilePayload(gz, v1::FILE_FORMAT_MSH), geometry,
                                   absl::StrCat(name, geometry ? " geometry.gz" : " mesh.gz"));
      }
    }
    // The mesh as Nastran (large field) and as packed documents.
    auto doc = ReadMsh(ReadFileContent(CaseMesh(dir)), "mesh");
    ASSERT_TRUE(doc.ok());
    auto mesh = BuildShellMesh(*doc, "mesh");
    ASSERT_TRUE(mesh.ok());
    std::ostringstream bdf;
    ASSERT_TRUE(WriteMesh(*mesh, MeshFileFormat::kNastran, bdf).ok());
    ExpectDecodeWithinEstimate(FilePayload(bdf.str(), v1::FILE_FORMAT_NASTRAN), false,
                               absl::StrCat(name, " mesh.bdf"));
    UploadPayload documents;
    documents.kind = UploadPayload::Kind::kDocument;
    documents.documents.push_back(ToProto(*doc));
    documents.decoded_bytes = DecodedBytes(documents.documents.back());
    ExpectDecodeWithinEstimate(std::move(documents), false, absl::StrCat(name, " document"));
  }
}

// The files of the smallest numbers and the smallest cards: the estimate still holds.
TEST(MemoryEstimate, AdversarialFilesStayWithinTheEstimate) {
  constexpr int kNodes = 300000;
  std::string msh =
      "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n1 0 0 0 1 1 0 0 0\n"
      "$EndEntities\n";
  absl::StrAppend(&msh, "$Nodes\n1 ", kNodes, " 1 ", kNodes, "\n2 1 0 ", kNodes, "\n");
  for (int i = 1; i <= kNodes; ++i) absl::StrAppend(&msh, i, "\n");
  for (int i = 1; i <= kNodes; ++i) msh += "0 0 0\n";
  msh += "$EndNodes\n";
  const int quads = kNodes / 4;
  absl::StrAppend(&msh, "$Elements\n1 ", quads, " 1 ", quads, "\n2 1 3 ", quads, "\n");
  for (int e = 0; e < quads; ++e) {
    absl::StrAppend(&msh, e + 1, " ", 4 * e + 1, " ", 4 * e + 2, " ", 4 * e + 3, " ", 4 * e + 4,
                    "\n");
  }
  msh += "$EndElements\n";
  ExpectDecodeWithinEstimate(FilePayload(msh, v1::FILE_FORMAT_MSH), false, "smallest numbers");
  std::string deck;
  for (int i = 1; i <= kNodes; ++i) absl::StrAppend(&deck, "GRID,", i, "\n");
  for (int e = 0; e < kNodes / 3; ++e) {
    absl::StrAppend(&deck, "CTRIA3,", e + 1, ",1,", 3 * e + 1, ",", 3 * e + 2, ",", 3 * e + 3,
                    "\n");
  }
  ExpectDecodeWithinEstimate(FilePayload(deck, v1::FILE_FORMAT_NASTRAN), false, "smallest cards");
  // The keyword decks' shortest node and shell lines, and decks mostly of set lines (each line
  // a reference the reader keeps until it is de-duplicated).
  std::string k = "*KEYWORD\n*NODE\n", inp = "*NODE\n";
  for (int i = 1; i <= kNodes; ++i) {
    absl::StrAppend(&k, i, ",0,0,0\n");
    absl::StrAppend(&inp, i, ",0,0,0\n");
  }
  k += "*ELEMENT_SHELL\n";
  inp += "*ELEMENT, TYPE=S3\n";
  for (int e = 0; e < kNodes / 3; ++e) {
    absl::StrAppend(&k, e + 1, ",1,", 3 * e + 1, ",", 3 * e + 2, ",", 3 * e + 3, ",", 3 * e + 3,
                    "\n");
    absl::StrAppend(&inp, e + 1, ",", 3 * e + 1, ",", 3 * e + 2, ",", 3 * e + 3, "\n");
  }
  ExpectDecodeWithinEstimate(FilePayload(k, v1::FILE_FORMAT_LSDYNA), false, "smallest keywords");
  ExpectDecodeWithinEstimate(FilePayload(inp, v1::FILE_FORMAT_ABAQUS), false, "smallest inp");
  std::string sets = "*KEYWORD\n*SET_NODE_LIST\n1\n";
  for (int i = 0; i < 2 * kNodes; ++i) absl::StrAppend(&sets, 1 + i % 3, "\n");
  sets += "*NODE\n1,0.,0.,0.\n2,1.,0.,0.\n3,0.,1.,0.\n*ELEMENT_SHELL\n1,1,1,2,3,3\n";
  ExpectDecodeWithinEstimate(FilePayload(sets, v1::FILE_FORMAT_LSDYNA), false, "set lines");
  std::string spc = "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\nCTRIA3,1,1,1,2,3\n";
  for (int i = 0; i < kNodes; ++i) absl::StrAppend(&spc, "SPC1,1,1,", 1 + i % 3, "\n");
  ExpectDecodeWithinEstimate(FilePayload(spc, v1::FILE_FORMAT_NASTRAN), false, "SPC1 lines");
  // Indented Abaqus data lines, and continuation lines that add no node.
  std::string indented = "*NODE\n";
  for (int i = 1; i <= kNodes; ++i) absl::StrAppend(&indented, "  ", i, ", 0., 0., 0.\n");
  indented += "*ELEMENT, TYPE=S3\n";
  for (int e = 0; e < kNodes / 3; ++e) {
    absl::StrAppend(&indented, " ", e + 1, ", ", 3 * e + 1, ", ", 3 * e + 2, ", ", 3 * e + 3, "\n");
  }
  ExpectDecodeWithinEstimate(FilePayload(indented, v1::FILE_FORMAT_ABAQUS), false,
                             "indented inp");
  std::string continued = "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\nSET1    1       1\n";
  for (int i = 0; i < 2 * kNodes; ++i) continued += "+,1,2,3\n";
  continued += "CTRIA3,1,1,1,2,3\n";
  ExpectDecodeWithinEstimate(FilePayload(continued, v1::FILE_FORMAT_NASTRAN), false,
                             "SET1 continuations");
  // Distinct ids (none a node), as SET1 continuations and Abaqus *NSET lines.
  std::string distinct = "GRID,1,,0.,0.,0.\nGRID,2,,1.,0.,0.\nGRID,3,,0.,1.,0.\nSET1    1       1\n";
  std::string nset = "*NODE\n1,0.,0.,0.\n2,1.,0.,0.\n3,0.,1.,0.\n*ELEMENT, TYPE=S3\n1,1,2,3\n"
                     "*NSET, NSET=A\n";
  for (int i = 0; i < kNodes; ++i) {
    absl::StrAppend(&distinct, "+,", 10 * i + 4, ",", 10 * i + 5, ",", 10 * i + 6, "\n");
    absl::StrAppend(&nset, 10 * i + 4, ",", 10 * i + 5, ",", 10 * i + 6, "\n");
  }
  distinct += "CTRIA3,1,1,1,2,3\n";
  nset += "*BOUNDARY\nA, 1, 6\n";
  ExpectDecodeWithinEstimate(FilePayload(distinct, v1::FILE_FORMAT_NASTRAN), false,
                             "SET1 distinct ids");
  ExpectDecodeWithinEstimate(FilePayload(nset, v1::FILE_FORMAT_ABAQUS), false, "NSET distinct ids");
}

// A job's peak (geometry initialisation and smoothing, result encoding) stays within
// EstimateJobBytes, and the result within EstimateResultBytes, for every bundled case.
TEST(MemoryEstimate, JobsStayWithinTheEstimate) {
  for (const std::string& name : AllCases()) {
    const auto dir = CaseDir(name);
    auto brep = BuildBrep(*ReadMsh(ReadFileContent(CaseGeometry(dir)), "g"), "g");
    auto mesh = BuildShellMesh(*ReadMsh(ReadFileContent(CaseMesh(dir)), "m"), "m");
    ASSERT_TRUE(brep.ok() && mesh.ok()) << name;
    int64_t result_estimate = 0;
    for (v1::FileFormat f : {v1::FILE_FORMAT_MSH, v1::FILE_FORMAT_NASTRAN, v1::FILE_FORMAT_VTU}) {
      result_estimate = std::max(result_estimate, EstimateResultBytes(*mesh, f));
    }
    const int64_t estimate = EstimateJobBytes(*mesh, &*brep, result_estimate);
    auto options = FromProto(v1::SmoothOptions());
    ASSERT_TRUE(options.ok());
    options->stage = SmoothStage::kBoth;
    const HeapPeak peak;
    auto prepared = PrepareGeometry(std::move(*brep));
    ASSERT_TRUE(prepared.ok()) << name;
    auto result = SmoothMesh(*mesh, *prepared, *options);
    ASSERT_TRUE(result.ok()) << name << ": " << result.status();
    for (v1::FileFormat f : {v1::FILE_FORMAT_MSH, v1::FILE_FORMAT_NASTRAN, v1::FILE_FORMAT_VTU}) {
      auto bytes = EncodeResultMesh(result->mesh, f, &(*prepared)->brep, options->thresholds);
      ASSERT_TRUE(bytes.ok());
      EXPECT_LE(static_cast<int64_t>(bytes->size()), EstimateResultBytes(*mesh, f))
          << name << " format " << f;
    }
    std::cout << name << ": job estimate " << estimate << ", peak " << peak.PeakGrowth() << " ("
              << static_cast<double>(estimate) / std::max<int64_t>(1, peak.PeakGrowth()) << "x)\n";
    EXPECT_LE(peak.PeakGrowth(), estimate) << name;
  }
}

// Resident set size and its peak (/proc/self/status VmRSS, VmHWM), bytes; -1 when unreadable.
int64_t StatusBytes(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stoll(line.substr(field.size() + 1)) * 1024;
  }
  return -1;
}

// A CAD model (linkrods STEP, tests/data/sources) read and tessellated as the server does: the
// peak stays within the estimate. OpenCASCADE allocates with malloc, which the counting
// allocator does not see, so the peak is the growth of the resident set (its high-water mark
// reset through /proc/self/clear_refs, free memory trimmed first).
TEST(MemoryEstimate, ReadingACadModelStaysWithinTheEstimate) {
  if (!cad::CadReaderAvailable()) GTEST_SKIP() << "built without OpenCASCADE";
  const std::string gz = ::shellsmooth::testing::ReadFileBytes(
      std::filesystem::path(SHELLSMOOTH_SOURCE_DIR) / "tests/data/sources/linkrods.step.gz");
  absl::StatusOr<std::string> step = InflateGzip(gz, -1, "linkrods.step.gz");
  ASSERT_TRUE(step.ok()) << step.status();
  // 0: the default deflection (2e-4 x the diagonal, 0.0011 mm); 0.0005 mm: a finer one.
  for (const double deflection : {0.0, 0.0015, 0.0005}) {
    for (const bool gzip : {false, true}) {
      MemoryBudget budget(MemoryLimits{int64_t{1} << 40, int64_t{1} << 40, int64_t{1} << 40, 1.0});
      MemoryBudget::Reservation decode = budget.Empty(MemoryUse::kDecode, "");
      UploadPayload payload = FilePayload(gzip ? gz : *step, v1::FILE_FORMAT_STEP);
      malloc_trim(0);
      {
        std::ofstream clear("/proc/self/clear_refs");
        clear << "5";
      }
      const int64_t base = StatusBytes("VmRSS");
      absl::StatusOr<Brep> brep = DecodeGeometry(payload, &decode, deflection);
      const int64_t peak = StatusBytes("VmHWM") - base;
      ASSERT_TRUE(brep.ok()) << brep.status();
      ASSERT_GE(base, 0);
      std::cout << "linkrods STEP" << (gzip ? ".gz" : "") << " deflection " << deflection
                << ": " << brep->faces.size() << " faces, " << brep->points.size()
                << " facet points; estimate " << decode.bytes() << ", resident peak growth "
                << peak << " (" << static_cast<double>(decode.bytes()) / std::max<int64_t>(1, peak)
                << "x), B-rep " << ModelBytes(*brep) << "\n";
      EXPECT_LE(peak, decode.bytes()) << deflection;
    }
  }
}

}  // namespace
}  // namespace shellsmooth::server::testing

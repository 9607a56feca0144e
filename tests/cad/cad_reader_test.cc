// CAD geometry through OpenCASCADE: the linkrods STEP model (tests/data/sources) tessellated into
// a Brep that passes BuildBrep's checks and PrepareGeometry, in the file's unit; a gmsh mesh of
// the same model (as a Nastran deck) classifies onto it by projection with no node left over.
#include "core/cad/cad_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <BRepTools.hxx>
#include <IGESControl_Writer.hxx>
#include <STEPControl_Reader.hxx>
#include <TopoDS_Shape.hxx>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/common/input_file.h"
#include "core/deck/deck_mesh.h"
#include "core/deck/deck_reader.h"
#include "core/geometry/classify_by_projection.h"
#include "core/geometry/prepared_geometry.h"

namespace shellsmooth::cad {
namespace {

std::filesystem::path LinkrodsStep() {
  return std::filesystem::path(SHELLSMOOTH_SOURCE_DIR) / "tests/data/sources/linkrods.step.gz";
}

std::filesystem::path TempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("shellsmooth_cad_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Writes the shape of `step` as OpenCASCADE BREP and as IGES (millimetres).
bool WriteBrepAndIges(const std::filesystem::path& step, const std::filesystem::path& brep,
                      const std::filesystem::path& iges) {
  STEPControl_Reader reader;
  if (reader.ReadFile(step.c_str()) != IFSelect_RetDone) return false;
  reader.TransferRoots();
  const TopoDS_Shape shape = reader.OneShape();
  if (!BRepTools::Write(shape, brep.c_str())) return false;
  IGESControl_Writer writer("MM", 1);
  writer.AddShape(shape);
  writer.ComputeModel();
  return writer.Write(iges.c_str());
}

TEST(CadReader, StepTessellationPassesTheGeometryChecks) {
  CadInfo info;
  absl::StatusOr<Brep> brep = ReadCadFile(LinkrodsStep(), {}, &info);
  ASSERT_TRUE(brep.ok()) << brep.status();
  EXPECT_EQ(info.unit, "MM");
  EXPECT_EQ(info.file_unit, "millimetre");  // as OpenCASCADE names the SI unit
  EXPECT_EQ(static_cast<int>(brep->faces.size()), info.faces);
  EXPECT_EQ(static_cast<int>(brep->curves.size()), info.edges);
  EXPECT_GT(info.faces, 10);
  EXPECT_NEAR(info.deflection, kDefaultRelativeDeflection * info.diagonal, 1e-12);
  int seams = 0, manifold = 0;
  for (const BrepCurve& c : brep->curves) {
    seams += c.kind == CurveKind::kSeam;
    manifold += c.kind == CurveKind::kManifold;
    EXPECT_NE(c.kind, CurveKind::kUnused) << "curve " << c.tag;
  }
  EXPECT_GT(seams, 0);  // cylinders and fillets of revolution
  EXPECT_GT(manifold, 0);
  EXPECT_NEAR(brep->Diagonal(), info.diagonal, 0.05 * info.diagonal);
  absl::StatusOr<std::shared_ptr<const PreparedGeometry>> prepared = PrepareGeometry(*brep);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
}

TEST(CadReader, UnitsConvertConsistently) {
  // Coarse tessellations (the same deflection in each unit) keep this quick.
  CadInfo mm, m;
  CadOptions options;
  options.deflection = 0.01;
  absl::StatusOr<Brep> a = ReadCadFile(LinkrodsStep(), options, &mm);
  options.unit = "M";
  options.deflection = 0.01e-3;
  absl::StatusOr<Brep> b = ReadCadFile(LinkrodsStep(), options, &m);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(mm.unit, "MM");
  EXPECT_EQ(m.unit, "M");
  // OpenCASCADE scales the geometry on transfer; its bounding boxes agree to ~1e-4.
  EXPECT_NEAR(m.diagonal * 1000.0, mm.diagonal, 1e-3 * mm.diagonal);
  EXPECT_NEAR(b->Diagonal() * 1000.0, a->Diagonal(), 1e-3 * a->Diagonal());
  EXPECT_EQ(a->faces.size(), b->faces.size());
  options.unit = "FURLONG";
  absl::StatusOr<Brep> bad = ReadCadFile(LinkrodsStep(), options);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(std::string(bad.status().message()).find("FURLONG"), std::string::npos);
}

TEST(CadReader, BadInputIsAnError) {
  for (CadFormat format : {CadFormat::kStep, CadFormat::kBrep}) {
    absl::StatusOr<Brep> brep = ReadCad("not a CAD file\n", "junk", format);
    ASSERT_FALSE(brep.ok());
    EXPECT_NE(std::string(brep.status().message()).find("junk:"), std::string::npos)
        << brep.status();
  }
  EXPECT_FALSE(CadFormatFromPath("model.msh").has_value());
  EXPECT_EQ(CadFormatFromPath("MODEL.STP.gz"), CadFormat::kStep);
}

TEST(CadReader, GmshMeshOfTheModelClassifiesOntoTheTessellation) {
  const std::filesystem::path dir = TempDir("linkrods");
  absl::StatusOr<std::string> step = ReadInputFile(LinkrodsStep(), "STEP");
  ASSERT_TRUE(step.ok());
  std::ofstream(dir / "linkrods.step", std::ios::binary) << *step;
  CadInfo info;
  const CadOptions cad_options;  // the default deflection (thin faces need it fine)
  absl::StatusOr<Brep> brep = ReadCadFile(dir / "linkrods.step", cad_options, &info);
  ASSERT_TRUE(brep.ok()) << brep.status();
  const double size = info.diagonal / 57.0;  // 0.1 for the 5.7-long part
  const std::string command = "/usr/bin/python3 " + std::string(SHELLSMOOTH_SOURCE_DIR) +
                              "/tests/cad/mesh_cad.py " + (dir / "linkrods.step").string() + " " +
                              (dir / "linkrods.bdf").string() + " " + std::to_string(size) +
                              " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buffer[4096];
  size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) out.append(buffer, n);
  ASSERT_EQ(pclose(pipe), 0) << out;
  if (out.rfind("SKIP", 0) == 0) GTEST_SKIP() << out;

  absl::StatusOr<deck::Deck> d = deck::ReadDeckFile(dir / "linkrods.bdf");
  ASSERT_TRUE(d.ok()) << d.status();
  absl::StatusOr<deck::DeckMesh> dm = deck::BuildDeckMesh(*d);
  ASSERT_TRUE(dm.ok()) << dm.status();
  ShellMesh& mesh = dm->mesh;
  ASSERT_GT(mesh.NumNodes(), 100);
  // Tolerance: gmsh's nodes lie on the exact surfaces, the facets at most the chordal deflection
  // from them: the usual 1% of the local element size, but never below three deflections.
  LocateOptions options;
  options.diagonal_floor = 3.0 * info.deflection / info.diagonal;
  absl::StatusOr<std::shared_ptr<const PreparedGeometry>> prepared = PrepareGeometry(*brep);
  ASSERT_TRUE(prepared.ok()) << prepared.status();
  absl::StatusOr<ProjectionClassification> result = ClassifyByProjection(mesh, **prepared, options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->vertex_nodes + result->curve_nodes + result->face_nodes, mesh.NumNodes());
  EXPECT_GT(result->curve_nodes, 0);
  EXPECT_LE(result->max_distance, 3.0 * info.deflection);
  std::printf(
      "linkrods: %d nodes (%d vertex, %d curve, %d face), deflection %.4g, max distance "
      "%.4g\n",
      mesh.NumNodes(), result->vertex_nodes, result->curve_nodes, result->face_nodes,
      info.deflection, result->max_distance);

  // The same model written as BREP and IGES (OpenCASCADE's writers) reads into the same
  // topology and size.
  ASSERT_TRUE(WriteBrepAndIges(dir / "linkrods.step", dir / "linkrods.brep", dir / "linkrods.igs"));
  for (const char* exported : {"linkrods.brep", "linkrods.igs"}) {
    CadInfo other;
    absl::StatusOr<Brep> again = ReadCadFile(dir / exported, cad_options, &other);
    ASSERT_TRUE(again.ok()) << exported << ": " << again.status();
    EXPECT_EQ(again->faces.size(), brep->faces.size()) << exported;
    EXPECT_NEAR(other.diagonal, info.diagonal, 1e-3 * info.diagonal) << exported;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shellsmooth::cad

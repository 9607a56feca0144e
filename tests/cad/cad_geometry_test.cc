// core/cad/cad_geometry.h compiled WITHOUT OpenCASCADE (this test builds its own copy of
// cad_geometry.cc without SHELLSMOOTH_HAVE_CAD, in every configuration): a CAD geometry is
// FAILED_PRECONDITION naming the file and OpenCASCADE, a faceted .msh reads as ever, and the
// location floor follows the tessellation's chordal deflection.
#include "core/cad/cad_geometry.h"

#include <gtest/gtest.h>

#include "tests/common/test_data.h"

namespace shellsmooth::cad {
namespace {

TEST(CadGeometryWithoutOpenCascade, CadModelsAreFailedPrecondition) {
  EXPECT_FALSE(CadReaderAvailable());
  EXPECT_TRUE(IsCadGeometryPath("part.STEP"));
  EXPECT_TRUE(IsCadGeometryPath("part.igs.gz"));
  EXPECT_TRUE(IsCadGeometryPath("part.brp"));
  EXPECT_FALSE(IsCadGeometryPath("geometry.msh"));
  LocateOptions locate;
  const absl::StatusOr<Brep> read = ReadJobGeometry("/nowhere/part.step", 0.0, &locate);
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(read.status().message().find("/nowhere/part.step"), std::string::npos);
  EXPECT_NE(read.status().message().find("OpenCASCADE"), std::string::npos);
  const absl::StatusOr<Brep> bytes =
      ReadCadGeometry("ISO-10303-21;", "geometry upload", CadFormat::kStep, 0.001);
  EXPECT_EQ(bytes.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(bytes.status().message().find("geometry upload"), std::string::npos);
  EXPECT_EQ(ReadCadGeometry("", "g", CadFormat::kIges, -1.0).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(CadGeometryWithoutOpenCascade, FacetedGeometryReadsAndKeepsTheFloor) {
  const auto dir = testing::CaseDir("smoke_bent_strip");
  LocateOptions locate;
  std::string summary = "stale";
  const absl::StatusOr<Brep> brep =
      ReadJobGeometry(testing::CaseGeometry(dir), 0.0, &locate, &summary);
  ASSERT_TRUE(brep.ok()) << brep.status();
  EXPECT_EQ(summary, "");
  EXPECT_EQ(locate.diagonal_floor, LocateOptions().diagonal_floor);
  EXPECT_EQ(brep->cad_diagonal, 0.0);
  // A tessellated model raises the floor to 3 deflections / its diagonal, at most 0.5.
  Brep tessellated;
  tessellated.chordal_deflection = 0.002;
  tessellated.cad_diagonal = 4.0;
  WidenLocateForTessellation(tessellated, &locate);
  EXPECT_DOUBLE_EQ(locate.diagonal_floor, 3.0 * 0.002 / 4.0);
  tessellated.chordal_deflection = 10.0;
  WidenLocateForTessellation(tessellated, &locate);
  EXPECT_DOUBLE_EQ(locate.diagonal_floor, 0.5);
}

}  // namespace
}  // namespace shellsmooth::cad

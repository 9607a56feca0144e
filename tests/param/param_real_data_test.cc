// Every face of every real case (tests/data) is
// parametrised bijectively; prints per case the time, worst distortion and the number of faces
// with holes / seams.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/brep/brep_builder.h"
#include "core/io/msh_reader.h"
#include "core/param/parametrize_face.h"
#include "tests/common/test_data.h"

namespace shellsmooth {
namespace {

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Parses, builds and parametrises `dir`/geometry.msh; checks every face; prints a summary line.
void CheckCase(const std::string& name, const std::filesystem::path& dir) {
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<MshDocument> doc = ReadMshFile(testing::CaseGeometry(dir));
  ASSERT_TRUE(doc.ok()) << doc.status();
  const auto t1 = std::chrono::steady_clock::now();
  absl::StatusOr<Brep> brep = BuildBrep(*doc, "geometry.msh");
  ASSERT_TRUE(brep.ok()) << brep.status();
  const auto t2 = std::chrono::steady_clock::now();
  absl::StatusOr<std::vector<FaceParametrization>> params =
      ParametrizeAllFaces(*brep, ParamOptions{});
  const auto t3 = std::chrono::steady_clock::now();
  ASSERT_TRUE(params.ok()) << name << ": " << params.status();
  ASSERT_EQ(params->size(), brep->faces.size());

  size_t facets = 0;
  int with_holes = 0, with_seams = 0, worst_face = 0;
  double worst = 0.0, weighted = 0.0, area = 0.0;
  for (const FaceParametrization& p : *params) {
    const BrepFace& face = brep->faces[static_cast<size_t>(p.face)];
    ASSERT_TRUE(p.quality.bijective) << name << " face tag " << face.tag;
    ASSERT_GT(p.quality.min_facet_uv_area, 0.0) << name << " face tag " << face.tag;
    ASSERT_EQ(p.facets.size(), face.facets.size());
    // uv lengths are of the order of 3D lengths: the outer boundary keeps its length (exactly
    // for a rectangle up to bowing, as chords of its circle otherwise).
    double len3 = 0.0, len2 = 0.0;
    for (const FaceCurveUse& use : p.curve_uses) {
      if (use.loop != p.outer_loop) continue;
      const BrepCurve& curve = brep->curves[static_cast<size_t>(use.curve)];
      for (size_t i = 0; i + 1 < curve.polyline.size(); ++i) {
        len3 += (brep->points[static_cast<size_t>(curve.polyline[i + 1])] -
                 brep->points[static_cast<size_t>(curve.polyline[i])]).norm();
        len2 += (p.uv[static_cast<size_t>(use.vertices[i + 1])] -
                 p.uv[static_cast<size_t>(use.vertices[i])]).norm();
      }
    }
    EXPECT_GT(len2, 0.3 * len3) << name << " face tag " << face.tag;
    EXPECT_LT(len2, 1.05 * len3) << name << " face tag " << face.tag;
    // Every curve point of the face has a local vertex on the same Brep point.
    for (const FaceCurveUse& use : p.curve_uses) {
      const BrepCurve& curve = brep->curves[static_cast<size_t>(use.curve)];
      for (size_t i = 0; i < curve.polyline.size(); ++i) {
        absl::StatusOr<CurveNodeVertices> v = p.CurveNode(use.curve, static_cast<int>(i));
        ASSERT_TRUE(v.ok()) << v.status();
        ASSERT_EQ(p.points[static_cast<size_t>(v->forward_side)], curve.polyline[i]);
        ASSERT_EQ(p.points[static_cast<size_t>(v->reversed_side)], curve.polyline[i]);
        // A seam is cut open: its points have one local vertex per side.
        if (p.IsSeam(use.curve)) {
          ASSERT_TRUE(v->on_seam()) << "curve tag " << curve.tag;
        }
      }
    }
    facets += face.facets.size();
    with_holes += p.num_holes > 0 ? 1 : 0;
    with_seams += p.num_seams > 0 ? 1 : 0;
    if (p.quality.max_distortion > worst) {
      worst = p.quality.max_distortion;
      worst_face = face.tag;
    }
    weighted += p.quality.mean_distortion * p.quality.xyz_area;
    area += p.quality.xyz_area;
  }
  std::printf(
      "[param] %-22s faces %4zu facets %7zu | read %.3f s build %.3f s param %.3f s | "
      "distortion worst %.2f (face %d) area-mean %.3f | faces with holes %d seams %d\n",
      name.c_str(), brep->faces.size(), facets, Seconds(t0, t1), Seconds(t1, t2),
      Seconds(t2, t3), worst, worst_face, area > 0 ? weighted / area : 0.0, with_holes,
      with_seams);
}

TEST(ParamRealData, BundledSample) { CheckCase("smoke_bent_strip", testing::BundledSampleDir()); }

TEST(ParamRealData, EveryFaceOfEveryCaseIsBijective) {
  const std::vector<std::string> cases = testing::AllCases();
  ASSERT_FALSE(cases.empty()) << "no cases under " << testing::BundledDataDir();
  for (const std::string& name : cases) {
    SCOPED_TRACE(name);
    CheckCase(name, testing::CaseDir(name));
  }
}

}  // namespace
}  // namespace shellsmooth

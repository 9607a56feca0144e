// EvaluateMesh and the quality report on a small mesh built in code: counts, min/max/mean,
// thresholds in force (per element kind for the angles), failing counts, histograms, inverted
// elements with a tiny geometry, and input errors.
#include "core/quality/quality_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "core/brep/brep.h"
#include "core/mesh/shell_mesh.h"
#include "tests/quality/quality_test_util.h"

namespace shellsmooth::quality {
namespace {

using testing::AddElement;
using testing::AddFace;
using testing::GridFacets;
using ::testing::HasSubstr;

const MetricSummary& Summary(const QualityReport& r, Metric m) {
  return r.metrics[static_cast<int>(m)];
}

// Five elements on face 1 (z = 0), each with its own nodes:
//  100 unit square                      — passes everything
//  101 parallelogram (0,0)(2,0)(3,1)(1,1) — Lee–Lo β = 0.25 < 0.3: fails distortion
//  102 trapezoid (0,0)(4,0)(3,1)(1,1)     — taper 1/3, passes
//  103 right isosceles triangle           — angles 45/45/90, passes
//  104 isosceles triangle 25/25/130       — passes the triangle min angle (20), fails the
//                                           triangle max angle (120); the quad limits would
//                                           do the opposite (30 / 150)
ShellMesh SmallMesh() {
  ShellMesh mesh;
  AddElement(mesh, 100, 1, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  AddElement(mesh, 101, 1, {{0, 0, 0}, {2, 0, 0}, {3, 1, 0}, {1, 1, 0}});
  AddElement(mesh, 102, 1, {{0, 0, 0}, {4, 0, 0}, {3, 1, 0}, {1, 1, 0}});
  AddElement(mesh, 103, 1, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  const double apex = std::tan(25.0 * std::numbers::pi / 180.0);
  AddElement(mesh, 104, 1, {{-1, 0, 0}, {1, 0, 0}, {0, apex, 0}});
  return mesh;
}

TEST(Thresholds, DefaultsAndPerKindAngles) {
  Thresholds t;
  EXPECT_EQ(t.Get(Metric::kDistortion), 0.3);
  EXPECT_EQ(t.Get(Metric::kTaper), 0.5);
  EXPECT_EQ(t.Get(Metric::kSkew), 30.0);
  EXPECT_EQ(t.Get(Metric::kWarp), 0.05);
  EXPECT_EQ(t.Get(Metric::kMinAngle), 30.0);
  EXPECT_EQ(t.Get(Metric::kMaxAngle), 150.0);
  EXPECT_EQ(t.Get(Metric::kAspectRatio), 5.0);
  EXPECT_EQ(t.Get(Metric::kScaledJacobian), 0.3);
  EXPECT_EQ(t.Get(Metric::kMinEdgeLength), 0.0);
  EXPECT_EQ(t.For(Metric::kMinAngle, 4), 30.0);
  EXPECT_EQ(t.For(Metric::kMinAngle, 3), 20.0);
  EXPECT_EQ(t.For(Metric::kMaxAngle, 4), 150.0);
  EXPECT_EQ(t.For(Metric::kMaxAngle, 3), 120.0);
  EXPECT_TRUE(t.Fails(Metric::kDistortion, 0.29, 4));
  EXPECT_FALSE(t.Fails(Metric::kDistortion, 0.3, 4));  // fails strictly below
  EXPECT_TRUE(t.Fails(Metric::kTaper, 0.51, 4));
  EXPECT_FALSE(t.Fails(Metric::kTaper, 0.5, 4));
  EXPECT_TRUE(t.Fails(Metric::kMinAngle, 25.0, 4));
  EXPECT_FALSE(t.Fails(Metric::kMinAngle, 25.0, 3));
  EXPECT_FALSE(t.Fails(Metric::kMinEdgeLength, 0.0, 4));  // no default limit
  t.Set(Metric::kMinAngle, 26.0);
  EXPECT_EQ(t.For(Metric::kMinAngle, 3), 26.0);
  EXPECT_EQ(t.For(Metric::kMaxAngle, 3), 120.0);  // the other angle keeps its triangle value
  t.Set(Metric::kMaxAngle, 140.0);
  EXPECT_EQ(t.For(Metric::kMaxAngle, 3), 140.0);
  EXPECT_EQ(t.Get(Metric::kMaxAngle), 140.0);
}

TEST(EvaluateMesh, CountsSummariesAndFailing) {
  const ShellMesh mesh = SmallMesh();
  absl::StatusOr<MeshQuality> q = EvaluateMesh(mesh, nullptr, Thresholds(), 4);
  ASSERT_TRUE(q.ok()) << q.status();
  const QualityReport& r = q->report;
  EXPECT_EQ(r.elements, 5);
  EXPECT_EQ(r.quads, 3);
  EXPECT_EQ(r.triangles, 2);
  EXPECT_FALSE(r.inverted.has_value());  // no geometry
  ASSERT_EQ(q->elements.size(), 5u);
  ASSERT_EQ(r.metrics.size(), static_cast<size_t>(kNumMetrics));
  for (Metric m : kAllMetrics) {
    const MetricSummary& s = Summary(r, m);
    EXPECT_EQ(s.metric, m);
    EXPECT_EQ(s.count, AppliesToTriangles(m) ? 5 : 3) << MetricName(m);
    EXPECT_EQ(s.histogram.counts.size(), 4u);
    EXPECT_EQ(std::accumulate(s.histogram.counts.begin(), s.histogram.counts.end(), 0), s.count);
    EXPECT_TRUE(std::isfinite(s.min) && std::isfinite(s.max) && std::isfinite(s.mean));
    EXPECT_LE(s.min, s.mean);
    EXPECT_LE(s.mean, s.max);
  }
  // Threshold fields show the quad angle limits.
  EXPECT_EQ(Summary(r, Metric::kMinAngle).threshold, 30.0);
  EXPECT_EQ(Summary(r, Metric::kMaxAngle).threshold, 150.0);
  EXPECT_EQ(Summary(r, Metric::kTaper).threshold, 0.5);

  EXPECT_EQ(Summary(r, Metric::kDistortion).failing, 1);  // 101
  EXPECT_NEAR(Summary(r, Metric::kDistortion).min, 0.25, 1e-12);
  EXPECT_NEAR(Summary(r, Metric::kDistortion).max, 1.0, 1e-12);
  EXPECT_EQ(Summary(r, Metric::kTaper).failing, 0);
  EXPECT_NEAR(Summary(r, Metric::kTaper).max, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(Summary(r, Metric::kTaper).mean, (0.0 + 0.0 + 1.0 / 3.0) / 3.0, 1e-12);
  EXPECT_EQ(Summary(r, Metric::kSkew).failing, 0);
  EXPECT_NEAR(Summary(r, Metric::kSkew).min, 45.0, 1e-9);
  EXPECT_EQ(Summary(r, Metric::kWarp).failing, 0);
  EXPECT_EQ(Summary(r, Metric::kMinAngle).failing, 0);  // 104's 25° passes the triangle 20°
  EXPECT_NEAR(Summary(r, Metric::kMinAngle).min, 25.0, 1e-9);
  EXPECT_EQ(Summary(r, Metric::kMaxAngle).failing, 1);  // 104's 130° fails the triangle 120°
  EXPECT_NEAR(Summary(r, Metric::kMaxAngle).max, 135.0, 1e-9);  // 101 and 102
  EXPECT_EQ(Summary(r, Metric::kAspectRatio).failing, 0);
  EXPECT_EQ(Summary(r, Metric::kScaledJacobian).failing, 0);
  EXPECT_EQ(Summary(r, Metric::kMinEdgeLength).failing, 0);
  EXPECT_NEAR(Summary(r, Metric::kMinEdgeLength).min, 1.0, 1e-12);
  EXPECT_NEAR(Summary(r, Metric::kMinEdgeLength).max, std::sqrt(2.0), 1e-12);

  // Distortion histogram over [0.25, 1] in 4 bins of 0.1875: 0.25 (101) in bin 0, 0.5019 (104)
  // in bin 1, 0.7656 (102) in bin 2, 0.8660 (103) and 1 (100) in the last bin.
  const Histogram& h = Summary(r, Metric::kDistortion).histogram;
  EXPECT_NEAR(h.lo, 0.25, 1e-12);
  EXPECT_NEAR(h.hi, 1.0, 1e-12);
  EXPECT_THAT(h.counts, ::testing::ElementsAre(1, 1, 1, 2));
}

TEST(EvaluateMesh, OverriddenThresholdsAreInForceAndShown) {
  const ShellMesh mesh = SmallMesh();
  Thresholds t;
  t.Set(Metric::kMinAngle, 26.0);  // now 104 (25°) fails, for triangles too
  t.Set(Metric::kTaper, 0.2);      // 102 (1/3) fails
  t.Set(Metric::kMinEdgeLength, 1.2);  // 100, 103, 104 (edges 1, 1, ~1.10) fail
  absl::StatusOr<MeshQuality> q = EvaluateMesh(mesh, nullptr, t);
  ASSERT_TRUE(q.ok()) << q.status();
  EXPECT_EQ(Summary(q->report, Metric::kMinAngle).threshold, 26.0);
  EXPECT_EQ(Summary(q->report, Metric::kMinAngle).failing, 1);
  EXPECT_EQ(Summary(q->report, Metric::kMaxAngle).failing, 1);  // triangle 120° still applies
  EXPECT_EQ(Summary(q->report, Metric::kTaper).threshold, 0.2);
  EXPECT_EQ(Summary(q->report, Metric::kTaper).failing, 1);
  EXPECT_EQ(Summary(q->report, Metric::kMinEdgeLength).failing, 3);
  EXPECT_EQ(Summary(q->report, Metric::kDistortion).histogram.counts.size(), 10u);
}

TEST(EvaluateMesh, InvertedNeedsGeometry) {
  Brep brep;
  AddFace(brep, 1, GridFacets(-2, -2, 8, 16, [](double, double) { return 0.0; }));
  ShellMesh mesh = SmallMesh();
  // Reversed node order: against the facets' +z.
  AddElement(mesh, 200, 1, {{0, 1, 0}, {1, 1, 0}, {1, 0, 0}, {0, 0, 0}});
  AddElement(mesh, 201, 1, {{0, 1, 0}, {1, 0, 0}, {0, 0, 0}});
  absl::StatusOr<MeshQuality> with = EvaluateMesh(mesh, &brep, Thresholds());
  ASSERT_TRUE(with.ok()) << with.status();
  ASSERT_TRUE(with->report.inverted.has_value());
  EXPECT_EQ(*with->report.inverted, 2);
  EXPECT_TRUE(with->elements[5].inverted);
  EXPECT_TRUE(with->elements[6].inverted);
  EXPECT_FALSE(with->elements[0].inverted);
  // Under the geometry's normal the reversed elements have negative distortion.
  EXPECT_EQ(Summary(with->report, Metric::kDistortion).failing, 3);
  EXPECT_LT(with->elements[5][Metric::kDistortion], 0.0);
  // Without the geometry each element's own normal is used: no sign flip, no inverted count.
  absl::StatusOr<MeshQuality> without = EvaluateMesh(mesh, nullptr, Thresholds());
  ASSERT_TRUE(without.ok());
  EXPECT_FALSE(without->report.inverted.has_value());
  EXPECT_EQ(Summary(without->report, Metric::kDistortion).failing, 1);
}

TEST(EvaluateMesh, DegenerateElementsKeepTheReportFinite) {
  ShellMesh mesh = SmallMesh();
  AddElement(mesh, 300, 1, std::vector<Vec3>(4, Vec3(1, 1, 1)));
  AddElement(mesh, 301, 1, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}});
  absl::StatusOr<MeshQuality> q = EvaluateMesh(mesh, nullptr, Thresholds());
  ASSERT_TRUE(q.ok()) << q.status();
  for (const MetricSummary& s : q->report.metrics) {
    EXPECT_TRUE(std::isfinite(s.min) && std::isfinite(s.max) && std::isfinite(s.mean))
        << MetricName(s.metric);
    EXPECT_TRUE(std::isfinite(s.histogram.lo) && std::isfinite(s.histogram.hi));
  }
  EXPECT_EQ(Summary(q->report, Metric::kTaper).max, kDegenerateValue);
  EXPECT_EQ(Summary(q->report, Metric::kAspectRatio).max, kDegenerateValue);
  EXPECT_EQ(Summary(q->report, Metric::kMinEdgeLength).min, 0.0);
  EXPECT_EQ(Summary(q->report, Metric::kScaledJacobian).failing, 2);
}

TEST(EvaluateMesh, EmptyMeshAndSingleValueHistogram) {
  absl::StatusOr<MeshQuality> empty = EvaluateMesh(ShellMesh(), nullptr, Thresholds(), 3);
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->report.elements, 0);
  for (const MetricSummary& s : empty->report.metrics) {
    EXPECT_EQ(s.count, 0);
    EXPECT_EQ(s.min, 0.0);
    EXPECT_EQ(s.failing, 0);
    EXPECT_THAT(s.histogram.counts, ::testing::ElementsAre(0, 0, 0));
  }
  ShellMesh one;
  AddElement(one, 1, 1, {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  AddElement(one, 2, 1, {{5, 0, 0}, {6, 0, 0}, {6, 1, 0}, {5, 1, 0}});
  absl::StatusOr<MeshQuality> q = EvaluateMesh(one, nullptr, Thresholds(), 3);
  ASSERT_TRUE(q.ok());
  EXPECT_THAT(Summary(q->report, Metric::kSkew).histogram.counts,
              ::testing::ElementsAre(2, 0, 0));
  // histogram_bins < 1 is treated as one bin.
  absl::StatusOr<MeshQuality> zero_bins = EvaluateMesh(one, nullptr, Thresholds(), 0);
  ASSERT_TRUE(zero_bins.ok());
  EXPECT_THAT(Summary(zero_bins->report, Metric::kSkew).histogram.counts,
              ::testing::ElementsAre(2));
}

TEST(EvaluateMesh, BadInputIsAnErrorNamingTheElement) {
  Brep brep;
  AddFace(brep, 1, GridFacets(0, 0, 1, 2, [](double, double) { return 0.0; }));
  {
    ShellMesh mesh = SmallMesh();
    mesh.element_face[3] = 77;
    absl::StatusOr<MeshQuality> q = EvaluateMesh(mesh, &brep, Thresholds());
    ASSERT_FALSE(q.ok());
    EXPECT_THAT(q.status().message(), HasSubstr("element 103"));
    EXPECT_THAT(q.status().message(), HasSubstr("face tag 77"));
    EXPECT_TRUE(EvaluateMesh(mesh, nullptr, Thresholds()).ok());  // face tags need a geometry
  }
  {
    ShellMesh mesh = SmallMesh();
    mesh.element_nodes[2][1] = 1000;
    absl::StatusOr<MeshQuality> q = EvaluateMesh(mesh, nullptr, Thresholds());
    ASSERT_FALSE(q.ok());
    EXPECT_EQ(q.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(q.status().message(), HasSubstr("element 102"));
  }
  {
    ShellMesh mesh = SmallMesh();
    mesh.xyz[mesh.element_nodes[1][2]].y() = std::numeric_limits<double>::quiet_NaN();
    absl::StatusOr<MeshQuality> q = EvaluateMesh(mesh, &brep, Thresholds());
    ASSERT_FALSE(q.ok());
    EXPECT_THAT(q.status().message(), HasSubstr("element 101"));
    EXPECT_THAT(q.status().message(), HasSubstr("non-finite"));
  }
  {
    ShellMesh mesh = SmallMesh();
    mesh.element_face.pop_back();
    EXPECT_FALSE(EvaluateMesh(mesh, nullptr, Thresholds()).ok());
  }
}

}  // namespace
}  // namespace shellsmooth::quality

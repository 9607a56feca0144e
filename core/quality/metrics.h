// Element quality metrics (DESIGN §5 and §12; definitions and reference values in
// ../shared/METRICS.md). Every metric is a pure function of an element's corner coordinates.
//
// Conventions (DESIGN §12, exactly): A,B,C,D = quad corners in file order; n̂ = (AC×BD)/|AC×BD|
// the quad's diagonal normal; n_ref = the reference normal that decides signs (from the
// geometry when available — see reference_normals.h — else n̂ for quads, the triangle's own
// normal for triangles). Angles in degrees, lengths in model units.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>

#include "core/common/types.h"

namespace shellsmooth::quality {

enum class Metric : int {
  kDistortion = 0,   // Lee–Lo, 1 ideal, <= 0 degenerate/inverted; fails below threshold
  kTaper,            // NX taper (quads only), 0 ideal; fails above
  kSkew,             // NX skew (quads only), degrees, 90 ideal; fails below
  kWarp,             // NX warp (quads only), 0 ideal; fails above
  kMinAngle,         // degrees; fails below
  kMaxAngle,         // degrees; fails above
  kAspectRatio,      // longest / shortest edge, 1 ideal; fails above
  kScaledJacobian,   // Verdict, 1 ideal; fails below
  kMinEdgeLength,    // model units; fails below
};
inline constexpr int kNumMetrics = 9;
inline constexpr std::array<Metric, kNumMetrics> kAllMetrics = {
    Metric::kDistortion, Metric::kTaper,       Metric::kSkew,
    Metric::kWarp,       Metric::kMinAngle,    Metric::kMaxAngle,
    Metric::kAspectRatio, Metric::kScaledJacobian, Metric::kMinEdgeLength};

// Which way is good: a metric "fails" when it is worse than its threshold.
enum class Direction { kHigherIsBetter, kLowerIsBetter };

std::string_view MetricName(Metric m);  // "distortion", "taper", ... as in the JSON schema
std::optional<Metric> MetricFromName(std::string_view name);
Direction MetricDirection(Metric m);
bool AppliesToTriangles(Metric m);  // taper, skew, warp are quad-only

// Corners of one element: 3 (triangle) or 4 (quad) points.
using Corners = std::span<const Vec3>;

// Individual metrics. `n_ref` is a unit reference normal (see header comment). Quad-only
// metrics require corners.size() == 4. Degenerate elements follow DESIGN §12 (never NaN/Inf).
double Distortion(Corners p, const Vec3& n_ref);
double Taper(Corners p);
double Skew(Corners p);
double Warp(Corners p);
double MinAngle(Corners p, const Vec3& n_ref);
double MaxAngle(Corners p, const Vec3& n_ref);
double AspectRatio(Corners p);
double ScaledJacobian(Corners p);
double MinEdgeLength(Corners p);

// The default reference normal when no geometry is given: n̂ for a quad, the triangle normal.
// Zero vector for a fully degenerate element.
Vec3 DefaultReferenceNormal(Corners p);

// True when the element is inverted with respect to `n_ref` (DESIGN §12 "inverted").
bool IsInverted(Corners p, const Vec3& n_ref);

// All metrics of one element. Metrics that do not apply (quad-only on a triangle) are NaN in
// `values` and `applies[m]` is false.
struct ElementMetrics {
  std::array<double, kNumMetrics> values{};
  std::array<bool, kNumMetrics> applies{};
  bool inverted = false;  // only meaningful when n_ref came from the geometry
  double operator[](Metric m) const { return values[static_cast<int>(m)]; }
};
ElementMetrics EvaluateElement(Corners p, const Vec3& n_ref);

}  // namespace shellsmooth::quality

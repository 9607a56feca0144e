#include "core/smooth/hermite_lift.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"

namespace shellsmooth {

namespace {

absl::Status CheckPolyline(std::span<const Vec3> polyline, bool closed,
                           const HermiteLiftOptions& options) {
  if (!(options.corner_angle_deg >= 0.0 && options.corner_angle_deg <= 180.0)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "hermite lift: corner_angle_deg must be in [0, 180], got ", options.corner_angle_deg));
  }
  if (options.deviation_samples < 1) {
    return absl::InvalidArgumentError("hermite lift: deviation_samples must be >= 1");
  }
  const size_t m = polyline.size();
  if (m < 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("hermite lift: polyline has ", m, " vertices, need at least 2"));
  }
  for (size_t k = 0; k < m; ++k) {
    if (!polyline[k].allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("hermite lift: polyline vertex ", k, " is not finite"));
    }
  }
  if (closed) {
    if (m < 4) {
      return absl::InvalidArgumentError(absl::StrCat(
          "hermite lift: closed polyline has ", m, " vertices, need at least 4 (first repeated)"));
    }
    if (polyline.front() != polyline.back()) {
      return absl::InvalidArgumentError(
          "hermite lift: closed polyline must repeat its first vertex at the end");
    }
  }
  return absl::OkStatus();
}

// Segments around the vertices of a polyline of `segments` segments: before / after vertex v
// (-1 if none; a closed polyline wraps).
struct SegmentsAround {
  size_t segments;
  bool closed;
  int64_t Before(size_t v) const {
    if (v > 0) return static_cast<int64_t>(v) - 1;
    return closed ? static_cast<int64_t>(segments) - 1 : -1;
  }
  int64_t After(size_t v) const {
    if (v < segments) return static_cast<int64_t>(v);
    return closed ? 0 : -1;
  }
};

// Corner flags of the m vertices (interior angle below corner_angle_deg; open ends).
std::vector<uint8_t> CornerFlags(const std::vector<Vec3>& dir, const SegmentsAround& around,
                                 size_t m, double corner_angle_deg) {
  const double cos_corner = std::cos(corner_angle_deg * std::numbers::pi / 180.0);
  std::vector<uint8_t> corner(m, 0);
  for (size_t v = 0; v < m; ++v) {
    const int64_t a = around.Before(v);
    const int64_t b = around.After(v);
    if (a < 0 || b < 0) {
      corner[v] = 1;
      continue;
    }
    // Interior angle between −δ_a and δ_b: cos = −δ_a·δ_b; corner when angle < limit.
    const double cos_angle = -dir[static_cast<size_t>(a)].dot(dir[static_cast<size_t>(b)]);
    if (cos_angle > cos_corner) corner[v] = 1;
  }
  return corner;
}

}  // namespace

absl::StatusOr<HermiteCurve> HermiteCurve::Create(std::span<const Vec3> polyline, bool closed,
                                                  const HermiteLiftOptions& options) {
  RETURN_IF_ERROR(CheckPolyline(polyline, closed, options));
  const size_t m = polyline.size();
  HermiteCurve curve;
  curve.deviation_samples_ = options.deviation_samples;
  curve.points_.assign(polyline.begin(), polyline.end());
  const size_t segments = m - 1;
  std::vector<Vec3> dir(segments);
  curve.length_.resize(segments);
  for (size_t k = 0; k < segments; ++k) {
    const Vec3 d = polyline[k + 1] - polyline[k];
    const double l = d.norm();
    if (!(l > 0.0)) {
      return absl::InvalidArgumentError(absl::StrCat("hermite lift: polyline segment ", k,
                                                     " has zero length (vertices ", k, " and ",
                                                     k + 1, " coincide)"));
    }
    curve.length_[k] = l;
    dir[k] = d / l;
  }
  const SegmentsAround around{segments, closed};
  auto seg_before = [&](size_t v) { return around.Before(v); };
  auto seg_after = [&](size_t v) { return around.After(v); };
  curve.corner_ = CornerFlags(dir, around, m, options.corner_angle_deg);
  auto bessel = [&](size_t v) {
    const size_t a = static_cast<size_t>(seg_before(v));
    const size_t b = static_cast<size_t>(seg_after(v));
    const double la = curve.length_[a];
    const double lb = curve.length_[b];
    return Vec3((lb * dir[a] + la * dir[b]) / (la + lb));
  };
  curve.d_start_.resize(segments);
  curve.d_end_.resize(segments);
  for (size_t k = 0; k < segments; ++k) {
    const double lk = curve.length_[k];
    // Start of segment k (vertex k).
    if (!curve.corner_[k]) {
      curve.d_start_[k] = bessel(k);
    } else {
      const int64_t next = seg_after(k + 1);
      if (next >= 0 && !curve.corner_[k + 1]) {
        const size_t nk = static_cast<size_t>(next);
        curve.d_start_[k] = dir[k] + lk * (dir[k] - dir[nk]) / (lk + curve.length_[nk]);
      } else {
        curve.d_start_[k] = dir[k];
      }
    }
    // End of segment k (vertex k+1).
    if (!curve.corner_[k + 1]) {
      curve.d_end_[k] = bessel(k + 1);
    } else {
      const int64_t prev = seg_before(k);
      if (prev >= 0 && !curve.corner_[k]) {
        const size_t pk = static_cast<size_t>(prev);
        curve.d_end_[k] = dir[k] + lk * (dir[k] - dir[pk]) / (curve.length_[pk] + lk);
      } else {
        curve.d_end_[k] = dir[k];
      }
    }
  }
  return curve;
}

Vec3 HermiteCurve::Evaluate(int32_t segment, double tau) const {
  const size_t k = static_cast<size_t>(segment);
  const double t2 = tau * tau;
  const double t3 = t2 * tau;
  const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
  const double h10 = t3 - 2.0 * t2 + tau;
  const double h01 = -2.0 * t3 + 3.0 * t2;
  const double h11 = t3 - t2;
  const double l = length_[k];
  return h00 * points_[k] + h10 * l * d_start_[k] + h01 * points_[k + 1] + h11 * l * d_end_[k];
}

absl::StatusOr<Vec3> HermiteCurve::Lift(PolylineLocation location) const {
  if (location.segment < 0 || location.segment >= num_segments()) {
    return absl::InvalidArgumentError(absl::StrCat("hermite lift: segment ", location.segment,
                                                   " out of range [0, ", num_segments(), ")"));
  }
  constexpr double kTauTolerance = 1e-9;
  if (!std::isfinite(location.tau) || location.tau < -kTauTolerance ||
      location.tau > 1.0 + kTauTolerance) {
    return absl::InvalidArgumentError(absl::StrCat("hermite lift: parameter tau = ", location.tau,
                                                   " on segment ", location.segment,
                                                   " is outside [0, 1]"));
  }
  return Evaluate(location.segment, std::clamp(location.tau, 0.0, 1.0));
}

HermiteDeviation HermiteCurve::MaxDeviationFromPolyline() const {
  HermiteDeviation out;
  for (int32_t k = 0; k < num_segments(); ++k) {
    const size_t kk = static_cast<size_t>(k);
    for (int i = 1; i < deviation_samples_; ++i) {
      const double tau = static_cast<double>(i) / deviation_samples_;
      const Vec3 linear = (1.0 - tau) * points_[kk] + tau * points_[kk + 1];
      const double d = (Evaluate(k, tau) - linear).norm();
      if (d > out.max_deviation) {
        out.max_deviation = d;
        out.segment = k;
      }
    }
  }
  return out;
}

absl::StatusOr<Vec3> HermiteLift(std::span<const Vec3> polyline, bool closed,
                                 PolylineLocation location, const HermiteLiftOptions& options) {
  ASSIGN_OR_RETURN(HermiteCurve curve, HermiteCurve::Create(polyline, closed, options));
  return curve.Lift(location);
}

}  // namespace shellsmooth

// The objective of the local stage (core/optimise/local_smoother.h, "Objective"): the badness
// b ≥ 0 of an element's target value, the three objectives minimised per node (Σ b², max b,
// the count objective) and the soft objective of the repair moves. Internal to core/optimise.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "core/common/stopwatch.h"
#include "core/optimise/local_smoother.h"
#include "core/quality/metrics.h"

namespace shellsmooth::local_smoothing {

// Value of a refused candidate (extreme barrier).
inline constexpr double kBarrier = 1e30;
// Count objective: weight of one failing one-ring element, and of Σ b² (tie-breaker).
inline constexpr double kCountWeight = 1e4;
inline constexpr double kCountSumWeight = 1e-3;
// Repair moves: cost of one refused element in the soft objective (above any count term).
inline constexpr double kRepairPenalty = 1e6;
// The element a repair move makes pass weighs this many refused elements.
inline constexpr double kMustPassWeight = 100.0;

// Which objective the single-node moves minimise: Σ b² (eq. 16), max b (eq. 17), or the count
// objective 1e4 · failing + Σ_failing (b − b_threshold) + 1e-3 · Σ b².
enum class Objective { kSum, kWorst, kCount };

using Clock = std::chrono::steady_clock;

// Whether metric m applies to an element of `corners` corners.
inline bool Applies(quality::Metric m, int corners) {
  return corners == 4 || quality::AppliesToTriangles(m);
}

// Corner count of an element (3 or 4) from its node indices (-1 for the 4th of a triangle).
inline int Corners(const std::array<int32_t, 4>& en) { return en[3] >= 0 ? 4 : 3; }

// Badness b ≥ 0 of target value v on an element of `corners` corners (see local_smoother.h):
// v − ideal for a lower-is-better target, ideal − v for a higher-is-better one;
// threshold / v for min_edge_length.
inline double Badness(const MetricBound& target, double v, int corners) {
  using quality::Metric;
  const bool lower_better =
      quality::MetricDirection(target.metric) == quality::Direction::kLowerIsBetter;
  double ideal = 0.0;
  switch (target.metric) {
    case Metric::kTaper:
    case Metric::kWarp:
      ideal = 0.0;
      break;
    case Metric::kAspectRatio:
    case Metric::kDistortion:
    case Metric::kScaledJacobian:
      ideal = 1.0;
      break;
    case Metric::kSkew:
      ideal = 90.0;
      break;
    case Metric::kMinAngle:
    case Metric::kMaxAngle:
      ideal = corners == 4 ? 90.0 : 60.0;
      break;
    case Metric::kMinEdgeLength:
      return std::abs(target.value) / std::max(v, 1e-300);
  }
  return lower_better ? v - ideal : ideal - v;
}

// One element against the stage's target (Smoother::TargetOf): whether the target applies and
// holds, its badness b (a single target: Badness; a criteria set: the element's quality index
// QI_e, core/quality/criteria.h), and when failing its excess over the threshold (a single
// target: b − b_threshold; a set: Σ over the failing criteria of weight × (penalty − 1)) and that
// excess relative to the threshold's badness (a set: the excess itself).
struct TargetState {
  bool applies = false, holds = true;
  double badness = 0.0, excess = 0.0, relative_excess = 0.0;
};

// Whether a move from objective value f_old to f_new is accepted: f_new not refused and lower
// by more than a relative 1e-9.
inline bool Accept(double f_new, double f_old) {
  return f_new < kBarrier && f_new < f_old - 1e-9 * std::abs(f_old);
}

// Terms of the soft objective of the repair moves, summed over elements: refused elements
// (count, plus weights of the must-pass element), their relative violations, and the count
// objective's failing count, excess over the threshold and Σ b².
struct SoftTerms {
  double refused = 0.0, violation = 0.0, excess = 0.0, sum = 0.0;
  int failing = 0;
  // Adds (sign = 1) or removes (sign = -1) the terms of o.
  void Add(const SoftTerms& o, double sign) {
    refused += sign * o.refused;
    violation += sign * o.violation;
    excess += sign * o.excess;
    sum += sign * o.sum;
    failing += sign > 0 ? o.failing : -o.failing;
  }
};

// Value of the soft objective: kRepairPenalty × (refused + violation) + the count objective.
double SoftValue(const SoftTerms& t);

}  // namespace shellsmooth::local_smoothing

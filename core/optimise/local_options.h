// Options of the local optimisation stage (paper §5, Algorithms 2–3; docs/algorithms.md §7):
// each field's default and valid range are written here and checked by
// ValidateLocalSmoothOptions, the one rule for the CLI, the gRPC service and the C++ API.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "core/geometry/move_limit.h"
#include "core/quality/criteria.h"
#include "core/quality/edge_floor.h"
#include "core/quality/metric_bound.h"
#include "core/quality/quality_floors.h"

namespace shellsmooth {

// Largest accepted `iterations`.
inline constexpr int kMaxLocalIterations = 1000;
// Most constraints a local run takes.
inline constexpr int kMaxLocalConstraints = 32;

struct LocalSmoothOptions {
  // The metric bound failing elements are optimised towards (finite value).
  MetricBound target{quality::Metric::kTaper, MetricBound::Comparison::kLess, 0.5};
  // A quality criteria set (core/quality/criteria.h; docs/algorithms.md §7.12) in place of
  // `target`: set, an element fails when it fails any criterion, the objectives are those of
  // the set's quality index, and every criterion an element meets is a bound no move may break
  // (as `constraints`, which stay in force too). Unset: the single `target`.
  std::optional<quality::CriteriaSet> criteria;
  // Bounds no move may break where they held (at most kMaxLocalConstraints, finite values).
  // Default: min and max angle of the paper's Table 3 (its min edge length has no scale-free
  // default; see min_edge_ratio).
  std::vector<MetricBound> constraints = {
      {quality::Metric::kMinAngle, MetricBound::Comparison::kGreater, 30.0},
      {quality::Metric::kMaxAngle, MetricBound::Comparison::kLess, 150.0}};
  int iterations = 12;  // n_max of Algorithm 2 (at most), in [1, kMaxLocalIterations]
  // The shortest-edge floor (core/quality/edge_floor.h) against reference_min_edge[e] when given,
  // else against the stage's input. SmoothMesh sets it from SmoothOptions::min_edge_ratio (and
  // the reference to the input mesh's for stage both); set it here only when calling
  // RunLocalSmoothing directly.
  double min_edge_ratio = kDefaultMinEdgeRatio;
  std::vector<double> reference_min_edge;  // per element (model units), or empty
  // Nodes no move of the stage touches (single-node, joint and repair moves; indices into the
  // mesh's nodes, each in [0, #nodes)). SmoothMesh sets it from SmoothOptions::fixed_nodes.
  std::vector<int32_t> fixed_nodes;
  // Also refuse a move that makes an element worse in a constraint it already fails (by more
  // than a relative 1e-9). Off by default: only the constraints that held are protected
  // (docs/algorithms.md §7.7).
  bool constraints_never_worse = false;
  // Extremes never worse (core/quality/quality_floors.h): refuse every candidate that takes a
  // one-ring element below its ElementFloors (FloorsOf `floors` and the element's state before
  // the move). API only (SmoothOptions::local carries it).
  bool keep_extremes = true;
  // The mesh-wide floors (no value NaN; ±infinity: no floor); unset: the extremes of the stage's
  // input. SmoothMesh sets them, when unset, from the job's input mesh, so that for stage both
  // the two stages together keep the input's extremes.
  std::optional<quality::QualityFloors> floors;
  // The move limit (core/geometry/move_limit.h), built from the job's input and its binding
  // (for stage both: the global stage's start, not its output); null: none. Every candidate that
  // puts a moved node beyond its limit is refused. Set by SmoothMesh from
  // SmoothOptions::max_move; API callers of the stage build their own.
  std::shared_ptr<const MoveLimit> move_limit;
};

// OK when every field is in the range written above; else InvalidArgument naming the field and
// its value.
absl::Status ValidateLocalSmoothOptions(const LocalSmoothOptions& options);

}  // namespace shellsmooth

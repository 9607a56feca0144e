// Options of the global smoothing stage (paper §4, Algorithm 1; docs/algorithms.md §6): each
// field's default and valid range are written here and checked by ValidateGlobalSmoothOptions,
// the one rule for the CLI, the gRPC service and the C++ API.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/status.h"
#include "core/geometry/move_limit.h"
#include "core/quality/edge_floor.h"
#include "core/smooth/edge_smoother.h"
#include "core/smooth/face_smoother.h"

namespace shellsmooth {

enum class SmoothScheme { kLocal, kGlobal };  // Gauss–Seidel node by node / one sparse system

// Largest accepted `iterations`.
inline constexpr int kMaxGlobalIterations = 1000;

struct GlobalSmoothOptions {
  // Both schemes end every stage valid (the global one by backtracking and the stage repairs);
  // the global one is the default (docs/benchmarks.md "Scheme").
  SmoothScheme scheme = SmoothScheme::kGlobal;
  // Algorithm 1 outer iterations (at most; the stage stops earlier when converged), in
  // [1, kMaxGlobalIterations].
  int iterations = 10;
  // A curve / face is converged when its largest node move in the last iteration is below this
  // fraction of the local element size, in (0, 1) (paper: 4 %).
  double convergence = 0.04;
  // Edge nodes with angle prev–node–next below this stay fixed; degrees, in (0, 180].
  double theta_max_deg = 80.0;
  double beta = 0.0005;    // relative regularisation of the edge Laplacian (paper Eq. 1), >= 0
  KnuppWeights principle;  // face variational principle: finite weights >= 0, not all zero
  // Element sizes the face principle aims for (core/smooth/face_smoother.h SizeField;
  // docs/algorithms.md §2.6): kInput = the stage input's, smoothed (a graded mesh stays graded);
  // kUniform = Knupp's principles as published (equal sizes; flattens a grading).
  SizeField size_field = SizeField::kUniform;
  // Face smoothing subset: nodes within `layers` (>= 0) element layers of the face's edges (0 =
  // all interior nodes), or within `distance` (model units, >= 0, 0 = unused) of them.
  int layers = 0;
  double distance = 0.0;
  bool hermite_lift = true;  // lift edge nodes onto the cubic Hermite curve at the end
  // Refuse moves that make an element's shortest edge shorter than this (model units, >= 0;
  // 0 = off; an element whose input edge is already shorter keeps at least its input length).
  double min_edge_length = 0.0;
  // The shortest-edge floor (core/quality/edge_floor.h). SmoothMesh sets it from
  // SmoothOptions::min_edge_ratio; set it here only when calling RunGlobalSmoothing directly.
  double min_edge_ratio = kDefaultMinEdgeRatio;
  // Nodes the stage never moves (indices into the mesh's nodes, each in [0, #nodes)): the edge
  // stage locks them like vertex nodes, the face stage holds them like fan apexes, so that the
  // repairs, the extrapolation and the Hermite lift leave them too. SmoothMesh sets it from
  // SmoothOptions::fixed_nodes.
  std::vector<int32_t> fixed_nodes;
  // Edge-stage Laplacian weights (neighbours: all element-edge neighbours, face nodes fixed):
  // α = 1, capped by the paper's 1/ℓ0² fall-off beyond √2 × the chain spacing
  // (docs/algorithms.md §3.5).
  EdgeWeights edge_weights = EdgeWeights::kCappedInverseSquare;
  // Edge stage: anticipated following γ ∈ [0, 1) of the face nodes (EdgeSmoothOptions::
  // face_follow; same fixed point). 0 = the paper's scheme. API only.
  double edge_face_follow = 0.0;
  // Edge stage: largest Aitken extrapolation factor of a chain whose steps in two consecutive
  // iterations point the same way (>= 0, 0 = off; docs/algorithms.md §6.5). Same fixed point.
  // API only.
  double edge_extrapolation = 4.0;
  // Face stage: Picard iterations of SmoothFace per outer iteration, >= 0.
  int face_picard_iterations = 10;
  // Face stage: a face node with more incident elements than this (a fan apex) stays where it
  // is (>= 0, 0 = no limit; docs/algorithms.md §6.7).
  int max_face_node_valence = 12;
  // Extremes never worse (core/quality/quality_floors.h): refuse every move that takes an
  // element it touches below its ElementFloors (the stage input's extremes and the 0.05 scaled
  // Jacobian rule). Off: only the distortion floor holds (as before the rule). API only
  // (SmoothOptions::global carries it).
  bool keep_extremes = true;
  // The move limit (core/geometry/move_limit.h), built from the job's input and its binding;
  // null: none. Every curve-node move is clamped along its curve and every face-node move back
  // along its uv step to stay within it, and the stage repairs refuse a node beyond it. Set by
  // SmoothMesh from SmoothOptions::max_move; API callers of the stage build their own.
  std::shared_ptr<const MoveLimit> move_limit;
};

// OK when every field is in the range written above; else InvalidArgument naming the field and
// its value.
absl::Status ValidateGlobalSmoothOptions(const GlobalSmoothOptions& options);

}  // namespace shellsmooth

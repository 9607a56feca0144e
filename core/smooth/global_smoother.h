// Global smoothing driver (paper §4, Algorithm 1; docs/algorithms.md §6, with the edge stage of §3
// and the face stage of §2): outer iterations of
//   1. tangent-constrained Laplacian smoothing of the nodes on geometry edges (EdgeSmoother),
//   2. projection of every moved edge node back onto its curve polyline (CurveLocator::
//      ClosestNear around the node's previous segment, jump tolerance = local element size),
//      keeping the order of the nodes along the curve; then, on a chain whose arc-length
//      steps point the same way as in the previous iteration, an Aitken extrapolation of the
//      step (GlobalSmoothOptions::edge_extrapolation; not in the paper — it shortens the slow
//      tail of the coupled edge/face iteration on long curves, same fixed point),
//   3. (uv of edge nodes on the adjacent faces follow from their new curve locations),
//   4. Knupp variational smoothing of every active face in uv (SmoothFace, faces in parallel
//      with oneTBB; face nodes with more than GlobalSmoothOptions::max_face_node_valence
//      elements — fan apexes — held), moved face nodes mapped back to 3D through the face's
//      UvLocator,
//   5. per-curve / per-face convergence: the largest node move of the iteration is below
//      `convergence` × local element size (input mesh: for a curve node its spacing along the
//      curve, the mean of its two chain edges; for a face node the mean length of its element
//      edges),
// and, after the last iteration, 6. the optional cubic Hermite lift of the edge nodes.
//
// Valid in, valid out: an element that is valid on input (not inverted in 3D against its
// reference normal, positive signed area in its face's uv for every corner triangle that has
// a face node — see InvalidElements) stays valid. The edge smoother's
// validity callback refuses moves that invert an incident element in 3D; after every stage the
// nodes of any element that became invalid (3D or uv), and the nodes of any pair of consecutive
// curve nodes whose order along the curve flipped, are restored to their positions before the
// stage, until no such element / pair remains (this always terminates: the state before the
// stage was valid). The Hermite lift is undone node by node for elements it would invert, and
// is capped at 0.5 % of the node's shortest element edge (half MeshBinding's default location
// tolerance), so a lifted output mesh can be bound and smoothed again. Every trial move and
// every repair applies one rule besides (Driver::Accepts3d): no element's distortion drops below
// min(its input value, the input minimum) and no element's shortest edge below
// GlobalSmoothOptions::min_edge_ratio (SmoothOptions::min_edge_ratio) of its input length.
//
// Edge weights (GlobalSmoothOptions::edge_weights): the paper's α = 1/ℓ0² keeps uneven spacing
// and converges slowly; α = 1 smooths better but lets a long sliver or fan triangle pull every
// chain node it touches toward its far corner (clusters of nodes next to fans). The default is
// therefore α = 1 capped by the paper's fall-off, min(1, 2 h_i h_j / ℓ0²)
// (EdgeWeights::kCappedInverseSquare; docs/algorithms.md §3.5, measurements in
// docs/benchmarks.md "Edge weights").
//
// Edge solver: the global edge scheme uses Eigen's simplicial LDLᵀ (symbolic factorisation kept
// between iterations) rather than SuperLU, which spends its time allocating workspace per call
// (edge_smoother.h; docs/benchmarks.md "Edge-stage solver").
#pragma once

#include <chrono>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/cancellation.h"
#include "core/common/progress.h"
#include "core/geometry/mesh_binding.h"
#include "core/mesh/shell_mesh.h"
#include "core/quality/quality_report.h"
#include "core/smooth/global_options.h"

namespace shellsmooth {

struct GlobalSmoothStats {
  int iterations = 0;
  std::string stop_reason;  // "converged", "max_iterations"
  double t_edge = 0.0, t_face = 0.0, t_proj = 0.0;  // seconds (Table 2)
  int n_edge = 0;  // distinct edge nodes the edge smoother may move (first iteration)
  int n_face = 0;  // face nodes the face smoother may move (first iteration)
  double max_lift_deviation = 0.0;  // largest |lifted − polyline point| of an edge node
  int lift_undone = 0;              // edge nodes whose lift was undone to keep elements valid
  int restored_nodes = 0;           // node moves undone by the stage repairs (all iterations)
  int held_face_nodes = 0;          // face nodes above GlobalSmoothOptions::max_face_node_valence
  int face_errors = 0;              // face-stage calls that failed (face left unchanged)
  std::string first_face_error;     // message of the first, naming the face
  std::vector<ProgressEvent> events;  // one per iteration
};

// Runs Algorithm 1 on `mesh` (positions updated in place; connectivity, tags, classification
// untouched) bound by `binding` (locations updated in place). `reference_normals`: #E unit
// normals (quality::ComputeReferenceNormals). `start`: the job's start time for
// ProgressEvent::elapsed_s. Errors: InvalidArgument for inconsistent sizes / options (named),
// the edge smoother's errors, CANCELLED when `cancel` fires (mesh then holds the valid state of
// the last completed stage).
absl::StatusOr<GlobalSmoothStats> RunGlobalSmoothing(
    ShellMesh& mesh, MeshBinding& binding, const GlobalSmoothOptions& options,
    const quality::Thresholds& thresholds, std::span<const Vec3> reference_normals,
    const ProgressSink& progress, const CancellationToken* cancel,
    std::chrono::steady_clock::time_point start);

// Elements of `mesh` that are inverted in 3D (quality::IsInverted against reference_normals)
// or have a non-positive signed area in their face's uv (per binding's patches) for a corner
// triangle (prev, corner, next; a triangle element: itself) that has at least one face node.
// Corner triangles made only of boundary nodes (curves / vertices) are not checked in uv: their
// uv shape is fixed by the boundary polygon and often degenerate (three nodes on a curve that
// is straight in uv, a 180° corner; a triangle with all corners on the boundary), so the sign
// of their area is rounding noise that changes when the nodes are re-located (MeshBinding::
// Bind on the output); for them only the 3D check counts. For the final valid-out assertion
// and the tests.
std::vector<int32_t> InvalidElements(const ShellMesh& mesh, const MeshBinding& binding,
                                     std::span<const Vec3> reference_normals);

}  // namespace shellsmooth

// The whole smoothing job (docs/architecture.md "What flows between them"; docs/algorithms.md §6,
// §7): global smoothing (paper §4, Algorithm 1) and/or local optimisation smoothing (paper §5,
// Algorithms 2–3) of a shell mesh on a prepared geometry, with progress reported through a callback
// and cancellation through a token. This is the single entry point the CLI (in-process) and the
// server (jobs) call; it knows nothing of gRPC.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/cancellation.h"
#include "core/geometry/classify_by_projection.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/quality/quality_report.h"
#include "core/smooth/edge_smoother.h"
#include "core/smooth/face_smoother.h"

namespace shellsmooth {

enum class SmoothStage { kGlobal, kLocal, kBoth };
enum class SmoothScheme { kLocal, kGlobal };  // Gauss–Seidel node by node / one sparse system

// A bound on a quality metric: metric < value (kLess) or metric > value (kGreater) must hold.
struct MetricBound {
  quality::Metric metric = quality::Metric::kTaper;
  enum class Comparison { kLess, kGreater } comparison = Comparison::kLess;
  double value = 0.5;
  bool Holds(double v) const { return comparison == Comparison::kLess ? v < value : v > value; }
};

struct GlobalSmoothOptions {
  // The paper recommends the local scheme for body panels because each of its moves is checked;
  // here both schemes end every stage valid (the global one by backtracking and the stage
  // repairs), and the global one is faster with equal or better results (docs/benchmarks.md
  // "Scheme"). Hence the default.
  SmoothScheme scheme = SmoothScheme::kGlobal;
  int max_iterations = 10;                     // Algorithm 1 outer iterations
  // A curve / face is converged when its largest node move in the last iteration is below this
  // fraction of the local element size (paper: 4 %).
  double convergence = 0.04;
  double theta_max_deg = 80.0;  // edge nodes with angle prev–node–next below this stay fixed
  double beta = 0.0005;         // relative regularisation of the edge Laplacian (paper Eq. 1)
  KnuppWeights principle;       // face variational principle (default 1 / 0.01 / 0.01)
  // Face smoothing subset: nodes within `layers` element layers of the face's edges (0 = all
  // interior nodes), or within `distance` (model units, 0 = unused) of them.
  int layers = 0;
  double distance = 0.0;
  bool hermite_lift = true;  // lift edge nodes onto the cubic Hermite curve at the end
  // Refuse moves that make an element's shortest edge shorter than this (model units; 0 = off;
  // an element whose input edge is already shorter keeps at least its input length).
  double min_edge_length = 0.0;
  // Refuse moves that make an element's shortest edge shorter than this fraction of its input
  // shortest edge (scale free; in [0, 1), 0 = off). Without it two curve nodes can slide together
  // although no element inverts (docs/benchmarks.md "Shortest-edge floor").
  double min_edge_ratio = 0.1;
  // Edge-stage Laplacian weights (neighbours: all element-edge neighbours, face nodes fixed).
  // Default: α = 1 for ordinary neighbours, the paper's 1/ℓ0² fall-off for edges longer than
  // √2 × the chain spacing (kCappedInverseSquare). Plain α = 1 beats the paper's 1/ℓ0², which
  // keeps uneven spacing and converges slowly, but lets sliver and fan triangles cluster chain
  // nodes (global_smoother.h; docs/benchmarks.md "Edge weights").
  EdgeWeights edge_weights = EdgeWeights::kCappedInverseSquare;
  // Edge stage: anticipated following γ ∈ [0, 1) of the face nodes (EdgeSmoothOptions::
  // face_follow; same fixed point, a faster outer iteration on some long curves). Default 0, the
  // paper's scheme: γ > 0 slowed convergence on other cases (docs/benchmarks.md "Edge
  // face-follow"). API only.
  double edge_face_follow = 0.0;
  // Edge stage: largest Aitken extrapolation factor of a chain whose steps in two consecutive
  // iterations point the same way (≥ 0, 0 = off, the paper's plain iteration; see
  // Driver::Extrapolate and docs/algorithms.md §6.5; a chain whose step is below `convergence`
  // is not extrapolated). Same fixed point, fewer iterations (docs/benchmarks.md "Edge
  // extrapolation"). API only.
  double edge_extrapolation = 4.0;
  // Face stage: Picard iterations of SmoothFace per outer iteration.
  int face_picard_iterations = 10;
  // Face stage: a face node with more incident elements than this stays where it is (≥ 0, 0 = no
  // limit). Such a node is a fan apex left by the mesher (regular nodes have 4 quads or 6
  // triangles). Knupp's stencil maps its k elements to equal angles 2π/k, which no position of
  // the one node can approach, so the functional only pulls it to the centroid of its fan: the
  // slivers stay slivers and the adjacent curve nodes are dragged along (docs/algorithms.md §6.7,
  // docs/benchmarks.md "Fan apexes").
  int max_face_node_valence = 12;
};

struct LocalSmoothOptions {
  MetricBound target{quality::Metric::kTaper, MetricBound::Comparison::kLess, 0.5};
  // Default constraints of the paper's Table 3: min and max angle (its min edge length has no
  // scale-free default; see min_edge_ratio).
  std::vector<MetricBound> constraints = {
      {quality::Metric::kMinAngle, MetricBound::Comparison::kGreater, 30.0},
      {quality::Metric::kMaxAngle, MetricBound::Comparison::kLess, 150.0}};
  int max_iterations = 12;  // n_max of Algorithm 2
  // Refuse moves that make an element's shortest edge shorter than this fraction of its
  // reference shortest edge (0 = off), as GlobalSmoothOptions::min_edge_ratio does in the
  // global stage; the reference is reference_min_edge[e] when given (SmoothMesh: the input
  // mesh's, so that both stages together keep the ratio), else the stage's input. Without it the
  // local stage shortens edges of slivers that already fail an angle constraint, which no held
  // constraint protects (docs/benchmarks.md "Shortest-edge floor").
  double min_edge_ratio = 0.1;
  std::vector<double> reference_min_edge;  // per element (model units), or empty
  // Also refuse a move that makes an element worse in a constraint it already fails (by more
  // than a relative 1e-9), so that no constraint metric regresses at all. Off by default: the
  // moves that fix the target often pass through such elements, and the default rule already
  // protects every constraint that held (docs/algorithms.md §7.7; cost: docs/benchmarks.md
  // "Constraints never worse").
  bool constraints_never_worse = false;
};

struct SmoothOptions {
  SmoothStage stage = SmoothStage::kGlobal;
  GlobalSmoothOptions global;
  LocalSmoothOptions local;
  quality::Thresholds thresholds;  // for the before/after quality reports
};

// One row of progress (also the per-iteration rows of the report).
struct ProgressEvent {
  std::string stage;  // "init", "global", "local", "done"
  int iteration = 0;
  int active_curves = 0;
  int active_faces = 0;
  int failing = 0;  // local: elements failing the target; global: distortion below threshold
  double max_move_rel = 0.0;
  double min_distortion = 0.0;
  double mean_distortion = 0.0;
  double elapsed_s = 0.0;
};
using ProgressSink = std::function<void(const ProgressEvent&)>;

// Paper Table 2 / Table 3 figures, seconds.
struct SmoothTimings {
  double t_init = 0.0, t_edge = 0.0, t_face = 0.0, t_proj = 0.0, t_local = 0.0, t_total = 0.0;
  int n_edge = 0, n_face = 0;  // nodes smoothed on edges / faces
  int edge_optimisations = 0, face_optimisations = 0;
  double t_edge_optimisation = 0.0, t_face_optimisation = 0.0;
  int joint_optimisations = 0;        // several nodes of a failing element at once
  double t_joint_optimisation = 0.0;
};

// What the global stage held back or undid; all zero / empty on an unremarkable run.
struct GlobalDiagnostics {
  int held_face_nodes = 0;       // face nodes above max_face_node_valence (fan apexes), never moved
  int restored_nodes = 0;        // node moves undone by the stage repairs (all iterations)
  int lift_undone = 0;           // edge nodes whose Hermite lift was undone to keep elements valid
  int face_errors = 0;           // face-stage calls that failed; such a face keeps its positions
  std::string first_face_error;  // the first of them, naming the face
};

// What the local stage left (element tags of the output mesh; empty when it did not run).
struct LocalDiagnostics {
  std::vector<int64_t> failing_elements;  // failing the local target, ascending index order
  std::vector<int64_t> locked_elements;   // of those, no node move can fix (LockedFailures)
};

struct SmoothResult {
  ShellMesh mesh;  // smoothed; same tags, classification and connectivity as the input
  quality::QualityReport before, after;
  std::vector<ProgressEvent> iterations;
  SmoothTimings timings;
  std::string stop_reason;        // global: "converged", "max_iterations", "cancelled", ""
  std::string local_stop_reason;  // local: "no_failures", "max_iterations", "no_progress", ""
  double max_lift_deviation = 0.0;  // largest distance of a lifted edge node from its polyline
  GlobalDiagnostics global;         // global stage (zero when it did not run)
  LocalDiagnostics local;           // local stage
  // Set when the input carried no classification (Nastran) and was classified by projection
  // on the geometry (ClassifyByProjection); the output mesh still has none.
  std::optional<ProjectionClassification> projection;
};

// Smooths `mesh` on `geometry`. `t_init_s` (the caller's geometry initialisation time, for the
// report) is added to timings.t_init. Errors: bad input naming node/element/entity (mesh not on
// the geometry), CANCELLED when `cancel` fires. A valid input mesh gives a valid output mesh:
// no element inverted (in uv or 3D), every node on its entity, vertex nodes unmoved.
absl::StatusOr<SmoothResult> SmoothMesh(const ShellMesh& mesh,
                                        std::shared_ptr<const PreparedGeometry> geometry,
                                        const SmoothOptions& options,
                                        const ProgressSink& progress = {},
                                        const CancellationToken* cancel = nullptr,
                                        double t_init_s = 0.0);

}  // namespace shellsmooth

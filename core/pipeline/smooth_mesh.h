// The whole smoothing of one mesh (docs/architecture.md "What flows between them";
// docs/algorithms.md §6, §7): binding, the global stage (paper §4, Algorithm 1) and / or the
// local stage (paper §5, Algorithms 2–3), the valid-out check and the quality before / after,
// with progress through a callback and cancellation through a token. RunSmoothingJob
// (core/pipeline/smoothing_job.h) adds reading and geometry preparation around it. No gRPC here.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "core/common/cancellation.h"
#include "core/common/progress.h"
#include "core/geometry/classify_by_projection.h"
#include "core/geometry/move_limit.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/optimise/failure_causes.h"
#include "core/pipeline/smooth_options.h"
#include "core/quality/criteria.h"
#include "core/quality/quality_report.h"

namespace shellsmooth {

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
  // Why each failing element fails (core/optimise/failure_causes.h): (element tag, cause), in
  // failing_elements' order, for those the local stage diagnosed; `undiagnosed` counts the
  // failing elements without a cause (beyond kMaxDiagnosedFailures, or failing only after the
  // final validity pass).
  std::vector<std::pair<int64_t, FailureCause>> causes;
  int undiagnosed = 0;
};

// The mesh against LocalSmoothOptions::criteria (core/quality/criteria.h) on input and output.
struct CriteriaResult {
  quality::CriteriaSummary before, after;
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
  // Set when SmoothOptions::local.criteria is (whatever the stage).
  std::optional<CriteriaResult> criteria;
  // Set when the input carried no classification (Nastran) and was classified by projection
  // on the geometry (ClassifyByProjection); the output mesh still has none.
  std::optional<ProjectionClassification> projection;
  // With SmoothOptions::max_move: the output's largest moves against the limit (within it:
  // worst_ratio <= 1 up to kMoveLimitTolerance). Unset when the limit is off.
  std::optional<MoveSummary> max_move;
};

// Smooths `mesh` on `geometry` with `options` (checked by ValidateSmoothOptions first).
// `t_init_s` (the caller's reading and geometry preparation time, seconds) is added to
// timings.t_init and t_total. Errors: InvalidArgument for invalid options or bad input naming
// node / element / entity (mesh not on the geometry), CANCELLED when `cancel` fires. A valid input
// mesh gives a valid output mesh: no element inverted (in uv or 3D), every node on its entity,
// vertex nodes unmoved, and with max_move every node within its move limit.
absl::StatusOr<SmoothResult> SmoothMesh(const ShellMesh& mesh,
                                        std::shared_ptr<const PreparedGeometry> geometry,
                                        const SmoothOptions& options,
                                        const ProgressSink& progress = {},
                                        const CancellationToken* cancel = nullptr,
                                        double t_init_s = 0.0);

}  // namespace shellsmooth

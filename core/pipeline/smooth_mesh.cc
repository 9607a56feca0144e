#include "core/pipeline/smooth_mesh.h"

#include <algorithm>
#include <array>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/common/stopwatch.h"
#include "core/geometry/mesh_binding.h"
#include "core/quality/metrics.h"
#include "core/quality/reference_normals.h"
#include "core/smooth/global_smoother.h"
#include "core/optimise/local_smoother.h"
#include "core/optimise/locked_failures.h"

namespace shellsmooth {
absl::StatusOr<SmoothResult> SmoothMesh(const ShellMesh& mesh,
                                        std::shared_ptr<const PreparedGeometry> geometry,
                                        const SmoothOptions& options,
                                        const ProgressSink& progress,
                                        const CancellationToken* cancel, double t_init_s) {
  const Stopwatch clock;
  const SteadyClock::time_point start = clock.start();
  if (geometry == nullptr) return absl::InvalidArgumentError("SmoothMesh: no geometry");
  if (absl::Status valid = ValidateSmoothOptions(options); !valid.ok()) return valid;
  SmoothResult result;
  result.mesh = mesh;
  ShellMesh& work = result.mesh;
  if (IsUnclassified(work)) {
    auto projected = ClassifyByProjection(work, *geometry);
    if (!projected.ok()) return projected.status();
    result.projection = *projected;
  }
  auto binding = MeshBinding::Bind(work, geometry);
  if (!binding.ok()) return binding.status();
  auto normal_index = quality::ReferenceNormalIndex::Build(work, geometry->brep);
  if (!normal_index.ok()) return normal_index.status();
  auto normals = normal_index->Compute(work);
  if (!normals.ok()) return normals.status();
  auto before = quality::EvaluateMeshWithNormals(work, *normals, options.thresholds);
  if (!before.ok()) return before.status();
  result.before = std::move(before->report);
  const std::vector<int32_t> invalid_before = InvalidElements(work, *binding, *normals);
  const std::vector<NodeLocation> locations0 = binding->locations();
  result.timings.t_init = clock.Seconds() + t_init_s;
  {
    ProgressEvent ev;
    ev.stage = "init";
    ev.elapsed_s = clock.Seconds();
    if (progress) progress(ev);
  }
  if (IsCancelled(cancel)) return absl::CancelledError("smoothing cancelled");

  GlobalSmoothStats global;
  if (options.stage != SmoothStage::kLocal) {
    auto stats = RunGlobalSmoothing(work, *binding, GlobalStageOptions(options),
                                    options.thresholds, *normals, progress, cancel, start);
    if (!stats.ok()) return stats.status();
    global = std::move(*stats);
  }
  if (options.stage != SmoothStage::kGlobal) {
    if (options.stage == SmoothStage::kBoth) {
      // Locate the nodes afresh, as a separate local run on the global output does, so that
      // one run with both stages equals two runs (but for the shortest-edge floor below).
      // After the global stage (whose Hermite lift moves curve nodes off their polylines) the
      // stored locations differ from a fresh projection, and the local stage's search spaces
      // start from them (docs/benchmarks.md "Stage both").
      auto rebound = MeshBinding::Bind(work, geometry);
      if (!rebound.ok()) return rebound.status();
      *binding = std::move(*rebound);
    }
    const Stopwatch local_clock;
    // The shortest-edge floor refers to the input mesh, so that both stages together keep it
    // (a local-only run's stage input is the input mesh: RunLocalSmoothing's own default).
    LocalSmoothOptions local_options = LocalStageOptions(options);
    if (options.stage == SmoothStage::kBoth && local_options.min_edge_ratio > 0.0 &&
        local_options.reference_min_edge.empty()) {
      local_options.reference_min_edge.resize(mesh.NumElements());
      for (int32_t e = 0; e < mesh.NumElements(); ++e) {
        const int nc = mesh.NumCorners(e);
        std::array<Vec3, 4> c;
        for (int k = 0; k < nc; ++k) c[k] = mesh.xyz[mesh.element_nodes[e][k]];
        local_options.reference_min_edge[e] =
            quality::MinEdgeLength(quality::Corners(c.data(), nc));
      }
    }
    auto local =
        RunLocalSmoothing(work, *binding, local_options, options.thresholds, progress, cancel);
    if (!local.ok()) return local.status();
    result.local_stop_reason = local->stop_reason;
    result.timings.t_local = local_clock.Seconds();
    result.timings.edge_optimisations = local->edge_optimisations;
    result.timings.face_optimisations = local->face_optimisations;
    result.timings.t_edge_optimisation = local->t_edge_optimisation;
    result.timings.t_face_optimisation = local->t_face_optimisation;
    result.timings.joint_optimisations = local->joint_optimisations;
    result.timings.t_joint_optimisation = local->t_joint_optimisation;
    global.events.insert(global.events.end(), local->iterations.begin(), local->iterations.end());
  }
  GlobalSmoothStats* stats = &global;

  // Valid in, valid out: undo every move of an element that is invalid now but was not on
  // input (the driver's repairs should leave none; this is the last line of defence).
  absl::StatusOr<std::vector<Vec3>> normals_now;
  for (int pass = 0; pass < 100; ++pass) {
    // Both with the input's reference normals and with those of the output (the normal of an
    // element near a feature depends on where the element is, and the "after" report uses the
    // output's).
    std::vector<int32_t> invalid = InvalidElements(work, *binding, *normals);
    normals_now = normal_index->Compute(work);
    if (!normals_now.ok()) return normals_now.status();
    for (int32_t e : InvalidElements(work, *binding, *normals_now)) invalid.push_back(e);
    std::sort(invalid.begin(), invalid.end());
    invalid.erase(std::unique(invalid.begin(), invalid.end()), invalid.end());
    std::vector<int32_t> offending;
    std::set_difference(invalid.begin(), invalid.end(), invalid_before.begin(),
                        invalid_before.end(), std::back_inserter(offending));
    if (offending.empty()) break;
    for (int32_t e : offending) {
      for (int c = 0; c < work.NumCorners(e); ++c) {
        const int32_t v = work.element_nodes[e][c];
        work.xyz[v] = mesh.xyz[v];
        binding->mutable_locations()[v] = locations0[v];
      }
    }
    if (pass == 99) {
      return absl::InternalError("SmoothMesh: could not restore a valid mesh");
    }
  }

  // normals_now are those of the final positions: the loop above ends without moving nodes.
  auto after = quality::EvaluateMeshWithNormals(work, *normals_now, options.thresholds);
  if (!after.ok()) return after.status();
  result.after = std::move(after->report);
  if (options.stage != SmoothStage::kGlobal) {
    // What still fails the local target on the output, and which of it needs remeshing.
    const std::vector<int32_t> failing = FailingElements(work, options.local.target, *normals_now);
    for (int32_t e : failing) result.local.failing_elements.push_back(work.element_tags[e]);
    for (int32_t e : LockedFailures(work, *binding, options.local.target, *normals_now, failing)) {
      result.local.locked_elements.push_back(work.element_tags[e]);
    }
  }
  if (result.projection) {
    // The output keeps the input's own (absent) classification and its element_face (PIDs).
    work.classification = mesh.classification;
    work.element_face = mesh.element_face;
    work.curve_chains = mesh.curve_chains;
    work.topology = mesh.topology;
  }
  result.iterations = std::move(stats->events);
  result.stop_reason = stats->stop_reason;
  result.max_lift_deviation = stats->max_lift_deviation;
  result.global.held_face_nodes = stats->held_face_nodes;
  result.global.restored_nodes = stats->restored_nodes;
  result.global.lift_undone = stats->lift_undone;
  result.global.face_errors = stats->face_errors;
  result.global.first_face_error = stats->first_face_error;
  result.timings.t_edge = stats->t_edge;
  result.timings.t_face = stats->t_face;
  result.timings.t_proj = stats->t_proj;
  result.timings.n_edge = stats->n_edge;
  result.timings.n_face = stats->n_face;
  result.timings.t_total = clock.Seconds() + t_init_s;
  {
    ProgressEvent ev;
    ev.stage = "done";
    ev.iteration = stats->iterations;
    if (!result.iterations.empty()) {
      const ProgressEvent& last = result.iterations.back();
      ev.min_distortion = last.min_distortion;
      ev.mean_distortion = last.mean_distortion;
      ev.failing = last.failing;
    }
    ev.elapsed_s = clock.Seconds();
    if (progress) progress(ev);
  }
  return result;
}

}  // namespace shellsmooth

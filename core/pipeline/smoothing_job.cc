#include "core/pipeline/smoothing_job.h"

#include <utility>

#include "core/common/stopwatch.h"
#include "core/io/mesh_files.h"

namespace shellsmooth {

absl::StatusOr<SmoothingJobInput> ReadSmoothingJobFiles(const std::filesystem::path& geometry,
                                                        const std::filesystem::path& mesh) {
  const Stopwatch clock;
  SmoothingJobInput input;
  absl::StatusOr<Brep> brep = ReadGeometryFile(geometry);
  if (!brep.ok()) return brep.status();
  absl::StatusOr<ShellMesh> shell = ReadMeshFile(mesh);
  if (!shell.ok()) return shell.status();
  input.brep = std::move(*brep);
  input.mesh = std::move(*shell);
  input.t_read = clock.Seconds();
  return input;
}

absl::StatusOr<SmoothingJobOutput> RunSmoothingJob(SmoothingJobInput input,
                                                   const SmoothOptions& options,
                                                   const ProgressSink& progress,
                                                   const CancellationToken* cancel,
                                                   const PreparedGeometrySink& on_prepared) {
  if (absl::Status valid = ValidateSmoothOptions(options); !valid.ok()) return valid;
  SmoothingJobOutput out;
  double t_init = input.t_read;
  out.geometry = std::move(input.prepared);
  if (out.geometry == nullptr) {
    if (!input.brep.has_value()) {
      return absl::InvalidArgumentError("smoothing job without geometry");
    }
    const Stopwatch clock;
    absl::StatusOr<std::shared_ptr<const PreparedGeometry>> prepared =
        PrepareGeometry(std::move(*input.brep), {}, cancel);
    if (!prepared.ok()) return prepared.status();
    t_init += clock.Seconds();
    out.geometry = std::move(*prepared);
    out.prepared_here = true;
    if (on_prepared) on_prepared(out.geometry);
  }
  absl::StatusOr<SmoothResult> result =
      SmoothMesh(input.mesh, out.geometry, options, progress, cancel, t_init);
  if (!result.ok()) return result.status();
  out.result = std::move(*result);
  return out;
}

}  // namespace shellsmooth

#include "core/pipeline/smoothing_job.h"

#include <future>
#include <utility>

#include "core/common/stopwatch.h"
#include "core/io/mesh_files.h"

namespace shellsmooth {

absl::StatusOr<SmoothingJobInput> ReadSmoothingJobFiles(const std::filesystem::path& geometry,
                                                        const std::filesystem::path& mesh) {
  const Stopwatch clock;
  SmoothingJobInput input;
  // The two files are independent: the mesh is read on a thread of its own while this one reads
  // the geometry (inflate and parse are serial), then the geometry's error is reported first,
  // as a read one after the other would. A plain thread rather than a oneTBB task: it ends when
  // its file is read, where a waiting oneTBB worker would spin for the rest of the geometry.
  std::future<absl::StatusOr<ShellMesh>> mesh_read =
      std::async(std::launch::async, [&mesh] { return ReadMeshFile(mesh); });
  absl::StatusOr<Brep> brep = ReadGeometryFile(geometry);
  absl::StatusOr<ShellMesh> shell = mesh_read.get();
  if (!brep.ok()) return brep.status();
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

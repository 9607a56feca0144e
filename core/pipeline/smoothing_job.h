// One smoothing job from inputs to result: read → prepare geometry → smooth → report. The CLI
// (`smooth`, `batch` in-process) and the server's job runner all run a job through
// RunSmoothingJob; they differ only in where the inputs come from (files, decoded uploads, the
// server's geometry cache) and where progress goes (the ProgressSink).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

#include "absl/status/statusor.h"
#include "core/brep/brep.h"
#include "core/common/cancellation.h"
#include "core/common/progress.h"
#include "core/geometry/prepared_geometry.h"
#include "core/mesh/shell_mesh.h"
#include "core/pipeline/smooth_mesh.h"
#include "core/pipeline/smooth_options.h"

namespace shellsmooth {

// The inputs of a job: the mesh and the geometry, either already prepared (`prepared`, e.g. a
// cache hit) or as a B-rep to prepare (`brep`). Exactly one of the two is set.
struct SmoothingJobInput {
  ShellMesh mesh;
  std::shared_ptr<const PreparedGeometry> prepared;
  std::optional<Brep> brep;
  double t_read = 0.0;  // seconds spent reading the inputs, counted in the report's t_init
};

// Reads a job's inputs from files: the geometry (.msh, ReadGeometryFile), then the mesh (.msh or
// Nastran, ReadMeshFile), so both are checked before the costly preparation. Errors name the
// file and line / node / element.
absl::StatusOr<SmoothingJobInput> ReadSmoothingJobFiles(const std::filesystem::path& geometry,
                                                        const std::filesystem::path& mesh);

struct SmoothingJobOutput {
  SmoothResult result;  // the smoothed mesh and everything the report holds
  // The geometry the job ran on (for writing the result: VTU cell data, the server's cache).
  std::shared_ptr<const PreparedGeometry> geometry;
  bool prepared_here = false;  // the geometry was prepared by this job (not given prepared)
};

// Called once the job has prepared its geometry, before smoothing (the server caches it).
using PreparedGeometrySink = std::function<void(const std::shared_ptr<const PreparedGeometry>&)>;

// Prepares the geometry when needed (PrepareGeometry with `cancel`, then `on_prepared`), then
// SmoothMesh with `options`, `progress` and `cancel`; t_init in the result covers reading and
// preparation.
// Errors: InvalidArgument without geometry or for invalid options (ValidateSmoothOptions),
// those of PrepareGeometry and SmoothMesh, CANCELLED when `cancel` fires.
absl::StatusOr<SmoothingJobOutput> RunSmoothingJob(SmoothingJobInput input,
                                                   const SmoothOptions& options,
                                                   const ProgressSink& progress = {},
                                                   const CancellationToken* cancel = nullptr,
                                                   const PreparedGeometrySink& on_prepared = {});

}  // namespace shellsmooth

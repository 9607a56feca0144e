// Smooths a shell mesh on its faceted geometry with the default options (global smoothing)
// through the installed shellsmooth library, and prints how many elements fail each quality
// metric's threshold before and after.
//
// usage: smooth_example GEOMETRY MESH [OUTPUT]   (MSH geometry; MSH or Nastran mesh; the output's
//                                                 extension picks .msh, .bdf/.nas or .vtu)
#include <cstdio>
#include <string>
#include <utility>

#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "core/quality/metrics.h"
#include "core/pipeline/smooth_mesh.h"

namespace ss = shellsmooth;

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "smooth_example: %s\n", status.ToString().c_str());
  return 1;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s GEOMETRY MESH [OUTPUT]\n", argv[0]);
    return 2;
  }
  absl::StatusOr<ss::Brep> brep = ss::ReadGeometryFile(argv[1]);
  if (!brep.ok()) return Fail(brep.status());
  absl::StatusOr<ss::ShellMesh> mesh = ss::ReadMeshFile(argv[2]);
  if (!mesh.ok()) return Fail(mesh.status());
  auto geometry = ss::PrepareGeometry(std::move(*brep));  // parametrisations + indexes
  if (!geometry.ok()) return Fail(geometry.status());

  absl::StatusOr<ss::SmoothResult> result = ss::SmoothMesh(*mesh, *geometry, ss::SmoothOptions{});
  if (!result.ok()) return Fail(result.status());

  std::printf("elements %d, inverted after %d\n", result->after.elements,
              result->after.inverted.value_or(0));
  std::printf("%-16s %10s %14s %14s\n", "metric", "threshold", "failing_before", "failing_after");
  for (size_t i = 0; i < result->after.metrics.size(); ++i) {
    const ss::quality::MetricSummary& before = result->before.metrics[i];
    const ss::quality::MetricSummary& after = result->after.metrics[i];
    std::printf("%-16s %10.4g %14d %14d\n",
                std::string(ss::quality::MetricName(after.metric)).c_str(), after.threshold,
                before.failing, after.failing);
  }
  std::printf("stop_reason %s, t_total %.3f s\n", result->stop_reason.c_str(),
              result->timings.t_total);

  if (argc > 3) {
    ss::WriteMeshOptions write;
    write.geometry = &(*geometry)->brep;  // VTU: quality cell data against the geometry
    if (absl::Status s = ss::WriteMeshFile(result->mesh, argv[3], write); !s.ok()) return Fail(s);
  }
  return 0;
}

// usage: proto_consumer GEOMETRY MESH OPTIONS_JSON
// Parses OPTIONS_JSON as shellsmooth.v1.SmoothOptions, smooths MESH on GEOMETRY in process and
// prints the shellsmooth.v1.SmoothingReport as JSON on stdout. Exit 1 on any error.
#include <iostream>
#include <string>
#include <utility>

#include "core/geometry/prepared_geometry.h"
#include "core/io/mesh_files.h"
#include "core/pipeline/smooth_mesh.h"
#include "proto/convert/json.h"
#include "proto/convert/smoothing_convert.h"
#include "shellsmooth/v1/smoothing.pb.h"

namespace ss = shellsmooth;

int Fail(const absl::Status& status) {
  std::cerr << "proto_consumer: " << status << "\n";
  return 1;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: " << argv[0] << " GEOMETRY MESH OPTIONS_JSON\n";
    return 2;
  }
  ss::v1::SmoothOptions wire;
  if (absl::Status s = ss::FromJson(argv[3], &wire); !s.ok()) return Fail(s);
  absl::StatusOr<ss::SmoothOptions> options = ss::FromProto(wire);
  if (!options.ok()) return Fail(options.status());

  absl::StatusOr<ss::Brep> brep = ss::ReadGeometryFile(argv[1]);
  if (!brep.ok()) return Fail(brep.status());
  absl::StatusOr<ss::ShellMesh> mesh = ss::ReadMeshFile(argv[2]);
  if (!mesh.ok()) return Fail(mesh.status());
  auto geometry = ss::PrepareGeometry(std::move(*brep));
  if (!geometry.ok()) return Fail(geometry.status());
  absl::StatusOr<ss::SmoothResult> result = ss::SmoothMesh(*mesh, *geometry, *options);
  if (!result.ok()) return Fail(result.status());

  ss::v1::SmoothingReport report;
  ss::ToProto(*result, *options, &report);
  absl::StatusOr<std::string> json = ss::ToJson(report, /*pretty=*/false);
  if (!json.ok()) return Fail(json.status());
  std::cout << *json << "\n";
  return 0;
}
